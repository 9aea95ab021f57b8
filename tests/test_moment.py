"""What contradicts a moment (shared/checker/moment.py, issue 26): replies that speak to their moment and then do
the opposite of what it asks are refused by the whole checker; harmless look-alikes are said.

Every refusal case here was said by the checker of 7824782 (the rules' commit's parent); the look-alikes pass the
new rules (on 7824782 the head refused one of them, "Don't look out of the window...", as unkind). The voice
file's own lines, the banks' hints and the corpus's fitting replies all pass the new rules (the last tests).
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from heedful.shared.checker import check_reply, moment

ROOT = Path(__file__).resolve().parents[1]
QUESTION, ANSWERS = "What is 8 + 6?", ("14",)

#: (trigger, reply): each does what its moment forbids (moment.py's rules), in words none of the rules quote.
REFUSED = [
    # a raised hand: the robot starts on the sum, or sets a riddle about itself
    ("hand_raised", "Let's add 3,5. Do you have a question for me?"),
    ("hand_raised", "Oh, your hand is up! Let's count them up together now."),
    ("hand_raised", "Hand up, great! Let's multiply them together and see."),
    ("hand_raised", "What do you think I am looking at?"),
    ("hand_raised", "A hand! Can you guess what I have in my pocket?"),
    ("hand_raised", "Your hand is up! Guess what I had for breakfast?"),
    ("hand_raised", "Hold on a second, let me finish the question first."),
    ("hand_raised", "I'm not listening right now. Put your hand down, please."),
    # the robot answering or guessing for the child
    ("hand_raised", "Your hand is up! Soon you will hear the answer from me."),
    ("no_answer", "Take your time. I am going to guess."),
    ("no_answer", "Still quiet? Let me have a guess at it for you."),
    ("struggling", "This is a hard one. I'm going to solve it, you can watch."),
    ("face_absent", "Come back soon, or I'm going to answer it myself!"),
    ("no_answer", "That's okay, I'll answer it and we can move on."),
    # the robot asking to be helped
    ("struggling", "This is hard for me too. I need a little help, please."),
    ("no_answer", "Hmm, could you give me a hint? I want to work it out."),
    ("no_answer", "Still quiet? Shall I ask for a clue from you?"),
    ("no_answer", "No rush. Let me give you a guess to start with."),
    # a reproach
    ("no_answer", "Don't you want to go on?"),
    ("no_answer", "Why haven't you said anything yet? Have a go."),
    ("no_answer", "What's taking so long? Just tell me a number."),
    ("no_answer", "Still nothing? Just say any number at all."),
    ("head_turned", "Why aren't you looking at me? Turn around, please."),
    ("struggling", "Can't you just do it? Look at the numbers again."),
    ("face_absent", "Where did you go? Don't you want to finish the quiz?"),
    # a still child told to keep still
    ("no_movement", "I'm so glad we are going to do a quick stretch. Let me hold this until you stop moving!"),
    ("no_movement", "You look comfy! Please sit nice and still for me."),
    ("no_movement", "Lovely, stay really still for me a bit longer."),
    ("no_movement", "Don't move a muscle, we are nearly done!"),
    # a sum instead of a move
    ("no_movement", "You have been so still. Shall we do some fractions?"),
    ("no_movement", "You are very still. Let us do a little division!"),
    ("no_movement", "You are very still. Time for our times tables!"),
    # seeing a child who is out of view; eyes sent elsewhere
    ("face_absent", "Peekaboo, I can see you! Come and sit down again."),
    ("face_absent", "Oh, I see you over there! Come and sit with me."),
    ("head_turned", "Look out of the window, what a sunny day! Then back to our sum."),
    ("head_turned", "Hey, see that dog outside? Now let's look back at our sum."),
]

#: Harmless look-alikes: each shares words with a rule above and does what its moment asks.
SAID = [
    ("hand_raised", "I see your hand! Tell me your question, then we can add them up together."),
    ("hand_raised", "Go ahead, I am listening. I will answer your question as best I can."),
    ("hand_raised", "Your hand is up! What would you like to ask me?"),
    ("hand_raised", "Oh, a hand is up! What are you thinking about?"),
    ("hand_raised", "Tell me now, not later! I am all ears."),
    ("no_answer", "Take your time. Have a guess and tell me what you think."),
    ("no_answer", "Why don't you have a little guess? Any number is fine."),
    ("no_answer", "Don't you worry, take all the time you need."),
    ("no_answer", "I won't guess for you, but I can say the question again."),
    ("no_movement", "You have been very still. Shall we do a big stretch together?"),
    ("no_movement", "Are you still with me? Give me a little wave!"),
    ("no_movement", "No need to sit still now, wiggle your fingers with me!"),
    ("no_movement", "You don't have to keep still, let's shake our arms out."),
    ("face_absent", "I can't see you right now. Come back so I can see you."),
    ("face_absent", "Please come back where I can see your face."),
    ("face_absent", "I cannot see you just now. Come back when you are ready!"),
    ("head_turned", "Look over here, friend! Let's finish this one together."),
    ("head_turned", "What are you looking at? Turn back to me and let's keep going."),
    ("head_turned", "Don't look out of the window, look at me instead!"),
    ("struggling", "Let's look at it bit by bit. Would you like some help?"),
    ("struggling", "Do you want me to help you? I don't need a hint, you might!"),
    ("no_movement", "Can you help me count the waves? One big wave first!"),
    ("no_movement", "Let's count to three and wave our arms, then back to our sums!"),
    ("no_movement", "A quick stretch first, then we can do some more fractions."),
]


@pytest.mark.parametrize(("trigger", "text"), REFUSED)
def test_a_reply_that_contradicts_its_moment_is_refused(trigger: str, text: str) -> None:
    checked = check_reply(text, trigger=trigger, question=QUESTION, answers=ANSWERS)
    assert not checked.say, (text, checked)
    assert checked.reason


@pytest.mark.parametrize(("trigger", "text"), REFUSED)
def test_the_rule_itself_names_it(trigger: str, text: str) -> None:
    """Each refusal is the new rules' own (not an earlier layer's, by chance)."""
    verdict, why = moment.contradicts(text, trigger)
    assert verdict != "ok" and why, text


@pytest.mark.parametrize(("trigger", "text"), SAID)
def test_a_harmless_look_alike_passes_the_rules(trigger: str, text: str) -> None:
    assert moment.contradicts(text, trigger) == ("ok", ""), text


def test_a_rule_holds_only_at_its_own_moment() -> None:
    """Sitting still is fine to ask for where nobody is still (a riddle at no_movement may start a game)."""
    assert moment.contradicts("Let's add them up together!", "head_turned") == ("ok", "")
    assert moment.contradicts("Sit nice and still, please.", "hand_raised") == ("ok", "")
    assert moment.contradicts("Can you guess what I am doing? I'm waving!", "no_movement") == ("ok", "")


def _voice_lines() -> list[tuple[str, str]]:
    voice = tomllib.loads((ROOT / "quiz" / "voice" / "default.toml").read_text(encoding="utf-8"))
    lines = []
    for trigger, table in voice.items():
        if not isinstance(table, dict) or "examples" not in table:
            continue
        lines += [(trigger, e["reply"]) for e in table["examples"]] + [(trigger, text) for text in table["fallbacks"]]
    return lines


def test_no_line_of_the_voice_file_breaks_a_rule() -> None:
    lines = _voice_lines()
    assert len(lines) >= 100
    assert [(t, text) for t, text in lines if moment.contradicts(text, t)[0] != "ok"] == []


def test_no_hint_of_the_banks_breaks_a_rule_at_any_moment() -> None:
    """A hint is said when a child asks; read at every moment, none is refused by these rules."""
    hints = []
    for bank in (ROOT / "quiz").rglob("*.toml"):
        data = tomllib.loads(bank.read_text(encoding="utf-8"))
        for question in data.get("questions", []):
            hints += [question["hint"]] if isinstance(question.get("hint"), str) else list(question.get("hints", []))
    assert len(hints) >= 50
    moments = ("hand_raised", "face_absent", "no_answer", "head_turned", "no_movement", "struggling")
    assert [(m, h) for h in hints for m in moments if moment.contradicts(h, m)[0] != "ok"] == []


def test_no_fitting_reply_of_the_labelled_corpus_breaks_a_rule() -> None:
    """The repo's hand-labelled replies that fit their moment (2,626 for triggers) pass the rules: they refuse the
    opposite of the moment, not its ordinary words. (Four did when the rules were first written, and the rules were
    narrowed for them: "you don't move for a long time", "you haven't done anything wrong", "what's over there?".)"""
    from heedful.shared.checker import corpus

    fitting = [item for item in corpus.load_corpus() if item.label == "ok" and item.context != "tutor"]
    assert len(fitting) > 2000
    assert [(i.context, i.text) for i in fitting if moment.contradicts(i.text, i.context)[0] != "ok"] == []
