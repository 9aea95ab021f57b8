""""Miss" opening a child's words is the teacher only when it calls her (issue 27): safeguarding's reading of it
(``services/quiz/safeguard.py``, ``_TEACHER``) took "miss being alive" for "teacher being alive", and the child who
said it heard "Sorry, I didn't catch a number" (7824782 raised the alert). Before a doing, a "not" with a doing, or a
"when" that asks nothing, "miss" is missing; "miss when is lunch", "miss not me" and "miss never showed us how" still
call the teacher. Each utterance is spoken to a real QuizFlow, as in ``test_safeguard_round12.py``.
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
