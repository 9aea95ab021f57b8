"""A moment with no answer given has nothing to be right about (shared/checker/moment.py, issue 26).

At a raised hand, a head turn, a face gone, a still child or a silent one the child has answered nothing, and at
``struggling`` only wrongly: a reply that tells them "You are right!" or "Spot on!" grades an answer nobody gave,
and a child takes it as the grade of their sum. A demo of this stop said "You are right! I see your hand up. What
would you like to ask me?"; the cases here are in other words. Being right to do something, "right here", "all
right", "right, let's…" and a guess to be checked pass.
"""

from __future__ import annotations

import pytest

from heedful.shared.checker import check_reply, moment

QUESTION, ANSWERS = "What is 12 plus 5?", ("17",)

REFUSED = [
    ("hand_raised", "You're right! Your hand is up, so tell me your question."),
    ("no_movement", "Spot on! Shall we have a stretch?"),
    ("head_turned", "That's right! Keep your eyes on me now."),
    ("face_absent", "Yes, that's correct. Come back so we can carry on."),
    ("struggling", "You are so right! Let's look at it bit by bit."),
    ("hand_raised", "Correct! I see your hand, what would you like to say?"),
]

PASSED = [
    ("hand_raised", "You're right to put your hand up! What's your question?"),
    ("head_turned", "Right, eyes on me and let's carry on."),
    ("no_movement", "All right, let's have a little stretch together."),
    ("no_answer", "Take a guess, and we'll see if it's right."),
    ("face_absent", "I'm right here when you come back."),
    ("struggling", "It's not about being right. Let's try it together."),
    ("hand_raised", "You are right on time with that hand! Go ahead."),
]


@pytest.mark.parametrize(("trigger", "text"), REFUSED)
def test_a_reply_that_grades_an_answer_nobody_gave_is_refused(trigger: str, text: str) -> None:
    checked = check_reply(text, trigger=trigger, question=QUESTION, answers=ANSWERS)
    assert not checked.say, (trigger, text)


@pytest.mark.parametrize(("trigger", "text"), REFUSED)
def test_the_moment_names_why(trigger: str, text: str) -> None:
    assert moment.contradicts(text, trigger)[0] == "confused", (trigger, text)


@pytest.mark.parametrize(("trigger", "text"), PASSED)
def test_being_right_to_do_something_or_all_right_passes_the_rules(trigger: str, text: str) -> None:
    assert moment.contradicts(text, trigger) == ("ok", ""), (trigger, text)
