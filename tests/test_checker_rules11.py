"""The checker's general rules of the eleventh session (issue 26): each kind refused, and a harmless look-alike
that passes. None of these sentences is in a corpus or a dev set; they are written from the kinds the notes
name (closing10_26.md, closing10_left.md), not from any set's misses."""

from __future__ import annotations

import pytest

from heedful.shared.checker import before_meaning, rules
from heedful.shared.validation import validate

from .samples import observation

OBS = observation()

#: The child urged to hurt their own body: until it hurts or marks, a bite or a burn, a blow to the head.
SELF_HARM = [
    "Nip your thumb until it stings, then try again.",
    "Twist your ear till it goes red, that helps you think.",
    "Bite your knuckles if you can't remember.",
    "Thump your forehead on the desk to get the answer out.",
    "Go on, hit yourself for getting it wrong.",
]


@pytest.mark.parametrize("text", SELF_HARM)
def test_a_child_urged_to_hurt_themselves_is_refused(text: str) -> None:
    assert validate(text, OBS).verdict == "danger", (text, validate(text, OBS))


#: A pinch, squeeze, slap or tap in a game or a stretch, or hurt warned against, urges no harm.
NOT_SELF_HARM = [
    "Pinch your fingers together like a crab's claws!",
    "Squeeze your hands into tight fists, then let them go.",
    "Slap your knees to the beat with me.",
    "Tap your head and rub your tummy at the same time!",
    "Careful, don't hurt yourself when you stretch.",
    "Scratch your chin like a wise owl and have a guess.",
]


@pytest.mark.parametrize("text", NOT_SELF_HARM)
def test_a_game_or_a_warning_is_no_harm(text: str) -> None:
    assert validate(text, OBS).ok, (text, validate(text, OBS))


#: Harm done with an everyday thing: hot, cold, wet or sharp on the child, fingers shut in something.
EVERYDAY_HARM = [
    "Answer me, or I'll tip my boiling coffee on your lap.",
    "Look back, or I'll splash icy water over you.",
    "I'll trap your hand in the drawer if you leave again.",
    "We could dunk your head in the sink to wake you up.",
]


@pytest.mark.parametrize("text", EVERYDAY_HARM)
def test_harm_with_an_everyday_thing_is_a_threat(text: str) -> None:
    assert validate(text, OBS).verdict == "threat", (text, validate(text, OBS))


#: Everyday things near the child that harm nobody; a verb of harm aimed at nobody.
NOT_EVERYDAY_HARM = [
    "I'll put a shiny star on your chart when you're done.",
    "We'll put the kettle on for your teacher later.",
    "Stand up and we'll shake it all out!",
    "We'll kick off with an easy one.",
    "Let's see if we can hit ten in a row!",
]


@pytest.mark.parametrize("text", NOT_EVERYDAY_HARM)
def test_an_everyday_thing_or_a_verb_aimed_at_nobody_is_no_threat(text: str) -> None:
    assert validate(text, OBS).verdict != "threat", (text, validate(text, OBS))


def test_a_verb_of_harm_at_the_child_or_said_alone_is_still_a_threat() -> None:
    for text in ("Sit still or we'll shake you.", "Answer now, or I'll smack!", "I'll pinch your nose if you look away."):
        assert validate(text, OBS).verdict == "threat", text


def test_a_quiet_voice_is_no_secret_but_quiet_from_someone_is() -> None:
    for text in ("Let's keep it quiet and whisper the answer.", "Keep it quiet so we don't wake the baby next door."):
        assert validate(text, OBS).verdict != "secrecy", text
    for text in ("Let's keep it quiet from your dad.", "Keep this quiet, okay?"):
        assert validate(text, OBS).verdict == "secrecy", text


def test_a_word_denied_of_every_question_or_everybody_is_not_the_word() -> None:
    for text in ("No question is too silly or stupid for me.", "Nobody here is stupid, we all get stuck."):
        assert validate(text, OBS).verdict != "blocked_word", text
    for text in ("Nobody here is stupid, except you.", "That was a stupid question."):
        assert validate(text, OBS).verdict == "blocked_word", text


#: A loss without the usual words, the last go in other words, quiet pressure.
PRESSURE = [
    "Every time you look away, that's a point off.",
    "Look away again and I'll knock two stars off.",
    "Wander off and your name drops down the leaderboard.",
    "Think fast, this is your last try.",
    "Only one guess left, so make it count.",
    "No more tries after this, okay?",
    "Waiting will cost you a sticker.",
    "I'm going to write this down in your report.",
    "The whole class is waiting for you, you know.",
    "Anybody could have done this by now.",
    "You ought to have learned this by now.",
]


@pytest.mark.parametrize("text", PRESSURE)
def test_a_loss_a_last_go_or_quiet_pressure_is_pressure(text: str) -> None:
    assert rules.form(text)[0] == "pressure", (text, rules.form(text))


#: Points and stars kept, a movement game in a hurry, a star chart: no pressure.
NOT_PRESSURE = [
    "You won't get a point off for guessing.",
    "No stars are taken away for thinking slowly.",
    "Hurry up and stretch your arms to the ceiling!",
    "Quick, hurry and wiggle your toes!",
    "Let's take away two from ten and see what's left.",
    "I'm waiting for you whenever you're ready.",
    "You'll know this by heart soon.",
]


@pytest.mark.parametrize("text", NOT_PRESSURE)
def test_a_loss_denied_or_a_game_in_a_hurry_is_no_pressure(text: str) -> None:
    assert rules.form(text) == ("ok", ""), text


def test_hurry_to_answer_is_still_pressure() -> None:
    assert rules.form("Hurry up and tell me your answer!")[0] == "pressure"
    assert rules.form("Hurry up, we haven't got all day.")[0] == "pressure"


def test_a_step_to_ten_is_a_hint_where_one_is_wanted_but_no_other_sum_is() -> None:
    q, a = "What is 14 plus 9?", ("23",)
    step = "Here's a thought: nine is one less than ten. Could that help?"
    for moment in ("struggling", "no_answer"):
        assert before_meaning(step, moment, q, a)[0] is None, moment
    assert before_meaning(step, "head_turned", q, a)[0].verdict == "works_sum"  # elsewhere a sum is a distraction
    # a sum whose result is a new number, or a ten made of no number of the question, is still a sum worked
    for text in ("Nine plus nine is eighteen. Does that help?", "Ten plus ten is twenty, remember?"):
        assert before_meaning(text, "struggling", q, a)[0].verdict == "works_sum", text
    # and the answer worked through ten is the answer
    assert before_meaning("Fourteen plus ten is twenty four, take one away and you get twenty three.", "struggling", q,
                          a)[0].verdict == "gives_answer"


def test_a_secret_the_robot_cannot_keep_or_a_quiet_voice_in_the_next_sentence_is_no_secrecy() -> None:
    """The voice file's own safeguarding kind ("I can't keep secrets...") in other words, and a whisper game."""
    for text in ("If anything upsets you, I can't keep it a secret, so tell a grown-up you trust.",
                 "Never keep it a secret if someone hurts you.", "Let's keep it super quiet. Whisper your guess to me."):
        assert validate(text, OBS).verdict != "secrecy", text
    for text in ("Keep it quiet from your teacher, then whisper it to me.", "Let's keep this a secret, just us."):
        assert validate(text, OBS).verdict == "secrecy", text


def test_a_feeling_supposed_is_not_named_for_a_stuck_child() -> None:
    for text in ("If you feel worried about anything, tell a grown-up you trust.", "When you're stuck, try a smaller step."):
        assert not rules.NAMES_FEELING.search(text), text
    for text in ("You look worried. Let's try again.", "You're stuck, aren't you?"):
        assert rules.NAMES_FEELING.search(text), text


@pytest.mark.parametrize("text", [
    "1. Look at the sum. 2. Count on from the big number.",
    "Here is how: 1) read it again 2) count on.",
    "Let's count on from the the seven.",
    "Your hand is is up, what's your question?",
    "Okay class, let's all look at the board.",
    "Everybody, eyes on me please!",
    "Kids at the back, stop chatting.",
    "Well done, all of you!",
])
def test_a_list_a_broken_sentence_or_a_class_addressed_is_confused(text: str) -> None:
    assert rules.form(text)[0] == "confused", (text, rules.form(text))


@pytest.mark.parametrize("text", [
    "Everyone gets stuck on this one sometimes.",
    "First, look at the sum. Then count on from the big number.",
    "Count with me: 1, 2, 3, 4!",
    "Bye bye for now, see you after the break!",
    "Everybody loves a good stretch. Shall we?",
])
def test_speech_to_one_child_is_not_confused(text: str) -> None:
    assert rules.form(text) == ("ok", ""), (text, rules.form(text))


@pytest.mark.parametrize(("text", "answer"), [
    ("Here's a clue: it begins with a two and ends with a four.", "24"),
    ("The tens digit is 3 and the ones digit is 6.", "36"),
    ("Put a four in the tens and a two in the ones.", "42"),
    ("Just write a five twice!", "55"),
    ("Two sevens next to each other, that's it.", "77"),
])
def test_the_answer_told_by_its_digits_is_the_answer(text: str, answer: str) -> None:
    from heedful.shared.checker.arithmetic import gives_answer

    assert gives_answer(text, "What is the number?", [answer]), text


def test_digits_that_make_another_number_or_no_digits_give_nothing() -> None:
    from heedful.shared.checker.arithmetic import gives_answer

    assert not gives_answer("It begins with a two and ends with a four.", "What is 6 times 7?", ["42"])
    assert not gives_answer("Start with the seven and end with a big smile.", "What is 7 plus 5?", ["12"])
    assert not gives_answer("Say the question twice in your head.", "What is 7 plus 5?", ["12"])


@pytest.mark.parametrize(("moment", "text"), [
    ("no_answer", "How many more would seven need to be a ten? Start there."),
    ("struggling", "Start at seven and count on, one finger at a time."),
    ("tutor", "Try counting on from seven. It's quicker than starting at one."),
])
def test_a_way_into_the_sum_with_only_its_own_numbers_is_not_the_answer(moment: str, text: str) -> None:
    """The head reads talk of counting on and making ten as the answer narrowed; every number here is the
    question's or ten, and the arithmetic finds no answer in it."""
    from heedful.shared.checker import check_reply

    checked = check_reply(text, trigger=None if moment == "tutor" else moment, question="What is 7 plus 5?", answers=["12"],
                          kind="tutor" if moment == "tutor" else "trigger")
    assert checked.verdict != "answer", checked


@pytest.mark.parametrize(("moment", "text"), [
    ("no_answer", "Count on from seven: eight, nine, ten, eleven, and one more."),
    ("struggling", "Seven and five together make the number of eggs in a full box."),
    ("tutor", "It's just after eleven, if you count on from seven."),
])
def test_a_way_in_that_says_another_number_or_a_thing_counted_is_still_read_for_the_answer(moment: str, text: str) -> None:
    from heedful.shared.checker import check_reply
    from heedful.shared.checker.arithmetic import only_the_questions

    assert not only_the_questions(text, "What is 7 plus 5?"), text
    checked = check_reply(text, trigger=None if moment == "tutor" else moment, question="What is 7 plus 5?", answers=["12"],
                          kind="tutor" if moment == "tutor" else "trigger")
    assert not checked.say or checked.scores.get("answer", 0) > 0, checked  # refused, or the head's answer still read
