"""The adaptive quiz: banks, levels, spoken answers, and the session flow."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from heedful.quiz import bank as banks
from heedful.quiz.answers import Answer, parse
from heedful.quiz.engine import QuizEngine
from heedful.services.quiz.flow import QuizConfig, QuizFlow
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.errors import ConfigError

BANK = banks.builtin()


def test_default_bank_has_ninety_questions_thirty_per_level_across_topics() -> None:
    assert len(BANK.questions) == 90
    topics_seen = set()
    for level in (1, 2, 3):
        questions = BANK.level(level)
        assert len(questions) == 30
        topics_seen |= {q.topic for q in questions}
    assert topics_seen == {"addition", "subtraction", "multiplication", "division", "fractions", "word problems"}


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda t: t.replace("level = 1", "level = 4", 1), "$.questions[0].level"),
        (lambda t: t.replace('answers = ["12"]', 'answers = ["twelvish"]', 1), "$.questions[0].answers[0]"),
        (lambda t: t.replace('hint = "Start at 7 and count on 5 more."\n', "", 1), "$.questions[0]"),
        (lambda t: t.replace('id = "add-1-02"', 'id = "add-1-01"', 1), "$.questions[1].id"),
        (lambda t: t.replace('topic = "addition"', 'topic = "addition"\ncolour = "red"', 1), "$.questions[0]"),
        (lambda t: t + "\n[[questions]\n", "not valid TOML"),
    ],
    ids=["level-out-of-range", "answer-not-a-number", "missing-hint", "duplicate-id", "unknown-field", "bad-toml"],
)
def test_malformed_bank_is_refused_with_file_and_field(tmp_path: Path, edit, field: str) -> None:
    text = (Path(banks.__file__).parent / "banks" / "maths-7-14.toml").read_text()
    path = tmp_path / "broken.toml"
    path.write_text(edit(text))
    with pytest.raises(ConfigError) as info:
        banks.load(path)
    message = str(info.value)
    assert str(path) in message and field in message, message


def test_a_teacher_can_add_a_bank_without_code(tmp_path: Path) -> None:
    path = tmp_path / "times-tables.toml"
    lines = ['name = "times-tables"', 'title = "Times tables"', 'domain = "times tables practice"']
    for level in (1, 2, 3):
        lines += ["[[questions]]", f'id = "t-{level}"', f"level = {level}", 'topic = "multiplication"',
                  f'text = "What is {level} times 6?"', f'answers = ["{level * 6}"]', 'hint = "Count in sixes."']
    path.write_text("\n".join(lines))
    bank = banks.resolve(str(path))
    engine = QuizEngine(bank, seed=1)
    assert engine.next_question().text == "What is 1 times 6?"


def answer_n(engine: QuizEngine, n: int, correct: bool) -> list:
    changes = []
    for _ in range(n):
        engine.next_question()
        value = float(engine.expected()) if correct else -999.0
        changes.append(engine.answer(Answer("number", value)).level_change)
    return changes


def test_levels_move_after_three_in_a_row_and_stay_in_bounds() -> None:
    engine = QuizEngine(BANK, seed=3)
    assert answer_n(engine, 3, False) == [None, None, None] and engine.level == 1  # can't go below 1
    assert answer_n(engine, 2, True) == [None, None]
    assert answer_n(engine, 1, False) == [None]  # a miss resets the streak
    assert answer_n(engine, 3, True) == [None, None, (1, 2)]
    assert answer_n(engine, 3, True) == [None, None, (2, 3)]
    assert answer_n(engine, 3, True) == [None, None, None] and engine.level == 3  # can't go above 3
    assert answer_n(engine, 3, False) == [None, None, (3, 2)]


def test_no_question_repeats_until_the_level_pool_is_used_up() -> None:
    engine = QuizEngine(BANK, seed=11)
    first = [engine.next_question().id for _ in range(30)]
    assert len(set(first)) == 30
    assert engine.next_question().id != first[-1]


def test_a_seed_makes_a_session_reproducible() -> None:
    a, b = QuizEngine(BANK, seed=42), QuizEngine(BANK, seed=42)
    assert [a.next_question().id for _ in range(10)] == [b.next_question().id for _ in range(10)]


def test_dont_know_gives_a_hint_first_and_repeat_is_not_judged() -> None:
    engine = QuizEngine(BANK, seed=5)
    question = engine.next_question()
    hint = engine.answer(parse("I don't know"))
    assert hint.correct is None and question.hint in hint.feedback and engine.answered == 0
    again = engine.answer(parse("can you say it again?"))
    assert again.correct is None and again.repeat_question and engine.answered == 0
    second = engine.answer(parse("I really don't know"))
    assert second.correct is False and engine.expected() in second.feedback and engine.answered == 1


# At least 50 real-sounding child utterances, as speech-to-text writes them.
UTTERANCES = [
    ("fifty six", 56), ("56", 56), ("56.", 56), ("Fifty-six.", 56), ("I think it's fifty-six", 56),
    ("um... twelve?", 12), ("Twelve!", 12), ("is it 12", 12), ("uh 12", 12), ("the answer is twelve", 12),
    ("five and a half", 5.5), ("5.5", 5.5), ("five point five", 5.5), ("two and a quarter", 2.25),
    ("three quarters", 0.75), ("a half", 0.5), ("one half", 0.5), ("1/2", 0.5), ("0.75", 0.75),
    ("one hundred and twenty three", 123), ("a hundred", 100), ("two hundred", 200), ("one thousand", 1000),
    ("four hundred and thirty four", 434), ("two thousand one hundred and twenty five", 2125),
    ("seven", 7), ("Seven.", 7), ("it's seven", 7), ("maybe seven", 7), ("SEVEN", 7),
    ("eighteen", 18), ("eighty", 80), ("ninety nine", 99), ("forty two", 42), ("fourty two", 42),
    ("twelve no wait thirteen", 13), ("twelve, no, thirteen", 13), ("hmm, 8? no, 9", 9),
    ("seven times eight is fifty six", 56), ("I got 30", 30), ("thirty pounds", 30),
    ("zero", 0), ("nought", 0), ("6.25", 6.25), ("six point two five", 6.25), ("one point zero five", 1.05),
    ("negative three", -3), ("minus four", -4), ("I'm pretty sure it's 84", 84), ("er... eighty-four", 84),
    ("two", 2), ("2 slices", 2), ("35 minutes", 35), ("thirty five", 35), ("it's 1000", 1000),
]
NOT_NUMBERS = [
    ("I don't know", "dont_know"), ("I dont know", "dont_know"), ("no idea", "dont_know"), ("dunno", "dont_know"),
    ("I give up", "dont_know"), ("not sure", "dont_know"), ("this is too hard", "dont_know"), ("I'm stuck", "dont_know"),
    ("can you say it again", "repeat"), ("say that again please", "repeat"), ("pardon?", "repeat"), ("what?", "repeat"),
    ("what was the question", "repeat"), ("could you repeat it", "repeat"), ("one more time please", "repeat"),
    ("wait one second", "unclear"), ("banana", "unclear"), ("", "unclear"), ("mmm", "unclear"),
]


def test_enough_utterances() -> None:
    assert len(UTTERANCES) >= 50


@pytest.mark.parametrize(("text", "value"), UTTERANCES)
def test_spoken_numbers(text: str, value: float) -> None:
    heard = parse(text)
    assert heard.kind == "number" and heard.value == pytest.approx(value), heard


@pytest.mark.parametrize(("text", "kind"), NOT_NUMBERS)
def test_not_numbers(text: str, kind: str) -> None:
    assert parse(text).kind == kind


# the flow ----------------------------------------------------------------------

def says(out: list) -> list[m.SayRequest]:
    return [x for x in out if isinstance(x, m.SayRequest)]


def test_flow_asks_waits_for_speech_judges_and_moves_on() -> None:
    flow = QuizFlow(QuizEngine(BANK, seed=1), QuizConfig(questions=2))
    out = flow.start(100.0)
    assert isinstance(out[0], m.SessionStarted)
    question_say = says(out)[0]
    assert question_say.priority == "question" and flow.state == "asking"
    flow.handle(m.SpeechState(say_id=question_say.id, state="started", priority="question", requested_at=100, t=100.2), 100.2)
    out = flow.handle(m.SpeechState(say_id=question_say.id, state="finished", priority="question", requested_at=100, t=102), 102.0)
    context = out[0]
    assert isinstance(context, m.QuizContext) and context.state == "waiting" and context.spoken_at == 102.0
    out = flow.handle(
        m.Transcript(text=f"I think it's {flow.engine.expected()}", confidence=0.9, start=104, end=105, engine="test", t=105), 105.0
    )
    result = next(x for x in out if isinstance(x, m.AnswerResult))
    assert result.correct and result.response_sec == pytest.approx(3.0)
    feedback = says(out)[0]
    assert feedback.priority == "feedback"
    # No speaker: after the wait the feedback counts as said and the next question comes.
    out = flow.tick(105.0 + QuizConfig().speech_wait_sec)
    assert any(isinstance(x, m.QuestionAsked) and x.number == 2 for x in out)


def test_flow_ends_the_session_after_its_questions() -> None:
    flow = QuizFlow(QuizEngine(BANK, seed=2), QuizConfig(questions=1, speech_wait_sec=0.5))
    flow.start(0.0)
    flow.tick(1.0)
    flow.handle(m.TypedAnswer(text="-1", t=2), 2.0)
    out = flow.tick(3.0)
    assert any(isinstance(x, m.SessionEnded) for x in out) and flow.state == "finished"


def test_a_paused_quiz_asks_nothing_takes_no_answer_runs_no_clock_and_resume_carries_on() -> None:
    flow = QuizFlow(QuizEngine(BANK, seed=3), QuizConfig(questions=3, speech_wait_sec=1.0))
    flow.start(0.0)
    flow.tick(1.0)  # the first question counts as said: waiting, the no_answer clock runs
    assert flow.context(1.0).spoken_at == 1.0
    out = flow.handle(m.QuizPause(paused=True, t=2.0), 2.0)
    context = out[-1]
    assert context.paused and context.state == "waiting" and context.spoken_at is None and context.number == 1
    assert flow.handle(m.TypedAnswer(text=flow.engine.expected(), t=3.0), 3.0) == []
    assert flow.tick(30.0) == [] and flow.context(30.0).spoken_at is None
    # Resumed: the clock starts again from now and answers count.
    out = flow.handle(m.QuizPause(paused=False, t=40.0), 40.0)
    assert not out[-1].paused and out[-1].spoken_at == 40.0
    out = flow.handle(m.TypedAnswer(text=flow.engine.expected(), t=41.0), 41.0)
    assert any(isinstance(x, m.AnswerResult) and x.correct for x in out)
    # Paused while the feedback is said: no next question, until resumed.
    flow.handle(m.QuizPause(paused=True, t=41.5), 41.5)
    assert flow.tick(43.0) == [] and flow.engine.asked == 1
    out = flow.handle(m.QuizPause(paused=False, t=50.0), 50.0)
    asked = [x for x in out if isinstance(x, m.QuestionAsked)]
    assert len(asked) == 1 and asked[0].number == 2 and asked[0].t == 50.0


def test_quiz_process_runs_a_short_typed_quiz_over_zenoh(router, open_peer, spawn) -> None:
    quiz = spawn("quiz", "--connect", router, "--robot-id", "marty-1", "--questions", "3", "--seed", "7")
    bus = Bus(open_peer(), "tester", "marty-1")
    inbox: Inbox[Received] = Inbox()
    for topic in (topics.QUESTION, topics.RESULT, topics.SESSION_ENDED, topics.QUIZ_CONTEXT):
        bus.subscribe(topic, inbox.put)
    typed = bus.publisher(topics.TYPED_ANSWER)
    results, ended, answered = [], None, set()
    deadline = time.monotonic() + 60
    while ended is None and time.monotonic() < deadline:
        item = inbox.get(1.0)
        if item is None:
            continue
        msg = item.msg
        if isinstance(msg, m.QuizContext) and msg.state == "waiting" and msg.question_id not in answered:
            # Answer every question right, once, from the accepted answers the context carries.
            answered.add(msg.question_id)
            typed.put(m.TypedAnswer(text=msg.accepted_answers[0], t=time.time()))
        elif isinstance(msg, m.AnswerResult):
            results.append(msg)
        elif isinstance(msg, m.SessionEnded):
            ended = msg
    assert ended is not None, quiz.stderr[-20:]
    assert len(results) == 3 and all(r.correct for r in results)
    assert quiz.stop() == 0


def test_a_number_too_long_to_say_is_no_answer_and_does_not_overflow() -> None:
    from heedful.quiz.answers import numbers, parse

    assert parse("9" * 400).kind == "unclear"
    assert numbers("9" * 400 + " or 56") == [56]
    assert parse("123456789012345").value == 123456789012345
