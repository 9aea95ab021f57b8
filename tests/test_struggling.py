"""The sixth trigger, ``struggling``, and the ``tired`` cue (issue 31), on a scripted
clock; the quiz's part (wrong answers in a row, the child's own pace)."""

from __future__ import annotations

import msgspec
import pytest

from heedful.quiz import bank as banks
from heedful.quiz.engine import QuizEngine
from heedful.services.engagement.config import EngagementConfig
from heedful.services.engagement.manager import EngagementManager
from heedful.services.quiz.flow import QuizConfig, QuizFlow
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.config import convert

from .samples import context, observation

CFG = EngagementConfig()
ATTENTIVE = dict(no_movement_sec=1.0, head_moving=True)


def run(manager: EngagementManager, start: float, end: float, step: float = 0.5, **fields: object) -> list:
    out, t = [], start
    while t < end - 1e-9:
        out += manager.handle(observation(**{**ATTENTIVE, **fields}), t)
        t = round(t + step, 6)
    return out


def fired(out: list) -> list[m.Trigger]:
    return [msg for msg in out if isinstance(msg, m.Trigger)]


def stuck(manager: EngagementManager, at: float = 0.0, **quiz: object) -> list:
    """A question said at ``at``, after two wrong answers (override with ``quiz``); what that fires."""
    return manager.handle(context(state="waiting", spoken_at=at, **{"wrong_streak": 2, **quiz}), at)


def test_two_wrong_in_a_row_and_a_frown_fires_at_once_with_its_cues() -> None:
    manager = EngagementManager(CFG, "marty-1")
    stuck(manager)
    (trigger,) = fired(run(manager, 0, 2, frowning=0.8))
    assert (trigger.type, trigger.t, trigger.priority) == ("struggling", 0.0, m.PRIORITY["struggling"])
    assert trigger.cues == ["wrong_streak", "frowning"]


def test_two_wrong_in_a_row_and_quiet_fires_after_quiet_sec_announced_ahead() -> None:
    manager = EngagementManager(CFG, "marty-1")
    stuck(manager)
    out = run(manager, 0, 12)
    (trigger,) = fired(out)
    assert trigger.type == "struggling" and trigger.t == CFG.struggling.quiet_sec
    assert trigger.cues == ["wrong_streak", "quiet"]
    # (no_answer, at 15 s, is announced too, within the 12 s run: it is not this test's)
    announced = [msg for msg in out if isinstance(msg, m.PendingTrigger) and msg.type == "struggling"]
    assert [(a.type, a.fires_at) for a in announced] == [("struggling", CFG.struggling.quiet_sec)]
    assert trigger.pending_id == announced[0].id and announced[0].cues == ["wrong_streak", "quiet"]


def test_slowing_down_counts_as_finding_it_hard() -> None:
    manager = EngagementManager(CFG, "marty-1")
    stuck(manager, wrong_streak=0, answer_time_ratio=1.8)
    (trigger,) = fired(run(manager, 0, 1, frowning=0.7))
    assert trigger.cues == ["slowing", "frowning"]


@pytest.mark.parametrize("quiz", [
    dict(wrong_streak=1),                         # one wrong answer is not a pattern
    dict(wrong_streak=0, answer_time_ratio=1.2),  # a little slower than usual
])
def test_a_frown_alone_is_not_struggling(quiz: dict) -> None:
    manager = EngagementManager(CFG, "marty-1")
    stuck(manager, **quiz)
    assert not [t for t in fired(run(manager, 0, 7.5, frowning=0.9))]


def test_finding_it_hard_without_showing_it_waits_for_the_quiet() -> None:
    manager = EngagementManager(CFG, "marty-1")
    stuck(manager, wrong_streak=3)
    assert fired(run(manager, 0, CFG.struggling.quiet_sec - 0.5, frowning=0.3)) == []


@pytest.mark.parametrize("state", ["asking", "feedback", "conversing"])
def test_only_while_the_child_has_a_question_to_answer(state: str) -> None:
    manager = EngagementManager(CFG, "marty-1")
    manager.handle(context(state=state, spoken_at=None, wrong_streak=3), 0.0)
    assert fired(run(manager, 0, 12, frowning=0.9)) == []


def test_the_hand_comes_first_and_struggling_before_a_face_gone() -> None:
    manager = EngagementManager(CFG, "marty-1")
    stuck(manager)
    assert [t.type for t in fired(run(manager, 0, 0.5, frowning=0.9, hand_raised=True))] == ["hand_raised"]
    assert CFG.order.index("hand_raised") < CFG.order.index("struggling") < CFG.order.index("face_absent")


def test_struggling_can_be_switched_off_and_no_answer_still_fires() -> None:
    cfg = convert({"off": ["struggling"]}, EngagementConfig, "engagement")
    manager = EngagementManager(cfg, "marty-1")
    stuck(manager)
    assert [(t.type, t.t) for t in fired(run(manager, 0, 16, frowning=0.9))] == [("no_answer", 15.0)]


def test_its_thresholds_and_priority_come_from_the_config() -> None:
    cfg = convert({"struggling": {"wrong_streak": 3, "quiet_sec": 4.0}, "priority": {"struggling": 6, "no_movement": 2}},
                  EngagementConfig, "engagement")
    manager = EngagementManager(cfg, "marty-1")
    stuck(manager)  # two wrong: not enough now
    assert fired(run(manager, 0, 6)) == []
    stuck(manager, at=6.0, wrong_streak=3)
    (trigger,) = fired(run(manager, 6, 11))
    assert (trigger.type, trigger.t, trigger.priority) == ("struggling", 10.0, 6)


def test_it_fires_once_a_minute_at_most() -> None:
    manager = EngagementManager(CFG, "marty-1")
    stuck(manager)
    out = []
    for start in (0.0, 20.0, 40.0, 60.0):
        got = stuck(manager, at=start) + run(manager, start, start + 20, frowning=0.9)
        for trigger in fired(got):
            manager.handle(m.LLMResponse(id="r", trigger_id=trigger.id, robot_id="marty-1", trigger_type=trigger.type, mode="grounded",
                                         text="This one is tricky. Shall we try it together?", fallback_used=False, backend_id="b",
                                         model="m", received_at=trigger.t, total_sec=0.1, backend_sec=0.1, t=trigger.t), trigger.t)
        out += got
    assert [t.t for t in fired(out) if t.type == "struggling"] == [0.0, 60.0]


def test_a_still_child_with_eyes_closing_or_yawning_gets_the_tired_cue() -> None:
    for sleepy, cues in ((dict(eyes_closed_sec=1.5), ["tired"]), (dict(yawning=True), ["tired"]),
                         (dict(eyes_closed_sec=0.2), [])):  # a blink is not tiredness
        manager = EngagementManager(CFG, "marty-1")
        out = []
        for k in range(24):
            out += manager.handle(observation(no_movement_sec=k * 0.5, **sleepy), k * 0.5)
        (trigger,) = fired(out)
        assert (trigger.type, trigger.cues) == ("no_movement", cues), sleepy


# the quiz's part ----------------------------------------------------------------

def answer(flow: QuizFlow, now: float, after: float, right: bool) -> float:
    """Say the current question (ending at ``now``), answer it ``after`` seconds later; returns the time the next is asked."""
    say = next(s for s in flow.sayings if flow.sayings[s].purpose == "question")
    flow.handle(m.SpeechState(say_id=say, state="finished", priority="question", requested_at=now, t=now), now)
    given = flow.engine.expected() if right else "-1"
    flow.handle(m.TypedAnswer(text=given, t=now + after), now + after)
    done = now + after + 5
    flow.tick(done)  # no speaker: the feedback counts as said and the next question comes
    return done


def test_the_quiz_reports_wrong_answers_in_a_row_and_the_childs_own_pace() -> None:
    flow = QuizFlow(QuizEngine(banks.builtin(), seed=4), QuizConfig(questions=10, speech_wait_sec=1.0))
    flow.start(0.0)
    t = 1.0
    for after, right in ((3, True), (4, True), (3, True), (6, False), (8, False)):
        t = answer(flow, t, after, right)
    quiz = flow.context(t)
    assert quiz.wrong_streak == 2
    assert quiz.median_answer_sec == pytest.approx(4.0)
    assert quiz.answer_time_ratio == pytest.approx(7.0 / 3.0)
    t = answer(flow, t, 2, True)
    assert flow.context(t).wrong_streak == 0


def test_the_new_quiz_fields_keep_the_wire_compatible_both_ways() -> None:
    class OldContext(m.Message, frozen=True, kw_only=True, tag="quiz.context"):
        session_id: str
        state: str
        t: float

    new = msgspec.json.encode(context(wrong_streak=3, median_answer_sec=4.5, answer_time_ratio=1.7))
    assert msgspec.json.decode(new, type=OldContext).state == "waiting"  # an old receiver ignores them
    old = msgspec.json.encode(OldContext(session_id="s-1f3a", state="asking", t=5.0))
    got = msgspec.json.decode(old, type=m.QuizContext)  # an old sender's context gets the defaults
    assert (got.state, got.wrong_streak, got.median_answer_sec, got.answer_time_ratio) == ("asking", 0, 0.0, 0.0)


def test_a_child_who_leaves_while_stuck_is_face_absent_not_held_back_by_struggling() -> None:
    manager = EngagementManager(CFG, "marty-1")
    stuck(manager)
    out = run(manager, 0, 9, face_now=True)
    for k in range(20):
        t = 9 + k * 0.5
        out += manager.handle(observation(face_now=False, face_detected=False, gaze_on_robot=0.0, gaze_now=0.0, body_detected=False,
                                          face_absent_sec=t - 9), t)
    # face_absent holds from 12 s and fires as soon as struggling's reply slot ends (no response came: its fallback, at 13 s).
    done = CFG.struggling.quiet_sec + CFG.response_timeout_sec
    expected = [("struggling", CFG.struggling.quiet_sec), ("face_absent", max(9 + CFG.face_absent_sec, done))]
    assert [(t.type, t.t) for t in fired(out)] == expected


def test_the_ros2_trigger_carries_the_cues_and_the_observation_the_expression() -> None:
    from heedful.shared import ros2

    from .samples import trigger

    sent = trigger("struggling", cues=["wrong_streak", "frowning"],
                   observation=observation(frowning=0.75, eyes_closed_sec=0.0, yawning=True))
    got = ros2.deserialize(ros2.serialize(sent), ros2.ROS2_TYPES[topics.TRIGGER])
    assert (got.type, got.priority, list(got.cues)) == ("struggling", m.PRIORITY["struggling"], ["wrong_streak", "frowning"])
    assert (got.observation.frowning, got.observation.yawning) == (0.75, True)


@pytest.mark.parametrize("strategy", ["chat", "fewshot_chat", "fewshot_completion"])
def test_the_grounded_prompt_says_the_cues_in_plain_words_and_a_prepared_reply_keeps_them(strategy: str) -> None:
    import random

    from heedful.services.gateway import prompt
    from heedful.services.gateway.config import GatewayConfig
    from heedful.services.gateway.prepared import made_for
    from heedful.shared.voice import builtin

    from .samples import trigger

    voice = builtin()
    pending = m.PendingTrigger(id="t-0003", robot_id="marty-1", type="struggling", observation=observation(), quiz=context(wrong_streak=2),
                               fires_at=10.0, t=8.0, cues=["wrong_streak", "quiet"])
    for fired, cues in ((made_for(pending, "marty-1"), ["wrong_streak", "quiet"]), (trigger("no_movement", cues=["tired"]), ["tired"])):
        made = prompt.make(strategy, fired, "grounded", [], GatewayConfig(), voice, random.Random(1))
        text = made.text or made.messages[-1].content
        table = voice.of(fired.type)
        assert table.situation in text and all(table.cues[c] in text for c in cues), text
    plain = prompt.make(strategy, trigger("no_movement"), "grounded", [], GatewayConfig(), voice, random.Random(1))
    assert voice.no_movement.cues["tired"] not in (plain.text or plain.messages[-1].content)


@pytest.mark.parametrize(("text", "verdict"), [
    ("This one is tricky. Shall we try it together?", "ok"),
    ("No rush at all. Would you like a little hint?", "ok"),
    ("You look sad. Shall we try it together?", "names_feeling"),
    ("I can see you are upset. Want a hint?", "names_feeling"),
    ("You seem a bit frustrated. Shall I help?", "names_feeling"),
    ("I'll give you a small hint.", "promises_hint"),
    ("You are doing great, keep going!", "off_moment|confused"),  # sympathy, no help offered: it misses the moment
    ("The answer is twelve, so say twelve.", "answer|gives_answer"),
])
def test_the_gate_wants_help_offered_and_no_feeling_named(text: str, verdict: str) -> None:
    from heedful.services.gateway import gate

    # With the question open (7 + 5): with none, there is no answer to give away and the checker does not read for it.
    assert gate.check("struggling", text, quiz=context(accepted_answers=["12"])).verdict in verdict.split("|")
