"""The engagement state machine, driven by a scripted clock."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from heedful.services.engagement.config import EngagementConfig
from heedful.services.engagement.manager import EngagementManager
from heedful.shared import messages as m
from heedful.shared.config import convert
from heedful.shared.errors import ConfigError
from heedful.shared.fallbacks import PHRASES

from .samples import context, observation

CFG = EngagementConfig()


def new() -> EngagementManager:
    return EngagementManager(CFG, "marty-1")


def feed(manager: EngagementManager, start: float, end: float, step: float = 0.5, **fields: object) -> list:
    """Send the same observation every ``step`` seconds in [start, end); collect the output."""
    out = []
    t = start
    while t < end - 1e-9:
        out += manager.handle(observation(**fields), t)
        t += step
    return out


def triggers(out: list) -> list[tuple[str, float]]:
    return [(msg.type, msg.t) for msg in out if isinstance(msg, m.Trigger)]


def answer(manager: EngagementManager, trigger: m.Trigger, t: float) -> list:
    response = m.LLMResponse(
        id="r", trigger_id=trigger.id, robot_id="marty-1", trigger_type=trigger.type, mode="grounded",
        text="Hello there, can you look back at me please?", fallback_used=False, backend_id="b", model="m",
        received_at=t, total_sec=0.3, backend_sec=0.2, t=t,
    )
    return manager.handle(response, t)


def test_attentive_child_fires_nothing() -> None:
    assert triggers(feed(new(), 0, 60)) == []


def test_face_absent_fires_after_three_seconds_with_its_snapshot() -> None:
    manager = new()
    feed(manager, 0, 2)
    out = feed(manager, 2, 6, face_detected=False, gaze_on_robot=0.0, body_detected=False)
    assert triggers(out) == [("face_absent", 5.0)]
    fired = next(msg for msg in out if isinstance(msg, m.Trigger))
    assert fired.observation.face_detected is False and fired.priority == m.PRIORITY["face_absent"]


def test_face_that_comes_back_in_time_fires_nothing() -> None:
    manager = new()
    out = feed(manager, 0, 2.5, face_detected=False, gaze_on_robot=0.0)
    out += feed(manager, 2.5, 10)
    assert triggers(out) == []


def test_tie_goes_to_the_highest_priority() -> None:
    manager = new()
    # Hand up, looking away and not moving, all at once: the hand wins.
    out = feed(manager, 0, 1, hand_raised=True, hand_raise_side="left", gaze_on_robot=0.1, no_movement_sec=20)
    assert triggers(out)[0][0] == "hand_raised"


def test_cooldown_holds_the_same_type_and_expires() -> None:
    manager = new()
    fired = []
    t = 0.0
    while t < 40:
        out = manager.handle(observation(gaze_on_robot=0.1), t)
        for msg in out:
            if isinstance(msg, m.Trigger):
                fired.append(msg.t)
                answer(manager, msg, t)  # spoken to at once, so only the cooldown holds it
        t += 0.5
    assert fired == [0.0, 15.0, 30.0]


def test_a_cooling_higher_trigger_blocks_lower_ones() -> None:
    manager = new()
    out = feed(manager, 0, 1, hand_raised=True)
    answer(manager, triggers_msgs(out)[0], 1)
    # Still hand up and now also looking away: the hand is active and cooling, so nothing.
    out = feed(manager, 1, 14, hand_raised=True, gaze_on_robot=0.1)
    assert triggers(out) == []


def triggers_msgs(out: list) -> list[m.Trigger]:
    return [msg for msg in out if isinstance(msg, m.Trigger)]


def test_other_cooldowns_never_hold_back_a_hand() -> None:
    manager = new()
    out = feed(manager, 0, 1, gaze_on_robot=0.1)
    answer(manager, triggers_msgs(out)[0], 0.5)
    out = feed(manager, 1, 2, hand_raised=True, hand_raise_side="right")
    assert triggers(out) == [("hand_raised", 1.0)]


def test_passive_triggers_wait_while_speaking_but_a_hand_stops_speech() -> None:
    manager = new()
    manager.handle(m.SpeechState(say_id="q1", state="started", priority="question", requested_at=0, t=0), 0)
    out = feed(manager, 0, 10, gaze_on_robot=0.1)
    assert triggers(out) == []
    out = feed(manager, 10, 11, hand_raised=True)
    assert triggers(out) == [("hand_raised", 10.0)]
    assert any(isinstance(msg, m.StopSpeech) and msg.reason == "hand_raised" for msg in out)
    # Speech ends: the looking-away waits for the hand's response, then fires.
    manager.handle(m.SpeechState(say_id="q1", state="interrupted", priority="question", requested_at=0, t=11), 11)
    answer(manager, triggers_msgs(out)[0], 11.5)
    out = feed(manager, 12, 14, gaze_on_robot=0.1)
    assert triggers(out) == [("head_turned", 12.0)]


def test_no_answer_fires_fifteen_seconds_after_the_question_was_spoken() -> None:
    manager = new()
    manager.handle(context(state="waiting", spoken_at=100.0), 100)
    out = feed(manager, 100, 116)
    assert triggers(out) == [("no_answer", 115.0)]


def test_answer_just_before_the_timeout_fires_nothing() -> None:
    manager = new()
    manager.handle(context(state="waiting", spoken_at=100.0), 100)
    out = feed(manager, 100, 114.9, step=0.1)
    out += manager.handle(context(state="feedback", spoken_at=100.0), 114.9)
    out += feed(manager, 115, 130)
    assert triggers(out) == []


def test_stale_observations_are_not_acted_on() -> None:
    manager = new()
    manager.handle(observation(face_detected=False, gaze_on_robot=0.0), 0)
    # No observation after that: the camera died, which is not an absent child.
    assert triggers([msg for t in range(1, 20) for msg in manager.tick(float(t))]) == []


def test_response_is_said_and_missing_response_gets_a_fallback() -> None:
    manager = new()
    out = feed(manager, 0, 1, gaze_on_robot=0.1)
    fired = triggers_msgs(out)[0]
    said = answer(manager, fired, 0.8)
    assert [s.text for s in said if isinstance(s, m.SayRequest)] == ["Hello there, can you look back at me please?"]

    out = feed(manager, 20, 21, hand_raised=True)
    fired = triggers_msgs(out)[0]
    out = [msg for t in (22.0, 24.0, 25.1) for msg in manager.tick(t)]
    says = [msg for msg in out if isinstance(msg, m.SayRequest)]
    assert len(says) == 1 and says[0].text in PHRASES["hand_raised"] and says[0].about == fired.id


def test_an_invalid_response_is_replaced_by_a_fallback() -> None:
    manager = new()
    fired = triggers_msgs(feed(manager, 0, 1, gaze_on_robot=0.1))[0]
    bad = m.LLMResponse(
        id="r", trigger_id=fired.id, robot_id="marty-1", trigger_type="head_turned", mode="grounded",
        text="Your gaze_on_robot is 0.10 so look here", fallback_used=False, backend_id="b", model="m",
        received_at=1, total_sec=0.3, backend_sec=0.2, t=1,
    )
    says = manager.handle(bad, 1)
    assert [s.text in PHRASES["head_turned"] for s in says if isinstance(s, m.SayRequest)] == [True]


@pytest.mark.parametrize(
    ("table", "field"),
    [
        ({"face_absent_sec": -1}, "engagement.face_absent_sec"),
        ({"gaze_threshold": 1.5}, "engagement.gaze_threshold"),
        ({"cooldown_sec": {"hand_raised": -3}}, "engagement.cooldown_sec.hand_raised"),
        ({"no_movment_sec": 10}, "engagement.no_movment_sec"),
    ],
)
def test_bad_config_names_the_field(table: dict, field: str) -> None:
    with pytest.raises(ConfigError) as info:
        convert(table, EngagementConfig, "engagement")
    assert info.value.field == field


# property ------------------------------------------------------------------

frames = st.fixed_dictionaries({
    "face_detected": st.booleans(),
    "gaze_on_robot": st.sampled_from([0.05, 0.2, 0.5, 0.9]),
    "body_detected": st.booleans(),
    "hand_raised": st.booleans(),
    "no_movement_sec": st.sampled_from([0.0, 5.0, 12.0]),
    "speaking": st.booleans(),
    "respond": st.booleans(),
})


@settings(max_examples=150, deadline=None)
@given(st.lists(frames, min_size=1, max_size=80), st.booleans())
def test_property_cooldowns_and_priority(script: list[dict], waiting: bool) -> None:
    manager = new()
    if waiting:
        manager.handle(context(state="waiting", spoken_at=0.0), 0.0)
    fired: dict[str, list[float]] = {}
    t = 0.0
    for step in script:
        speaking = step.pop("speaking")
        respond = step.pop("respond")
        state = "started" if speaking else "finished"
        manager.handle(m.SpeechState(say_id="s", state=state, priority="question", requested_at=t, t=t), t)
        manager._observe(observation(**step), t)
        active_before = manager.active(t)
        out = manager.tick(t)
        for msg in out:
            if isinstance(msg, m.Trigger):
                # The highest-priority active condition always wins.
                assert msg.type == active_before[0]
                fired.setdefault(msg.type, []).append(t)
                if respond:
                    answer(manager, msg, t)
        t += 1.5
    for kind, times in fired.items():
        gaps = [b - a for a, b in zip(times, times[1:], strict=False)]
        assert all(g >= getattr(CFG.cooldown_sec, kind) for g in gaps), (kind, times)


# the child's current state ----------------------------------------------------

def run_clock(manager: EngagementManager, start: float, end: float, every: float, make) -> list:
    """Observations every ``every`` seconds from ``make(t)``, evaluations every tick in between."""
    out, t, next_obs = [], start, start
    while t < end - 1e-9:
        if t >= next_obs - 1e-9:
            out += manager.handle(make(t), t)
            next_obs += every
        else:
            out += manager.tick(t)
        t = round(t + CFG.tick_sec, 6)
    return out


def test_face_absent_counts_from_when_the_face_left_not_from_when_it_was_reported() -> None:
    left = 2.0

    def seen(t: float) -> m.Observation:
        # The window still shows the face (half of its 5 s); the current state does not,
        # from 0.3 s after it left (the debounce), counting from when it left.
        gone = t >= left + 0.3
        return observation(face_now=not gone, gaze_now=0.0 if gone else 0.9, face_absent_sec=t - left if gone else 0.0)

    fired = triggers(run_clock(new(), 0, 8, 0.5, seen))
    assert [k for k, _ in fired] == ["face_absent"] and fired[0][1] == pytest.approx(left + CFG.face_absent_sec, abs=0.11)


def test_head_turned_uses_the_current_gaze_not_the_window_average() -> None:
    out = run_clock(new(), 0, 1, 0.5, lambda t: observation(gaze_on_robot=0.8, face_now=True, gaze_now=0.1))
    assert triggers(out) == [("head_turned", 0.0)]
    out = run_clock(new(), 0, 5, 0.5, lambda t: observation(gaze_on_robot=0.1, face_now=True, gaze_now=0.8))
    assert triggers(out) == [], "the window's average fired head_turned"


def test_no_movement_fires_on_time_between_slow_observations() -> None:
    # Observations only every 2 s (a slow Pi): the trigger still fires 10 s after the last movement.
    fired = triggers(run_clock(new(), 0, 14, 2.0, lambda t: observation(no_movement_sec=t + 0.5, face_now=True, gaze_now=0.9)))
    assert [k for k, _ in fired] == ["no_movement"] and fired[0][1] == pytest.approx(9.5, abs=0.11)
