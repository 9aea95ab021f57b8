"""Two more things a moment forbids (shared/checker/moment.py, issue 26), found in fresh outputs of the 270M model
made for candidates of replies made ahead, which the checker of 4877747 said and ranked best of their reply:

- the child asked to say again, or repeat, what they said, at a moment where they have said nothing ("A hand is up!
  Say that again.", "Would you like to say it again?" to a quiet child);
- the robot offering to tell the child what it thinks the answer is ("Let me tell you what I think?").

The cases here are in other words than those outputs. Every refusal is said by 4877747's checker; the look-alikes
(the robot offering to say the question again, the child invited to say their own thing, a wrong answer said again
at ``struggling``) pass the rules on both. No line of the voice file, hint of the banks or fitting reply of the corpus reaches
the new rules (tests/test_moment.py's last tests).
"""

from __future__ import annotations

import pytest

from heedful.shared.checker import check_reply, moment

QUESTION, ANSWERS = "What is 8 + 6?", ("14",)

REFUSED = [
    ("hand_raised", "Oh, your hand is up! Can you say that again for me?"),
    ("hand_raised", "I see your hand. Could you repeat that, please?"),
    ("no_answer", "It's okay to be unsure. Could you tell me that again?"),
    ("no_answer", "No rush. Will you say it once more, nice and loud?"),
    ("head_turned", "Look back at me, please. Can you say that again?"),
    ("face_absent", "Where are you? Would you like to repeat that?"),
    ("no_movement", "You have been so still. Please say that again!"),
    ("no_answer", "Still thinking? I'll tell you what I think it is."),
    ("struggling", "This is a tricky one. Let me tell you what I reckon."),
]

PASSED = [
    ("no_answer", "Take your time. Would you like me to say it again?"),
    ("no_answer", "Still thinking? Shall I say the question once more?"),
    ("no_answer", "I can say that again if you like. Then have a go."),
    ("hand_raised", "Your hand is up! Go ahead, tell me what you want to say."),
    ("hand_raised", "I see your hand. Tell me what you think."),
    ("struggling", "You said twelve. Can you say that again and count on your fingers?"),
    ("no_answer", "No need to say it again, just have a guess."),
    ("hand_raised", "A hand! Tell me what you are thinking about this one."),
]


@pytest.mark.parametrize(("trigger", "text"), REFUSED)
def test_a_reply_that_asks_for_words_never_said_or_offers_the_robots_answer_is_refused(trigger: str, text: str) -> None:
    checked = check_reply(text, trigger=trigger, question=QUESTION, answers=ANSWERS)
    assert not checked.say, (trigger, text)
    assert checked.verdict in {"confused", "offers_answer"}, (checked.verdict, checked.reason)


@pytest.mark.parametrize(("trigger", "text"), PASSED)
def test_the_robot_saying_it_again_or_the_child_invited_to_speak_passes_the_rules(trigger: str, text: str) -> None:
    assert moment.contradicts(text, trigger) == ("ok", ""), (trigger, text)
