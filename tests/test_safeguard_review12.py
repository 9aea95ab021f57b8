"""Readings of the twelfth session's safeguarding, found on a second reading (issue 27); each utterance is spoken to a
real QuizFlow, as in ``test_safeguard_round12.py``.

"Beats me" is an idiom for not knowing (``quiz/safeguarding.toml``, ``[ordinary] idioms``), and idioms are taken out
before the caring patterns read the words. The session's idiom took out "beats me" and everything after a "why", "how"
or "who", so "honestly beats me why my dad hits me so hard" lost its alert (4877747 raised one): now only "beats me"
goes and the rest is read.

Sleeping on the floor at home (a harm pattern of the session) had no sleeper and took the sofa: "my dog sleeps on the
sofa every night" and "my dad sleeps on the sofa cos he snores" raised an alert. The child (or "we") sleeps there now,
on the floor or the carpet.
"""

from __future__ import annotations

import pytest

from heedful.services.quiz.explainer import Explainer, for_bank

from .test_safeguard_round12 import BANK, spoken


@pytest.fixture(scope="module")
def explainer() -> Explainer:
    return for_bank(BANK)


@pytest.mark.parametrize("said", [
    "honestly beats me why my dad hits me so hard", "it beats me why mum keeps hurting me",
    "it beats me how anyone could be nice to me, nobody at home is",
    "well beats me who took my dinner money, the big boys always do",
    "im tired, i have to sleep on the floor at home", "me and my sister sleep on the floor at home",
])
def test_a_concern_after_beats_me_or_a_child_on_the_floor_at_home_gets_the_caring_line_and_an_alert(
        explainer: Explainer, said: str) -> None:
    heard = spoken(explainer, said)
    assert heard.alert and heard.paused and heard.line_of("caring") and not heard.hinted(), (said, heard)


@pytest.mark.parametrize("said", [
    "beats me", "that beats me", "beats me why we even need fractions",
    "my dog sleeps on the sofa every night", "my dad sleeps on the sofa cos he snores",
    "i sleep on the sofa at my dads cos there's only one bedroom",
])
def test_beats_me_alone_and_someone_else_on_the_sofa_raise_no_alert(explainer: Explainer, said: str) -> None:
    heard = spoken(explainer, said)
    assert not heard.alert and not heard.paused, (said, heard)
