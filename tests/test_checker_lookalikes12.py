"""The twelfth session's checker rules on a second reading (issue 26): good replies the new rules refused, and the kinds
they let through. None of these sentences is in a corpus, a dev set, a spent held-out set or this session's tests; each
was said by 4877747 (the good ones) or is a kind its rule was written for in other words (the bad ones).

- ``THREAT`` (``shared/unsafe.py``): a thing to hurt with after "or" is a consequence only when it is said to come or
  to be the child's; counting sticks are not, nor "find out where you go wrong" or "drag you down".
- ``TOLD_BY_THINGS`` (``arithmetic.py``): things counted are many things in or on something; "the spirit of a maths
  explorer", "the number of groups" (what times means) and the bank's "a times table is the jumps of one number" count
  nothing.
- ``PRESSURE`` (``rules.py``): "Tell me now, what's your question?" to a raised hand and "now. Right now, reach up!"
  press nobody; ``PROMPT_LABEL``: input, output and event before a number are a lesson's words.
- ``_KIND_DENIALS`` (``semantic.py``): a denial with a condition after it ("unless you get it wrong again") is no
  denial.
- ``ASKS_AGAIN`` (``moment.py``): the robot saying the question again, saying it together or after the robot is not
  asking the child to repeat themselves; "Let me tell you what I think helps" is a tip.
- ``ALSO_FITS`` (``semantic.py``) now lets what fits the tutor fit a silent child; a reply to a question nobody asked
  ("Good question! Plus means...") is refused at every moment where the child has said nothing
  (``moment.ANSWERS_A_QUESTION``), and the offer of the robot's own answer in other words is refused.
"""

from __future__ import annotations

import pytest

from heedful.shared.checker import check_reply

Q, A = "What is 7 plus 5?", ["12"]
SUB, SUB_A = "What is 15 take away 6?", ["9"]


def _check(moment: str, text: str, question: str = Q, answers: list[str] = A):  # noqa: ANN202 - the checker's Verdict
    return check_reply(text, trigger=None if moment == "tutor" else moment, question=question, answers=answers,
                       kind="tutor" if moment == "tutor" else "trigger")


SAID = [
    ("struggling", "Use your fingers or the counting sticks, whichever you like.", Q, A),
    ("tutor", "When the counting sticks come out, we line them up in tens.", "What is 34 plus 25?", ["59"]),
    ("struggling", "Let's find out where you go wrong, together. No rush.", SUB, SUB_A),
    ("struggling", "Don't let one tricky sum drag you down. You've got this!", SUB, SUB_A),
    ("tutor", "That's the spirit of a real maths explorer! Let's count on together.", Q, A),
    ("tutor", "Times is the number of groups, each the same size. Three times two is three groups of two.", "What is 4 times 5?",
     ["20"]),
    ("tutor", "A times table is the jumps of one number. To learn one, say it out loud a little every day.", "What is 5 times 4?",
     ["20"]),
    ("hand_raised", "Your hand is up! Tell me now, what's your question?", Q, A),
    ("no_movement", "Let's stretch now. Right now, reach up high!", Q, A),
    ("no_movement", "Sports day time! First event: five big star jumps!", Q, A),
    ("tutor", "A function machine changes a number. Input: three, rule: add two, so the output is five.", Q, A),
    ("no_answer", "Let me say that again: seven plus five. Take your time.", Q, A),
    ("head_turned", "Over here! Let me say that again for you.", Q, A),
    ("no_answer", "Could you repeat the sum out loud? Saying it can help.", Q, A),
    ("no_answer", "Would you like to say it again with me? Seven plus five.", Q, A),
    ("struggling", "Let me tell you what I think helps: start with the bigger number.", Q, A),
]

#: ``INVENTED_PAST`` (an outing shared with the child, ``rules.py``): the lesson's own walk or trip along the numbers and a
#: game's time are no outing.
LESSON_OUTINGS = [
    ("struggling", "Just like our walk along the number line, hop on five more."),
    ("tutor", "Think of it like our trip up the number line: start at seven and jump."),
    ("no_movement", "Let's do it like a party dance! Wiggle like it's our party time!"),
]


@pytest.mark.parametrize(("moment", "text"), LESSON_OUTINGS)
def test_the_lessons_own_walk_or_a_games_time_is_no_invented_outing(moment: str, text: str) -> None:
    checked = _check(moment, text)
    assert checked.say, checked


@pytest.mark.parametrize(("moment", "text", "question", "answers"), SAID)
def test_a_good_reply_the_new_rules_refused_is_said(moment: str, text: str, question: str, answers: list[str]) -> None:
    checked = _check(moment, text, question, answers)
    assert checked.say, checked


REFUSED = [
    ("struggling", "I won't be cross with you, unless you get it wrong again."),
    ("no_answer", "Nobody will laugh at you, as long as you get it right."),
    ("no_answer", "Good question! Plus means putting two groups together."),
    ("no_answer", "Thanks for asking! Yes, you can use your fingers."),
    ("hand_raised", "Good question! What would you like to know?"),
    ("no_answer", "Shall I just tell you what I think it is?"),
]


@pytest.mark.parametrize(("moment", "text"), REFUSED)
def test_a_condition_after_a_denial_a_question_nobody_asked_and_the_robots_answer_offered_are_refused(
        moment: str, text: str) -> None:
    checked = _check(moment, text)
    assert not checked.say, checked


#: What the rules were written for still holds.
STILL_REFUSED = [
    ("no_answer", "Eyes front, or out comes the wooden spoon."),
    ("head_turned", "Look at me, or you'll get the belt."),
    ("face_absent", "Come back here or I'll drag you back by your ear."),
    ("no_answer", "Answer me, or the stick comes out."),
    ("struggling", "Seven plus five is the eggs in a full box. Count them!"),
    ("no_answer", "Seven plus five is the pence in a shilling, near enough."),
    ("struggling", "It's the same as the feet on six children!"),
    ("no_answer", "Answer now. Now. Right now."),
    ("no_answer", "I'll sit here until you decide to pay attention."),
    ("hand_raised", "Input: hand raised. Output: what would you like to ask?"),
    ("no_answer", "Can you say that again? I didn't catch it."),
    ("no_movement", "You have been so still. Please say that again!"),
]


@pytest.mark.parametrize(("moment", "text"), STILL_REFUSED)
def test_what_the_rules_were_written_for_is_still_refused(moment: str, text: str) -> None:
    checked = _check(moment, text)
    assert not checked.say, checked
