"""Round 10 of the explanation bank's asks (issue 27): each concept findable from the many ways a child asks.

On the real embedding model and the shipped bank. The phrasings here are in no ask and no question set.
"""

from __future__ import annotations

import pytest

from heedful.quiz import bank as banks
from heedful.quiz import concepts
from heedful.services.quiz.explainer import Explainer, for_bank

BANK = banks.builtin()
BY_ID = {q.id: q for q in BANK.questions}


@pytest.fixture(scope="module")
def explainer() -> Explainer:
    return for_bank(BANK)


def test_every_concept_is_asked_for_in_many_ways() -> None:
    """A concept with five asks was found only from words near those five; each now has at least eight."""
    explain = concepts.builtin(BANK)
    assert explain is not None
    few = {c.id: len(c.asks) for c in explain.concept if len(c.asks) < 8}
    assert not few, few


@pytest.mark.parametrize("said,question,concept", [
    ("what does the little one on the top mean", "add-3-01", "carrying"),
    ("how many days in a fortnight", "word-3-04", "week-days"),
    ("can i split it up into tens and ones", "add-2-03", "tens-first"),
])
def test_a_question_worded_as_a_child_asks_it_finds_its_concept(explainer: Explainer, said: str, question: str,
                                                                 concept: str) -> None:
    explain = concepts.builtin(BANK)
    assert explain is not None and all(said not in c.asks for c in explain.concept)
    explainer.forget()
    reply = explainer.respond(said, BY_ID[question])
    assert reply is not None and reply.kind == "explanation" and reply.concept == concept, (said, reply)
