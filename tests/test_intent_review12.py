"""Readings of the twelfth session's question rules (issue 27), found on a second reading: the child's answer with a
lead-in before it or a question about the method after it is still the answer, graded.

``asks_after_a_lead`` took any inverted "is it" after "if", "in", "for", "at" as a question, so "in my head its twelve
is it" and "if i count on from seven is it twelve" were questions (the first got "I'm not sure what you mean" and the
hint, the second an explanation of counting in twos); ``_asked_inside`` took an answer followed by a question about
the method ("i counted on from seven and got twelve is that how you do it") as a question; "once more" anywhere asked
to hear the question again ("i will count once more and its twelve"). 4877747 graded each as the answer 12.
"""

from __future__ import annotations

import pytest

from heedful.quiz.intent import classify


@pytest.mark.parametrize("said", [
    "in my head its twelve is it", "if i count on from seven is it twelve", "for this one is it twelve",
    "at first i thought eleven but is it twelve", "in total is it twelve",
    "i counted on from seven and got twelve is that how you do it", "i did seven then five more and its twelve does that work",
    "i think its twelve do you agree", "its twelve i used my fingers is that allowed",
    "i will count once more and its twelve", "let me try once more twelve",
])
def test_an_answer_with_a_lead_in_or_a_question_after_it_is_graded(said: str) -> None:
    intent = classify(said)
    assert intent.kind == "answer" and intent.value == 12, (said, intent)


@pytest.mark.parametrize("said", [
    "if you times by one does it stay the same", "when you cut it in five whats one bit called",
    "half of ten means cut it in two doesnt it", "three times three is that a square number",
    "my brother said you cant take away a bigger number is that true", "if i add zero is it the same",
])
def test_a_question_after_a_lead_in_or_a_statement_is_still_a_question(said: str) -> None:
    assert classify(said).kind == "question", said


@pytest.mark.parametrize("said", ["once more please", "can you say it once more", "once more", "read it once more"])
def test_once_more_on_its_own_or_said_of_the_question_asks_to_hear_it_again(said: str) -> None:
    intent = classify(said)
    assert intent.kind == "request" and intent.request == "repeat", (said, intent)
