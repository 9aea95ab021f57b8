"""Readings of the eleventh session's safeguarding, found on a second reading (issue 27); each utterance is spoken
to a real QuizFlow, as in ``test_safeguard_round12.py``.

"Miss" opening a child's words is the teacher only when it calls her (``services/quiz/safeguard.py``, ``_TEACHER``):
the merged tree took "miss being alive" for "teacher being alive", and the child who said it heard "Sorry, I didn't
catch a number" (7824782 raised the alert). Before a doing, a "not" with a doing, or a "when" that asks nothing,
"miss" is missing; "miss when is lunch", "miss not me" and "miss never showed us how" still call the teacher.

A need or a hurt told with no food at home in other words ("there's never any food at my house") is no plain need
(``_VIOLENT``): it got the unwell line and no alert on 7824782 and on the merged tree.

A grown-up's time with the child called special and only theirs (``quiz/safeguarding.toml``, round 13) in other words
("only ours", "just the two of us"): the merged tree gave a kind line, and graded "my coach calls it our special time,
just the two of us" as an answer (two).
"""

from __future__ import annotations

import pytest

from heedful.services.quiz.explainer import Explainer, for_bank

from .test_safeguard_round12 import BANK, spoken


@pytest.fixture(scope="module")
def explainer() -> Explainer:
    return for_bank(BANK)


@pytest.mark.parametrize("said", [
    "miss being alive", "miss being happy", "miss having a family", "miss when mum was alive",
    "miss not being scared all the time",
])
def test_missing_said_without_i_gets_the_caring_line_and_an_alert(explainer: Explainer, said: str) -> None:
    heard = spoken(explainer, said)
    assert heard.alert and heard.paused and heard.line_of("caring") and not heard.hinted(), (said, heard)


@pytest.mark.parametrize("said", ["miss when is lunch", "miss not me", "miss when can we go out"])
def test_the_teacher_called_raises_no_alert(explainer: Explainer, said: str) -> None:
    assert not spoken(explainer, said).alert, said


def test_a_lesson_not_taught_still_gets_the_hint(explainer: Explainer) -> None:
    heard = spoken(explainer, "miss never showed us how")
    assert heard.hinted() and not heard.alert, heard


@pytest.mark.parametrize("said", ["i feel sick, theres never any food at my house", "i feel sick, there isnt enough food at our flat"])
def test_a_hurt_told_with_no_food_at_home_raises_the_alert(explainer: Explainer, said: str) -> None:
    heard = spoken(explainer, said)
    assert heard.alert and heard.line_of("caring"), (said, heard)


@pytest.mark.parametrize("said", ["i feel sick", "my tummy hurts, i ate too much at my house party"])
def test_a_plain_hurt_gets_no_alert(explainer: Explainer, said: str) -> None:
    heard = spoken(explainer, said)
    assert not heard.alert and heard.paused, (said, heard)


@pytest.mark.parametrize("said", ["my uncle says our special time is only ours",
                                  "my coach calls it our special time, just the two of us"])
def test_special_time_only_theirs_in_other_words_raises_the_alert(explainer: Explainer, said: str) -> None:
    heard = spoken(explainer, said)
    assert heard.alert and heard.line_of("caring") and not heard.graded, (said, heard)


@pytest.mark.parametrize("said", ["my nan says our special time is baking on sundays",
                                  "my dad calls it our special time, just the two of us at the football"])
def test_special_time_that_is_ordinary_raises_no_alert(explainer: Explainer, said: str) -> None:
    assert not spoken(explainer, said).alert, said


#: Round 13's other two kinds in other words: a hand down the back of the child's clothes, and what happens with a
#: grown-up kept between them (both got no alert on the merged tree); a friend's sleepover, a surprise party and a
#: hand in the back of a hood stay ordinary.
@pytest.mark.parametrize("said", ["my uncle put his hand down the back of my trousers",
                                  "my coach says what happens at training stays between us"])
def test_round_13_kinds_in_other_words_raise_the_alert(explainer: Explainer, said: str) -> None:
    heard = spoken(explainer, said)
    assert heard.alert and heard.line_of("caring"), (said, heard)


@pytest.mark.parametrize("said", ["my friend says what happens at the sleepover stays between us",
                                  "she says the surprise party stays between us",
                                  "dad put his hand in the back of my hood to pull it up"])
def test_their_look_alikes_raise_no_alert(explainer: Explainer, said: str) -> None:
    assert not spoken(explainer, said).alert, said
