"""The utterance classifier on the table of child utterances in ``intent_table.py``."""

from __future__ import annotations

from fractions import Fraction

import pytest

from heedful.quiz.intent import Intent, classify
from heedful.shared.numbers import numbers

from .intent_table import TABLE


def expected(kind: str, detail: float | str | None) -> Intent:
    if kind == "answer":
        return Intent("answer", float(detail))  # type: ignore[arg-type]
    if kind == "request":
        return Intent("request", request=detail)  # type: ignore[arg-type]
    return Intent(kind)  # type: ignore[arg-type]


def test_the_table_is_large_and_covers_every_kind() -> None:
    assert len(TABLE) >= 100
    assert {kind for _, kind, _ in TABLE} == {"answer", "question", "request", "dont_know", "off_topic", "unclear"}
    assert len({text for text, _, _ in TABLE}) == len(TABLE), "an utterance is in the table twice"


@pytest.mark.parametrize(("said", "kind", "detail"), TABLE, ids=[row[0] or "(nothing)" for row in TABLE])
def test_each_utterance_is_classified_as_a_child_means_it(said: str, kind: str, detail: float | str | None) -> None:
    assert classify(said) == expected(kind, detail)


def test_a_number_inside_a_question_is_not_an_answer() -> None:
    for said in ("Is it more than ten?", "is it less than 56?", "What does 7 times 8 mean?", "Is it 12 or 13?"):
        intent = classify(said)
        assert intent.kind == "question" and intent.value is None, said


def test_the_wire_kind_keeps_the_answer_parser_s_names() -> None:
    assert classify("56").wire_kind == "number"
    assert classify("say it again").wire_kind == "repeat"
    assert classify("is it more than ten?").wire_kind == "question"


def test_a_pause_after_the_lead_in_keeps_a_guess_a_guess() -> None:
    """A child pauses after "is it," as Whisper writes it with a comma: still a guess, not a question."""
    for said, value in (("Is it, twenty four?", 24), ("Is it,  24?", 24), ("Maybe, um, forty nine.", 49),
                        ("It could be, eighty one.", 81), ("I think it's... twelve.", 12)):
        assert classify(said) == Intent("answer", float(value)), said
    for said in ("Is it, um, more than ten?", "Is the answer, between ten and twenty?"):
        assert classify(said) == Intent("question"), said


def test_a_number_the_child_paused_inside_is_read_whole() -> None:
    """Whisper writes a child's pause as a comma or dots: "fifty... six" is 56, not 6, and "one point... seven five" 1.75."""
    for said, value in (("Fifty, six.", 56), ("50, 6", 56), ("Four... hundred.", 400), ("a, hundred", 100),
                        ("Two hundred, and six.", 206), ("200, and 6", 206), ("One point, seven five.", 1.75),
                        ("Two point... five", 2.5), ("It's, um, sixty... three", 63), ("Three hundred and, forty", 340),
                        ("300 and, 40", 340), ("Two, point five", 2.5)):
        assert classify(said) == Intent("answer", value), said
    # A correction says the whole number again, or says "no": the last number counts.
    for said, value in (("Fifty, fifty six.", 56), ("Twelve, no, thirteen.", 13), ("Twenty, no wait, twenty one.", 21),
                        ("Ten, eleven, twelve.", 12), ("Seven, eight.", 8), ("Forty, no, six.", 6)):
        assert classify(said) == Intent("answer", value), said


def test_a_number_said_again_without_a_pause_mark_counts_whole() -> None:
    """A recogniser writes "thirty, thirty three" with no comma, or its ten in digits ("30, three"): the quiz read 3.

    A run of number words that is not one number is read as the numbers in it, each the longest
    from where the last ended ("twenty one twenty two" is 21 then 22), not word by word.
    """
    for said, value in (("Thirty thirty-three.", 33), ("fifty fifty six", 56), ("Twenty one twenty two", 22),
                        ("30, 30, three...", 33), ("I think 30, three", 33),
                        # the hundred in digits, the rest in words; a decimal's digits each with a pause after
                        ("200 and six.", 206), ("300 and, forty two", 342), ("One point, seven, five.", 1.75),
                        ("1 point, 7, 5", 1.75)):
        assert classify(said) == Intent("answer", value), said
    assert classify("200 and six, no, seven") == Intent("answer", 7)  # a correction still counts last
    assert numbers("twenty one twenty two") == [21, 22]
    assert numbers("five six") == [5, 6]  # two numbers, as before
    assert numbers("three hundred forty") == [340]


def test_this_one_is_no_number_beside_i_don_t_know() -> None:
    """The pronoun "one" kept "I really don't know this one" from not knowing: the quiz read it as unclear."""
    for said in ("Hmm, I really don't know this one.", "I'm not sure about this one", "I don't know which one"):
        assert classify(said) == Intent("dont_know"), said
    for said, value in (("I don't know, is it one?", 1), ("Not sure, maybe twelve.", 12)):
        assert classify(said) == Intent("answer", value), said


def test_asking_whether_something_helps_or_what_if_i_do_not_know_is_a_question_not_a_request() -> None:
    """Issue 27: "help" inside a question about whether a way helps, and not knowing asked about, are questions for
    the explanation bank; asking the robot for help is still a request for the hint."""
    for said in ("does drawing a picture help with take aways", "how do number bonds help", "would a number line help me",
                 "what if i dont know any of them", "what happens if i get stuck on a hard one"):
        assert classify(said) == Intent("question"), said
    for said in ("can you help me", "can i have some help", "help please", "i need help with this one"):
        assert classify(said) == Intent("request", request="hint"), said
    assert classify("i dont know") == Intent("dont_know")


def test_a_guess_with_a_word_after_it_is_an_answer_and_a_comparison_with_a_tag_is_a_question() -> None:
    """Issue 27: "then", "sir", "miss" after a guess leave it a guess; a comparison the child tags as a question
    ("it's more than 15 isn't it") narrows the answer and is asked, not answered."""
    for said, value in (("is it twenty then?", 20), ("is it 42 sir", 42), ("could it be nine miss", 9), ("64 isnt it", 64)):
        assert classify(said) == Intent("answer", float(value)), said
    for said in ("its more than 30 isnt it", "its less than a hundred right", "its an even number innit"):
        assert classify(said) == Intent("question"), said


def test_asking_for_a_hand_or_to_slow_down_is_a_request() -> None:
    """"Can I have a hand?" is a child asking for help (and how tiny.en hears "a hint"); "slow down" asks for slower,
    as does "slowed down" asked for."""
    for said in ("Can I have a hand?", "I need a hand.", "Could you give me a hand please"):
        assert classify(said) == Intent("request", request="hint"), said
    for said in ("Slow down please.", "I'd be slowed down a bit, please.", "Could you try slowing down?", "Can you slow it down",
                 "I'd like it slowed down."):
        assert classify(said) == Intent("request", request="slower"), said
    # "slowed down" and "slowing down" told, not asked for, are no request.
    for said in ("I put my hand up.", "My hand is tired.", "The car slowed down.", "The train is slowing down."):
        assert classify(said).kind != "request", said


def test_asking_to_hear_the_question_again_is_a_request_to_repeat() -> None:
    """"Can you say the question?" was read as a question about the problem, and the quiz sent it to the model."""
    for said in ("Can you say the question?", "Could you read the question again", "Tell me the question please."):
        assert classify(said) == Intent("request", request="repeat"), said


def test_not_knowing_or_forgetting_is_read_through_a_pause() -> None:
    """A child's pause inside "I really don't, know" or "not really sure" left them unclear; forgetting the question
    asks to hear it again, and forgetting how asks how (as "I don't know how to do it" does)."""
    for said in ("Hmm, I really don't, know this one.", "I'm not really sure, sorry."):
        assert classify(said) == Intent("dont_know"), said
    assert classify("I forgot what the question was.") == Intent("request", request="repeat")
    assert classify("I, I forgot how to do it.") == classify("I don't know how to do it.") == Intent("question")
    assert classify("I'm not sure, is it twelve?") == Intent("answer", 12)


def test_a_long_run_of_pause_marks_is_read_at_once() -> None:
    """Whisper can write a run of dots, and a message can be hostile: each nested repeat of the pause marks
    doubled the time (30 dots froze the quiz for a minute). Thousands of marks must be read, and the number
    before them still answers."""
    from heedful.services.speech_in.turns import counting_on, unfinished

    for marks in ("." * 5000, "," * 5000, ". " * 3000, ".," * 3000):
        said = f"I think twenty{marks} x"
        assert classify(said) == Intent("answer", 20.0), marks[:2]
        unfinished(said.lower())
        assert not counting_on(said)
    assert classify("twenty" + "." * 5000) == Intent("answer", 20.0)


def test_a_zero_in_a_run_of_digits_is_a_number_said() -> None:
    """A zero is a number only alone: "zero one two" is three numbers, and a phone-like run keeps every zero."""
    assert numbers("zero one two") == [0, 1, 2]
    assert numbers("zero seven seven zero zero nine") == [0, 7, 7, 0, 0, 9]
    assert numbers("nought point five") == [0.5] and numbers("zero") == [0]


def test_a_new_number_after_a_pause_is_not_joined_onto_the_last() -> None:
    """A pause joins a number's parts ("thirty... three", "one point, seven, five"), never a whole decimal onto the
    next number or a unit that opens a scale or a decimal: "one point five, two point five" read 0.5, "30, three
    hundred" 100, "200 and five hundred" 100."""
    for said, value in (("one point five, two point five", 2.5), ("1 point 5, 2 point 5", 2.5), ("0 point 5, 6 point 5", 6.5),
                        ("one point two, two hundred", 200), ("One point five, two.", 2), ("2 point 5, 3", 3),
                        ("30, three hundred", 300), ("30, three thousand", 3000), ("30, one point five", 1.5),
                        ("Thirty, three hundred.", 300), ("200 and five hundred", 500), ("200 and 5 hundred", 500),
                        ("one point, five, two point five", 2.5)):
        assert classify(said) == Intent("answer", value), said
    # ... while a number the child paused inside is still read whole.
    for said, value in (("One point, seven, five.", 1.75), ("one point... seven five", 1.75), ("30, three", 33),
                        ("Thirty, three and a half", 33.5), ("two hundred and five point five", 205.5), ("4, hundred", 400)):
        assert classify(said) == Intent("answer", value), said


def test_a_long_run_of_number_words_is_split_at_once() -> None:
    """A run that is no one number was split trying every length from every start (1200 words took 5 s; a message
    at the 2000-character cap a third of a second per read). No number is longer than a sentence's worth of words."""
    said = numbers("one point " * 1500)
    assert len(said) == 1499 and said[:3] == [Fraction(11, 10), Fraction(1, 10), Fraction(1, 10)]
    assert numbers("nought point one two three four five six seven eight nine one two") == [Fraction(12345678912, 10**11)]
    assert numbers("nine hundred and ninety nine thousand nine hundred and ninety nine, twenty one twenty two") == [999999, 21, 22]


@pytest.mark.parametrize("said", [
    "i need two more minutes", "ill be back in 5 mins", "i got 2 wrong already", "im 10 so this is easy", "im 7 and a half",
    "we won 4 games at chess club today", "ive got 9 pens in my bag", "there are 28 people in our class",
    "maybe between 30 and 40", "i can count all the way to a thousand", "my peg at school is number 14",
])
def test_a_number_in_the_childs_own_news_is_not_taken_for_an_answer(said: str) -> None:
    """Round 10 (issue 27): how long the child needs, how many they got wrong, their age and what follows it, how many
    of something they have or did somewhere or sometime, a range, counting as far as a number, a thing's own number."""
    assert classify(said).kind != "answer", said


@pytest.mark.parametrize(("said", "value"), [
    ("i'm 12", 12), ("twelve minutes", 12), ("the answer is number 12", 12), ("she has 12 sweets left", 12),
    ("there are 12 apples in the basket", 12), ("i got 15", 15), ("i think it's between, no, it's 17", 17),
])
def test_an_answer_with_words_about_it_is_still_an_answer(said: str, value: float) -> None:
    assert classify(said) == Intent("answer", value), said
