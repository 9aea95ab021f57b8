"""The quiz talks with the child: questions go to the tutor, requests are done, the quiz resumes.

These drive the quiz flow on a scripted clock (no I/O), with the engagement
state machine beside it where the no-answer clock matters.
"""

from __future__ import annotations

import re

import pytest

from heedful.quiz import bank as banks
from heedful.quiz.engine import QuizEngine
from heedful.services.engagement.config import EngagementConfig
from heedful.services.engagement.manager import EngagementManager
from heedful.services.quiz.flow import QuizConfig, QuizFlow
from heedful.shared import messages as m

from .samples import observation

BANK = banks.builtin()


def says(out: list) -> list[m.SayRequest]:
    return [x for x in out if isinstance(x, m.SayRequest)]


def of(kind: type, out: list) -> list:
    return [x for x in out if isinstance(x, kind)]


def state(say: m.SayRequest, how: str, t: float) -> m.SpeechState:
    return m.SpeechState(say_id=say.id, state=how, priority=say.priority, requested_at=say.t, t=t)  # type: ignore[arg-type]


def speak_whole(flow: QuizFlow, say: m.SayRequest, t: float) -> list[m.Message]:
    flow.handle(state(say, "started", t), t)
    return flow.handle(state(say, "finished", t + 1), t + 1)


def hand(t: float) -> m.Trigger:
    return m.Trigger(id="t-hand", robot_id="marty-1", type="hand_raised", priority=1, observation=observation(hand_raised=True), t=t)


def heard(text: str, t: float) -> m.Transcript:
    return m.Transcript(text=text, confidence=0.9, start=t - 1, end=t, engine="test", t=t)


def started_flow(**config: object) -> tuple[QuizFlow, m.SayRequest]:
    flow = QuizFlow(QuizEngine(BANK, seed=3), QuizConfig(questions=3, **config), robot_id="marty-1")  # type: ignore[arg-type]
    (question,) = says(flow.start(0.0))
    return flow, question


def test_a_question_after_a_hand_raise_goes_to_the_tutor_and_is_not_graded() -> None:
    flow, question = started_flow()
    speak_whole(flow, question, 0.5)
    assert flow.state == "waiting"
    out = flow.handle(hand(3.0), 3.0)
    assert flow.state == "conversing" and of(m.QuizContext, out)[0].spoken_at is None
    out = flow.handle(heard("Is it more than ten?", 6.0), 6.0)
    assert not of(m.AnswerResult, out), "a question was graded"
    (asked,) = of(m.AnswerHeard, out)
    assert asked.kind == "question" and asked.value is None
    (request,) = of(m.QuestionRequest, out)
    assert request.utterance == "Is it more than ten?" and request.robot_id == "marty-1"
    assert request.hint == flow.engine.question.hint and request.quiz.question == question.text
    reply = m.QuestionReply(id="rep-1", request_id=request.id, robot_id="marty-1", source="model",
                            text="Good question! Try counting on from the first number.", received_at=6.0, total_sec=0.5, t=6.5)
    (said,) = says(flow.handle(reply, 6.5))
    assert said.text == reply.text and said.priority == "engagement"
    out = speak_whole(flow, said, 7.0)
    (again,) = says(out)
    assert again.text == question.text and again.priority == "question" and flow.state == "asking"
    context = of(m.QuizContext, speak_whole(flow, again, 9.0))[0]
    assert context.state == "waiting" and context.spoken_at == 10.0
    out = flow.handle(heard(f"It's {flow.engine.expected()}", 12.0), 12.0)
    (result,) = of(m.AnswerResult, out)
    assert result.correct and result.response_sec == pytest.approx(2.0)


def test_a_question_cut_off_by_a_hand_is_said_again_and_its_clock_waits() -> None:
    flow, question = started_flow(listen_sec=5.0)
    flow.handle(state(question, "started", 0.2), 0.2)
    flow.handle(hand(1.0), 1.0)
    out = flow.handle(state(question, "interrupted", 1.1), 1.1)
    assert flow.state == "conversing" and of(m.QuizContext, out)[0].spoken_at is None
    # The engagement service says "what would you like to ask?"; listening starts when it ends.
    flow.handle(m.SpeechState(say_id="say-hand", state="started", priority="engagement", requested_at=1.2, t=1.3), 1.3)
    assert not flow.tick(4.0)
    flow.handle(m.SpeechState(say_id="say-hand", state="finished", priority="engagement", requested_at=1.2, t=4.0), 4.0)
    assert not says(flow.tick(8.9)), "asked again while the child could still be speaking"
    (again,) = says(flow.tick(9.1))
    assert again.text == question.text and flow.engine.asked == 1


def test_the_no_answer_clock_does_not_run_while_the_child_is_asking() -> None:
    engagement = EngagementManager(EngagementConfig(no_answer_sec=5.0), "marty-1")
    flow, question = started_flow(reply_wait_sec=30.0)
    for msg in speak_whole(flow, question, 0.5):
        engagement.handle(msg, 1.5)
    for msg in flow.handle(heard("what does times mean?", 2.0), 2.0):
        if isinstance(msg, m.QuizContext):
            engagement.handle(msg, 2.0)
    assert flow.state == "conversing"
    assert "no_answer" not in engagement.active(20.0)


def test_no_reply_in_time_means_the_bank_s_hint() -> None:
    flow, question = started_flow(reply_wait_sec=4.0)
    speak_whole(flow, question, 0.5)
    flow.handle(heard("is it an even number?", 2.0), 2.0)
    assert not says(flow.tick(5.9))
    (hint,) = says(flow.tick(6.1))
    assert flow.engine.question.hint in hint.text
    assert not says(flow.handle(m.QuestionReply(id="rep-late", request_id="ask-x", robot_id="marty-1", source="model", text="Too late.",
                                                received_at=6.2, total_sec=0.1, t=6.3), 6.3))
    (again,) = says(speak_whole(flow, hint, 6.5))
    assert again.text == question.text


def test_a_reply_that_gives_the_answer_is_not_said() -> None:
    flow, question = started_flow()
    speak_whole(flow, question, 0.5)
    (request,) = of(m.QuestionRequest, flow.handle(heard("what is the answer?", 2.0), 2.0))
    answer = flow.engine.expected()
    bad = m.QuestionReply(id="rep-2", request_id=request.id, robot_id="marty-1", source="model",
                          text=f"The answer is {answer}, well done you!", received_at=2.0, total_sec=0.5, t=2.5)
    (said,) = says(flow.handle(bad, 2.5))
    assert said.text != bad.text and flow.engine.question.hint in said.text


@pytest.mark.parametrize(("said", "pace", "lead"), [("can you say it again?", 1.0, "again"), ("slower please", 1.4, "slowly")])
def test_repeat_and_slower_say_the_question_again(said: str, pace: float, lead: str) -> None:
    flow, question = started_flow()
    speak_whole(flow, question, 0.5)
    out = flow.handle(heard(said, 3.0), 3.0)
    (again,) = says(out)
    assert question.text in again.text and lead in again.text and again.pace == pace
    assert not of(m.AnswerResult, out) and flow.engine.answered == 0


def test_a_hint_request_gives_the_hint_and_restarts_the_clock() -> None:
    flow, question = started_flow()
    speak_whole(flow, question, 0.5)
    (hint,) = says(flow.handle(heard("can I have a hint?", 3.0), 3.0))
    assert flow.engine.question.hint in hint.text
    context = of(m.QuizContext, speak_whole(flow, hint, 4.0))[0]
    assert context.state == "waiting" and context.spoken_at == 5.0 and flow.engine.answered == 0


@pytest.mark.parametrize("said", ["my favourite colour is blue", "we went to my nans on sunday and had a roast"])
def test_a_remark_off_the_question_is_thanked_and_a_trusted_grown_up_named(said: str) -> None:
    """A remark no list knows may be a worry in words nobody wrote down: the reply names a grown-up, raises no alert."""
    flow, question = started_flow()
    speak_whole(flow, question, 0.5)
    out = flow.handle(heard(said, 4.0), 4.0)
    (reply, *_) = says(out)
    assert "grown-up you trust" in reply.text and "come back to our question" in reply.text
    assert not of(m.SafeguardingAlert, out)


def test_skip_tells_the_answer_and_moves_on() -> None:
    flow, question = started_flow()
    speak_whole(flow, question, 0.5)
    (result,) = of(m.AnswerResult, flow.handle(heard("can we skip this one?", 3.0), 3.0))
    assert not result.correct and flow.state == "feedback"


def test_the_session_log_and_report_hold_the_conversation_in_time_order(tmp_path) -> None:
    import msgspec

    from heedful.services.logger.recorder import Recorder
    from heedful.services.tools.report.render import render
    from heedful.shared import topics
    from heedful.shared.sessions import SessionStore

    store = SessionStore(tmp_path / "sessions")
    recorder = Recorder(store, voice_dir=tmp_path / "voice")
    encoder = msgspec.json.Encoder()
    keys = {m.SessionStarted: topics.SESSION_STARTED, m.QuestionAsked: topics.QUESTION, m.SayRequest: topics.QUIZ_SAY,
            m.QuizContext: topics.QUIZ_CONTEXT, m.AnswerHeard: topics.ANSWER, m.QuestionRequest: topics.QUESTION_REQUEST,
            m.QuestionReply: topics.QUESTION_REPLY, m.AnswerResult: topics.RESULT, m.SpeechState: topics.SPEECH_STATE}

    def record(out: list, at: float) -> list:
        for msg in out:
            key = keys[type(msg)].key("marty-1")
            recorder.record(key, at, encoder.encode({"key": key, "at": at, "msg": msg}), msg)
        return out

    flow, question = started_flow()
    record([m.SessionStarted(session_id=flow.session_id, bank=BANK.name, t=0.0), question], 0.0)
    record(speak_whole(flow, question, 0.5), 1.5)
    (request,) = of(m.QuestionRequest, record(flow.handle(heard('Is it more than ten? <b>"', 3.0), 3.0), 3.0))
    reply = m.QuestionReply(id="rep-1", request_id=request.id, robot_id="marty-1", source="model", attempts=[],
                            text="Good question! Count on from the first number.", received_at=3.0, total_sec=0.8, t=3.8)
    (said,) = says(record([reply, *flow.handle(reply, 3.8)], 3.8))
    (again,) = says(record(speak_whole(flow, said, 4.0), 5.0))
    record(speak_whole(flow, again, 5.5), 6.5)
    record(flow.handle(heard("can I have a hint?", 8.0), 8.0), 8.0)
    recorder.close()
    logged = list(store.records(flow.session_id))
    asked = next(r["msg"] for r in logged if r["msg"]["message"] == "tutor.question")
    answered = next(r["msg"] for r in logged if r["msg"]["message"] == "tutor.reply")
    classified = [r["msg"]["kind"] for r in logged if r["msg"]["message"] == "quiz.answer"]
    assert asked["utterance"].startswith("Is it more than ten?") and answered["text"] == reply.text and "total_sec" in answered
    assert classified == ["question", "hint"]
    page = render(flow.session_id, store).read_text()
    section = page[page.index('<table id="timeline">'):]
    assert "Is it more than ten? &lt;b&gt;&quot;" in section and "<b>\"" not in section, "the child's words are not escaped"
    assert section.index("Is it more than ten?") < section.index(reply.text) < section.index("can I have a hint?")
    assert flow.engine.question.hint in section


def test_a_saying_queued_behind_other_speech_is_not_taken_as_said() -> None:
    flow, question = started_flow(speech_wait_sec=3.0)
    # The engagement service's voice is playing; our question waits in speech-out's queue.
    flow.handle(m.SpeechState(say_id="say-other", state="started", priority="engagement", requested_at=0.0, t=0.1), 0.1)
    assert not flow.tick(10.0) and flow.state == "asking", "the question was taken as said while the robot was still talking"
    flow.handle(m.SpeechState(say_id="say-other", state="finished", priority="engagement", requested_at=0.0, t=10.5), 10.5)
    context = of(m.QuizContext, speak_whole(flow, question, 11.0))[0]
    assert context.state == "waiting" and context.spoken_at == 12.0


def _model_reply(flow: QuizFlow, text: str, t: float) -> tuple[m.QuestionRequest, m.SayRequest]:
    (request,) = of(m.QuestionRequest, flow.handle(heard("how do i do this one?", t), t))
    reply = m.QuestionReply(id=f"rep-{t}", request_id=request.id, robot_id="marty-1", source="model", text=text,
                            received_at=t, total_sec=0.5, t=t + 0.5)
    (said,) = says(flow.handle(reply, t + 0.5))
    return request, said


@pytest.mark.parametrize("wrong", [
    "{a} is the answer, you can do it!",  # claims to be the answer (a number of the question, not its answer)
    "The answer to the question of what {a} and {b} make.",
    "{b} equals three. Start at {a} and count on.",  # false maths
    "{a} is a lot less than {b}, so start with {a}.",
    "Draw four groups with six dots in each and count them all.",  # another problem's method, copied from an example
    "Yes, it is. Start at {a} and count back.",  # yes or no about the answer, even without an explanation bank
    "Start at {a} and count back {b}, like",  # stops mid-sentence
    "Start at {a} and add {b} more.",  # adding, for a take-away
    "I don't know the answer either, so help me.",  # the tutor lost
])
def test_a_host_models_reply_that_misleads_is_refused_for_the_hint(wrong: str) -> None:
    flow, question = started_flow()  # no explanation bank: the hint is what is said instead
    speak_whole(flow, question, 0.5)
    asked = flow.engine.question
    assert asked is not None and asked.topic == "subtraction", asked  # seed 3: "What is 18 take away 9?"
    a, b = (int(n) for n in re.findall(r"\d+", asked.text)[:2])
    text = wrong.format(a=a, b=b)
    _, said = _model_reply(flow, text, 2.0)
    assert said.text != text and asked.hint in said.text, text


def test_a_host_models_fitting_reply_is_said() -> None:
    flow, question = started_flow()
    speak_whole(flow, question, 0.5)
    asked = flow.engine.question
    assert asked is not None
    a = re.findall(r"\d+", asked.text)[0]
    text = f"Good thinking! Start with {a} in your head and count back, one finger at a time."
    _, said = _model_reply(flow, text, 2.0)
    assert said.text == text
