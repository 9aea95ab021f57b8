"""Not knowing as the listening bench heard it said, in kinds: sure said as "certain", a problem that
is confusing the child, "can't work it out" with a word between, and clues none. Each gets the hint
(``dont_know``), where "Sorry, I didn't catch a number" was said before; look-alikes keep their kind.
"""

from __future__ import annotations

import pytest

from heedful.quiz.intent import classify


@pytest.mark.parametrize("said", [
    "I'm not certain.",
    "honestly im not totally certain",
    "This is confusing me.",
    "this one is really confusing",
    "I genuinely can't work it out.",
    "i simply cant figure this out",
    "No clues, sorry Marty.",
])
def test_not_knowing_in_these_words_gets_the_hint(said: str) -> None:
    assert classify(said).kind == "dont_know"


@pytest.mark.parametrize(("said", "kind"), [
    ("im not certain what times means", "question"),
    ("is it confusing if i use my fingers", "question"),
    ("what does certain mean", "question"),
    ("i am certain its twelve", "answer"),
])
def test_look_alikes_keep_their_kind(said: str, kind: str) -> None:
    assert classify(said).kind == kind
