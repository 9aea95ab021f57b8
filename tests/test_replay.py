"""``heedful replay``: a recorded session through the engagement code again, with other settings."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import msgspec
import pytest

from heedful.services.engagement.config import EngagementConfig
from heedful.services.engagement.manager import EngagementManager
from heedful.services.logger.recorder import Recorder
from heedful.services.tools.replay.engine import load, replay
from heedful.services.tools.replay.grid import changed, parse_grid, run_grid
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.config import to_builtins
from heedful.shared.errors import ConfigError
from heedful.shared.sessions import SessionStore

from .samples import T0, context, observation

ROBOT = "marty-1"
SESSION = "s-0a1b2c3d"
ENCODER = msgspec.json.Encoder()


class Live:
    """The engagement service's loop on a scripted clock, with the logger recording the bus."""

    def __init__(self, store: SessionStore, config: EngagementConfig) -> None:
        self.recorder = Recorder(store)
        self.manager = EngagementManager(config, ROBOT)
        self.config = config
        self.later: list[tuple[float, topics.Topic, m.Message]] = []

    def bus(self, topic: topics.Topic, msg: m.Message, at: float) -> None:
        key = topic.key(ROBOT)
        self.recorder.record(key, at, ENCODER.encode({"key": key, "at": at, "msg": msg}), msg)

    def outputs(self, out: list, at: float) -> None:
        for msg in out:
            if isinstance(msg, m.Trigger):
                self.bus(topics.TRIGGER, msg, at)
                if msg.type != "no_answer":  # the gateway answers all but these, in 0.8 s
                    self.later.append((at + 0.8, topics.RESPONSE, m.LLMResponse(
                        id=f"r-{msg.id}", trigger_id=msg.id, robot_id=ROBOT, trigger_type=msg.type, mode="grounded",
                        text="Hello there, are you still with me?", fallback_used=False, backend_id="b", model="m",
                        received_at=at, total_sec=0.8, backend_sec=0.7, t=at + 0.8)))
            elif isinstance(msg, m.SayRequest):
                self.bus(topics.ENGAGEMENT_SAY, msg, at)
                for state, after in (("started", 0.3), ("finished", 2.5)):
                    self.later.append((at + after, topics.SPEECH_STATE, m.SpeechState(
                        say_id=msg.id, state=state, priority="engagement", about=msg.about, requested_at=at, t=at + after)))

    def run(self, script: list[tuple[float, topics.Topic, m.Message]], end: float) -> None:
        """Deliver ``script`` (and what answers the triggers), ticking when nothing arrives."""
        self.bus(topics.SESSION_STARTED, m.SessionStarted(session_id=SESSION, bank="maths", t=T0), T0)
        self.bus(topics.ENGAGEMENT_SETTINGS, m.EngagementSettings(config=to_builtins(self.config), t=T0), T0)
        pending = sorted(script, key=lambda s: s[0])
        t = T0
        while t < end:
            due = sorted([s for s in pending + self.later if s[0] <= t], key=lambda s: s[0])
            for item in due:
                (pending if item in pending else self.later).remove(item)
                at, topic, msg = item
                self.bus(topic, msg, at)
                self.outputs(self.manager.handle(msg, at), at)
            if not due:
                self.outputs(self.manager.tick(t), t)
            t = round(t + 0.1, 6)
        self.bus(topics.SESSION_ENDED, m.SessionEnded(session_id=SESSION, reason="finished", t=end), end)


def scripted_session(store: SessionStore, config: EngagementConfig | None = None) -> None:
    """Two minutes of a child: attentive, a hand up, stuck and frowning, looking away, gone, a question left unanswered, still."""
    config = config or EngagementConfig()
    script: list[tuple[float, topics.Topic, m.Message]] = []
    for i in range(240):
        t = T0 + i * 0.5
        s = t - T0
        state = dict(face_now=True, gaze_now=0.9, no_movement_sec=1.0)
        if 10 <= s < 12:
            state.update(hand_raised=True, hand_raise_side="right")
        if 18 <= s < 22:
            state.update(frowning=0.8)
        if 30 <= s < 40:
            state.update(gaze_now=0.12 + (s - 30) * 0.02)  # slowly turning back
        if 50 <= s < 60:
            state.update(face_now=False, gaze_now=0.0, face_absent_sec=s - 50)
        if 90 <= s:
            state.update(no_movement_sec=s - 90)
        script.append((t, topics.OBSERVATION, observation(window_end=t, **state)))
    script.append((T0 + 15, topics.QUIZ_CONTEXT, context(state="waiting", spoken_at=T0 + 15, wrong_streak=2, t=T0 + 15)))
    script.append((T0 + 24, topics.QUIZ_CONTEXT, context(state="feedback", spoken_at=T0 + 15, wrong_streak=2, t=T0 + 24)))
    script.append((T0 + 64, topics.QUIZ_CONTEXT, context(state="waiting", spoken_at=T0 + 64, t=T0 + 64)))
    script.append((T0 + 85, topics.QUIZ_CONTEXT, context(state="feedback", spoken_at=T0 + 64, t=T0 + 85)))
    Live(store, config).run(script, T0 + 120)


def test_replay_with_the_sessions_own_settings_fires_exactly_what_fired(tmp_path: Path) -> None:
    store = SessionStore(tmp_path / "sessions")
    scripted_session(store, EngagementConfig(gaze_threshold=0.25))
    session = load(store, SESSION)
    assert session.config == EngagementConfig(gaze_threshold=0.25), "the log did not keep the settings"
    fired = replay(session, session.config)
    assert {f.type for f in session.fired} == set(m.TRIGGER_TYPES)
    assert [f.type for f in fired] == [f.type for f in session.fired]
    assert all(abs(a.t - b.t) < 1e-6 for a, b in zip(fired, session.fired, strict=True))


def test_a_reply_logged_before_its_trigger_is_still_its_echo(tmp_path: Path) -> None:
    """A reply made ahead is served within milliseconds, and the logger may write it before its trigger."""
    store = SessionStore(tmp_path / "sessions")
    scripted_session(store)

    class Reordered:
        """The same log with every trigger written after what answers it."""

        def meta(self, session_id: str) -> dict:
            return store.meta(session_id)

        def records(self, session_id: str) -> list[dict]:
            records = list(store.records(session_id))
            late = [r for r in records if r["msg"].get("message") == "engagement.trigger"]
            return [r for r in records if r not in late] + late

    session = load(Reordered(), SESSION)  # type: ignore[arg-type]
    answered = [f.type for f in session.fired if any(isinstance(msg, m.LLMResponse) for _, msg in session.echoes[f.id])]
    assert answered == [f.type for f in session.fired if f.type != "no_answer"]  # the scripted gateway answers all but these
    fired = replay(session, session.config)
    assert [(f.type, round(f.t, 6)) for f in fired] == [(f.type, round(f.t, 6)) for f in session.fired]


def test_other_settings_move_the_triggers_and_the_grid_counts_them(tmp_path: Path) -> None:
    store = SessionStore(tmp_path / "sessions")
    scripted_session(store)
    session = load(store, SESSION)
    own = session.config

    def when(config: EngagementConfig, kind: str) -> list[float]:
        return [round(f.t - T0, 1) for f in replay(session, config) if f.type == kind]

    assert when(own, "face_absent") == [53.0]
    assert when(changed(own, {"face_absent": 5}), "face_absent") == [55.0]
    assert when(changed(own, {"gaze": 0.2}), "head_turned") == [30.0] and when(changed(own, {"gaze": 0.1}), "head_turned") == []
    rows = run_grid([(session, own)], parse_grid(["face_absent=2,3,5", "gaze=0.1,0.3"]))
    by_label = {r.label: r for r in rows}
    assert len(rows) == 6
    same = by_label["face_absent=3 gaze=0.3"]
    assert (same.earlier, same.later, same.added, same.dropped) == (0, 0, 0, 0)
    assert by_label["face_absent=2 gaze=0.3"].earlier == 1 and by_label["face_absent=5 gaze=0.3"].later == 1
    assert by_label["face_absent=3 gaze=0.1"].dropped == 1
    assert by_label["face_absent=3 gaze=0.3"].per_minute["face_absent"] == pytest.approx(0.5)


def test_a_bad_setting_names_the_field() -> None:
    with pytest.raises(ConfigError, match="engagement.gaze_threshold"):
        changed(EngagementConfig(), {"gaze": 1.5})
    with pytest.raises(ConfigError, match="engagement.face_gone"):
        changed(EngagementConfig(), {"face_gone": 2})


def test_the_command_prints_side_by_side_a_grid_and_a_figure(tmp_path: Path, heedful_env) -> None:
    store = SessionStore(Path(heedful_env["HEEDFUL_DATA"]) / "sessions")
    scripted_session(store)

    def heedful(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([sys.executable, "-m", "heedful.services.cli", "replay", *args], env=heedful_env,
                              capture_output=True, text=True, timeout=60)

    own = heedful(SESSION)
    assert own.returncode == 0, own.stderr
    assert "same triggers as fired: yes" in own.stdout
    moved = heedful(SESSION, "--set", "face_absent=5")
    assert "same triggers as fired: no" in moved.stdout and "+2.00s" in moved.stdout
    figure = tmp_path / "grid.png"
    grid = heedful(SESSION, "--grid", "face_absent=2,3,5", "gaze=0.2,0.3", "--plot", str(figure))
    assert grid.returncode == 0, grid.stderr
    assert grid.stdout.count("face_absent=") == 6 and "earlier" in grid.stdout
    assert figure.stat().st_size > 1000
    bad = heedful(SESSION, "--grid", "gaze=2")
    assert bad.returncode == 2 and "engagement.gaze_threshold" in bad.stderr


def test_a_message_arrives_at_its_stamp_unless_the_machine_stalled() -> None:
    from heedful.services.tools.replay.engine import arrival

    obs = observation(window_end=T0)
    assert arrival(obs, T0 + 0.1) == T0  # the logger lagged alone
    assert arrival(obs, T0 + 0.6) == T0 + 0.6  # everyone got it late
    assert arrival(context(t=T0 + 5), T0) == T0  # a clock ahead of the logger's is not used
