"""A decimal said with "oh" for nought ("one point oh five") is read as the child said it.

``normalise`` drops the filler "oh" ("oh, twelve"); after a decimal point "oh" is a digit, and
dropping it there read 1.05 as 1.5, so the quiz marked a right answer wrong.
"""

from __future__ import annotations

import pytest

from heedful.quiz.intent import classify


@pytest.mark.parametrize(("said", "value"), [
    ("one point oh five", 1.05),
    ("six point oh two", 6.02),
    ("um nought point oh oh five", 0.005),
    ("is it three point oh seven", 3.07),
    ("two point five oh", 2.5),
])
def test_oh_after_a_decimal_point_is_nought(said: str, value: float) -> None:
    intent = classify(said)
    assert (intent.kind, intent.value) == ("answer", pytest.approx(value))


@pytest.mark.parametrize(("said", "value"), [
    ("oh, twelve", 12.0),
    ("oh i think its one point five", 1.5),
    ("one point five oh", 1.5),
])
def test_oh_elsewhere_is_still_a_filler(said: str, value: float) -> None:
    intent = classify(said)
    assert (intent.kind, intent.value) == ("answer", pytest.approx(value))
