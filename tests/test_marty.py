"""Marty control: RIC frames through martypy's test link, behaviour timing on a
recorded stream, reconnection on a serial device that disappears."""

from __future__ import annotations

import os
import pty
import time
from pathlib import Path

import pytest

from heedful.services.marty.actions import GestureServer
from heedful.services.marty.behaviour import Behaviour
from heedful.services.marty.config import BEHAVIOURS, GESTURES, MartyConfig
from heedful.services.marty.driver import MartyDriver, SimDriver
from heedful.shared import messages as m
from heedful.shared.bus import Inbox
from heedful.shared.config import convert
from heedful.shared.errors import ConfigError

from .conftest import wait_for
from .samples import trigger

T0 = 1000.0


def run_gesture(driver, gesture: str, gestures=GESTURES, *, walking: bool = False, cancel_after: int | None = None):
    results: Inbox[m.GestureResult] = Inbox()
    feedback: list[m.GestureFeedback] = []
    server = GestureServer(driver, gestures, allow_walking=walking, feedback=feedback.append, result=results.put)
    goal = m.GestureGoal(id=f"g-{gesture}", gesture=gesture, t=time.time())
    server.submit(goal)
    if cancel_after is not None:  # cancel once that many steps have begun
        wait_for(lambda: len(feedback) >= cancel_after, timeout=30, what=f"{cancel_after} steps of {gesture}")
        server.cancel(m.GestureCancel(goal_id=goal.id, t=time.time()))
    result = results.get(60)
    server.close()
    return result, feedback


def test_every_behaviour_sends_its_gesture_in_order_on_the_sim_driver() -> None:
    fast = {name: [dict(step, ms=0) for step in steps] for name, steps in GESTURES.items()}
    for event, gesture in BEHAVIOURS.items():
        driver = SimDriver(lambda status: None)
        result, feedback = run_gesture(driver, gesture, fast)
        assert result.outcome == "succeeded", (event, result)
        assert [c for c, _ in driver.sent] == [s["do"] for s in GESTURES[gesture]]
        assert [f.step for f in feedback] == list(range(1, len(GESTURES[gesture]) + 1))


def test_walking_is_refused_unless_allowed() -> None:
    driver = SimDriver(lambda status: None)
    result, _ = run_gesture(driver, "walk_hello")
    assert result.outcome == "rejected" and "walking is off" in result.detail and driver.sent == []
    result, _ = run_gesture(driver, "walk_hello", {"walk_hello": [dict(GESTURES["walk_hello"][0], ms=0)]}, walking=True)
    assert result.outcome == "succeeded" and driver.sent[0][0] == "walk"


def test_emergency_stop_refuses_goals_until_released() -> None:
    results: Inbox[m.GestureResult] = Inbox()
    driver = SimDriver(lambda status: None)
    server = GestureServer(driver, GESTURES, allow_walking=False, feedback=lambda f: None, result=results.put)
    server.emergency_stop(m.EmergencyStop(reason="teacher", t=0))
    server.submit(m.GestureGoal(id="g-1", gesture="wave", t=0))
    assert results.get(2).outcome == "rejected"
    server.emergency_stop(m.EmergencyStop(engaged=False, t=0))
    server.submit(m.GestureGoal(id="g-2", gesture="thinking", t=0))
    assert results.get(5).outcome == "succeeded"
    server.close()


@pytest.mark.parametrize(
    ("table", "field"),
    [({"behaviours": {"hand_raised": "backflip"}}, "marty.behaviours.hand_raised"),
     ({"gestures": {"spin": [{"do": "format_disk", "ms": 10}]}}, "marty.gestures.spin[0].do"),
     ({"method": "wifi"}, "marty.locator")],
)
def test_bad_behaviour_config_names_the_field(table, field) -> None:
    with pytest.raises(ConfigError) as info:
        convert(table, MartyConfig, "marty")
    assert info.value.field == field


# the real martypy, on its byte-recording test link ---------------------------

@pytest.fixture(scope="module")
def test_link():
    statuses: list[m.RobotStatus] = []
    driver = MartyDriver("test", "", statuses.append, reconnect_sec=1)
    wait_for(lambda: driver.marty is not None, timeout=60, what="martypy's test link")
    driver.test_output()  # what the connection itself sent
    yield driver
    driver.close()


@pytest.mark.slow
@pytest.mark.parametrize(
    ("gesture", "frames"),
    [
        ("attention", [b"traj/eyesWide", b"traj/joint?jointID=6&angle=0&moveTime=800", b"traj/joint?jointID=7&angle=120&moveTime=800",
                       b"traj/joint?jointID=6&angle=0&moveTime=800", b"traj/joint?jointID=7&angle=0&moveTime=800"]),
        ("look_around", [b"traj/wiggleEyes", b"traj/lean?side=0&leanAngle=30&moveTime=900",
                         b"traj/lean?side=1&leanAngle=30&moveTime=900", b"traj/standStraight?moveTime=800"]),
        ("celebrate", [b"traj/eyesExcited", b"traj/wiggle?moveTime=3000"]),
    ],
)
def test_behaviours_send_the_right_ric_commands_in_order(test_link, gesture, frames) -> None:
    fast = {gesture: [dict(step, ms=0) for step in GESTURES[gesture]]}
    result, _ = run_gesture(test_link, gesture, fast)
    assert result.outcome == "succeeded"
    sent = [bytes(b)[3:].rstrip(b"\x00") for b in test_link.test_output()]
    assert sent == frames


@pytest.mark.slow
def test_a_cancel_stops_a_sequence_between_steps(test_link) -> None:
    result, feedback = run_gesture(test_link, "look_around", cancel_after=1)
    sent = [bytes(b)[3:].rstrip(b"\x00") for b in test_link.test_output()]
    assert result.outcome == "cancelled"
    assert len(feedback) < len(GESTURES["look_around"])
    assert sent[-1] == b"robot/stop" and b"traj/standStraight?moveTime=800" not in sent


# behaviour timing ------------------------------------------------------------

def test_gestures_start_with_the_speech_they_belong_to() -> None:
    behaviour = Behaviour(BEHAVIOURS, speech_wait_sec=3.0)
    fired = trigger("hand_raised", id="t-9")
    stream = [
        (T0, fired),
        (T0 + 0.9, m.SayRequest(id="say-1", text="I see your hand!", priority="engagement", about="t-9", t=T0 + 0.9)),
        (T0 + 1.2, m.SpeechState(say_id="say-1", state="started", priority="engagement", about="t-9", requested_at=T0 + 0.9, t=T0 + 1.2)),
        (
            T0 + 5.0,
            m.AnswerResult(
                session_id="s-1", question_id="q-1", correct=True, given="12", expected="12", feedback="Yes!", response_sec=3, t=T0 + 5
            ),
        ),
        (T0 + 5.0, m.LevelChange(session_id="s-1", old=1, new=2, reason="three_correct", t=T0 + 5)),
        (T0 + 5.1, m.SayRequest(id="say-2", text="Yes! Harder ones now.", priority="feedback", about="q-1", t=T0 + 5.1)),
        (T0 + 5.4, m.SpeechState(say_id="say-2", state="started", priority="feedback", about="q-1", requested_at=T0 + 5.1, t=T0 + 5.4)),
    ]
    timeline = []
    for now, msg in stream:
        timeline += [(round(now - T0, 1), g.gesture) for g in behaviour.handle(msg, now)]
        timeline += [(round(now - T0, 1), g.gesture) for g in behaviour.tick(now)]
    assert timeline == [(0.0, "thinking"), (1.2, "attention"), (5.4, "celebrate"), (5.4, "dance")]


def test_a_level_change_that_arrives_after_its_feedback_request_still_dances() -> None:
    behaviour = Behaviour(BEHAVIOURS, speech_wait_sec=3.0)
    result = m.AnswerResult(
        session_id="s-1", question_id="q-2", correct=True, given="9", expected="9", feedback="Yes!", response_sec=2, t=T0
    )
    behaviour.handle(result, T0)
    behaviour.handle(m.SayRequest(id="say-9", text="Yes! Harder ones now.", priority="feedback", about="q-2", t=T0), T0 + 0.01)
    behaviour.handle(m.LevelChange(session_id="s-1", old=2, new=3, reason="three_correct", t=T0), T0 + 0.02)
    started = behaviour.handle(
        m.SpeechState(say_id="say-9", state="started", priority="feedback", about="q-2", requested_at=T0, t=T0 + 0.3), T0 + 0.3
    )
    assert [g.gesture for g in started] == ["celebrate", "dance"]


def test_without_a_speaker_the_gesture_goes_after_the_wait() -> None:
    behaviour = Behaviour(BEHAVIOURS, speech_wait_sec=3.0)
    behaviour.handle(trigger("face_absent", id="t-1"), T0)
    assert behaviour.tick(T0 + 2.9) == []
    assert [g.gesture for g in behaviour.tick(T0 + 3.0)] == ["look_around"]


# reconnection ----------------------------------------------------------------

@pytest.mark.slow
def test_reconnects_when_the_serial_device_disappears_and_comes_back(tmp_path: Path) -> None:
    port = tmp_path / "ttyMarty"
    master, slave = pty.openpty()
    os.symlink(os.ttyname(slave), port)
    statuses: Inbox[m.RobotStatus] = Inbox()
    driver = MartyDriver("usb", str(port), statuses.put, reconnect_sec=0.5)

    def next_state(wanted: str, timeout: float) -> m.RobotStatus:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            status = statuses.get(0.5)
            if status is not None and status.connection == wanted:
                return status
        pytest.fail(f"no {wanted!r} status within {timeout} s")

    try:
        next_state("connecting", 5)
        next_state("connected", 60)
        # The cable comes out.
        os.close(master)
        os.close(slave)
        port.unlink()
        gone = next_state("disconnected", 10)
        assert "went away" in gone.detail or "not there" in gone.detail
        assert driver.send("eyes", {"pose_or_angle": "wide"}) is False
        # And goes back in.
        master, slave = pty.openpty()
        os.symlink(os.ttyname(slave), port)
        next_state("connecting", 10)
    finally:
        driver.close()
        for fd in (master, slave):
            try:
                os.close(fd)
            except OSError:
                pass


def test_marty_sim_process_logs_a_gesture_for_triggers_and_quiz_events(router, open_peer, spawn) -> None:
    from heedful.shared import topics
    from heedful.shared.bus import Bus, Received

    marty = spawn("marty", "--sim", "--connect", router, "--robot-id", "marty-1")
    bus = Bus(open_peer(), "engagement", "marty-1")
    results: Inbox[Received] = Inbox()
    bus.subscribe(topics.GESTURE_RESULT, results.put)
    status: Inbox[Received] = Inbox()
    bus.subscribe(topics.ROBOT_STATUS, status.put)
    triggers = bus.publisher(topics.TRIGGER)
    wait_for(
        lambda: triggers.put(trigger("head_turned", id=f"t-{time.monotonic_ns()}")) or results.get(0.5), timeout=20, what="a gesture result"
    )
    marty.wait_stderr("sim: eyes(pose_or_angle='wiggle'", timeout=10)  # thinking
    marty.wait_stderr("sim: wave(side='right')", timeout=10)  # the trigger's gesture, after the speech wait
    assert marty.stop() == 0
