"""The logger keeps the real session and trusts no sender's clock (issue 32).

Before: a second ``SessionStarted`` ended the live session (the quiz went on
unrecorded), a start with an existing id reopened a finished session and
rewrote its meta, and a start stamped in the future kept it from ``purge``
for ever. Stamps from the wire are now checked against the receiver's clock.
"""

from __future__ import annotations

import json
import time

import msgspec

from heedful.services.logger.recorder import Recorder
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.sessions import SessionStore

from .conftest import wait_for
from .samples import observation

LIVE, OTHER = "s-11111111", "s-22222222"


def record(recorder: Recorder, topic: topics.Topic, at: float, msg: m.Message) -> None:
    line = msgspec.json.encode({"key": topic.key("marty-1"), "at": at, "msg": msg})
    recorder.record(topic.key("marty-1"), at, line, msg)


def kinds(store: SessionStore, session_id: str) -> list[str]:
    return [r["msg"]["message"] for r in store.records(session_id)]


def test_a_second_start_does_not_end_the_live_session(tmp_path) -> None:
    store = SessionStore(tmp_path)
    recorder = Recorder(store)
    now = time.time()
    record(recorder, topics.SESSION_STARTED, now, m.SessionStarted(session_id=LIVE, bank="b", t=now))
    record(recorder, topics.SESSION_STARTED, now + 1, m.SessionStarted(session_id=OTHER, bank="evil", t=now + 1))
    record(recorder, topics.OBSERVATION, now + 2, observation())
    record(recorder, topics.SESSION_ENDED, now + 3, m.SessionEnded(session_id=LIVE, reason="finished", t=now + 3))
    recorder.close()
    assert kinds(store, LIVE) == ["session.started", "sensing.observation", "session.ended"]
    assert store.is_final(LIVE) and json.loads((store.folder(LIVE) / "session.json").read_text())["end_reason"] == "finished"
    assert OTHER not in store.ids()
    assert recorder.refused["second_start"] == 1


def test_a_finished_session_is_never_reopened(tmp_path) -> None:
    store = SessionStore(tmp_path)
    recorder = Recorder(store)
    now = time.time()
    record(recorder, topics.SESSION_STARTED, now, m.SessionStarted(session_id=LIVE, bank="b", t=now))
    record(recorder, topics.SESSION_ENDED, now + 1, m.SessionEnded(session_id=LIVE, reason="finished", t=now + 1))
    meta = (store.folder(LIVE) / "meta.json").read_text()
    record(recorder, topics.SESSION_STARTED, now + 2, m.SessionStarted(session_id=LIVE, bank="evil", t=now + 200))
    record(recorder, topics.TRANSCRIPT, now + 3, m.Transcript(text="forged", confidence=1, start=now, end=now + 3, engine="x", t=now + 3))
    recorder.close()
    assert (store.folder(LIVE) / "meta.json").read_text() == meta
    assert kinds(store, LIVE) == ["session.started", "session.ended"]
    assert recorder.refused["reopen"] == 1


def test_stamps_are_checked_against_the_receiver_s_clock_and_purge_uses_the_receiver_s_times(tmp_path) -> None:
    store = SessionStore(tmp_path)
    recorder = Recorder(store)
    now = time.time()
    # A start from far in the future (or a replay from long ago) opens nothing.
    record(recorder, topics.SESSION_STARTED, now, m.SessionStarted(session_id=OTHER, bank="b", t=now + 10 * 86400))
    record(recorder, topics.SESSION_STARTED, now, m.SessionStarted(session_id="s-33333333", bank="b", t=0.0))
    assert store.ids() == []
    # A start 2 minutes off is within the bound; the receiver's time is what is kept.
    record(recorder, topics.SESSION_STARTED, now, m.SessionStarted(session_id=LIVE, bank="b", t=now + 120))
    assert store.meta(LIVE)["started_at"] == now
    for stale in (m.QuizPause(paused=False, t=0.0), m.EmergencyStop(engaged=False, t=0.0),
                  m.Transcript(text="replayed words", confidence=1, start=0.0, end=0.0, engine="x", t=0.0),
                  m.SessionEnded(session_id=LIVE, reason="finished", t=now - 3600)):
        topic = {m.QuizPause: topics.QUIZ_PAUSE, m.EmergencyStop: topics.ESTOP, m.Transcript: topics.TRANSCRIPT,
                 m.SessionEnded: topics.SESSION_ENDED}[type(stale)]
        record(recorder, topic, now + 1, stale)
    # A stop with any stamp is recorded: it happened (the robot acted on it).
    record(recorder, topics.ESTOP, now + 2, m.EmergencyStop(reason="teacher", t=0.0))
    assert not store.is_final(LIVE)
    assert kinds(store, LIVE) == ["session.started", "robot.estop"]
    assert recorder.refused["stale_stamp"] == 6
    recorder.close()
    # An old meta whose sender said "the future" is purged by when this machine wrote it.
    (store.folder(LIVE) / "meta.json").write_text(json.dumps({"session_id": LIVE, "robot_id": "marty-1", "started_at": now + 10 * 86400}))
    assert store.purge(30, now=now + 31 * 86400) == [LIVE]


def test_a_session_whose_quiz_stopped_ends_and_the_next_one_is_recorded(tmp_path) -> None:
    store = SessionStore(tmp_path)
    recorder = Recorder(store, quiz_gone_sec=5.0)
    now = time.time()
    record(recorder, topics.SESSION_STARTED, now, m.SessionStarted(session_id=LIVE, bank="b", t=now))
    recorder.quiz_presence("marty-1", False, now + 1)  # killed: no SessionEnded
    recorder.quiz_presence("marty-1", True, now + 2)
    record(recorder, topics.SESSION_STARTED, now + 3, m.SessionStarted(session_id=OTHER, bank="b", t=now + 3))
    assert store.is_final(LIVE) and json.loads((store.folder(LIVE) / "session.json").read_text())["end_reason"] == "quiz_gone"
    recorder.quiz_presence("marty-1", False, now + 4)
    recorder.tick(now + 5)
    assert not store.is_final(OTHER)  # its end may still be on its way
    recorder.tick(now + 9.5)
    assert store.is_final(OTHER)


def test_the_bus_refuses_a_replayed_pause_release_or_transcript(open_peer) -> None:
    sender, receiver = Bus(open_peer(), "dashboard", "marty-1"), Bus(open_peer(), "quiz", "marty-1")
    got: Inbox[Received] = Inbox()
    for topic in (topics.QUIZ_PAUSE, topics.ESTOP, topics.TRANSCRIPT):
        receiver.subscribe(topic, got.put)
    pause, estop, transcript = (sender.publisher(t) for t in (topics.QUIZ_PAUSE, topics.ESTOP, topics.TRANSCRIPT))
    wait_for(lambda: pause.put(m.QuizPause(paused=True, t=time.time())) or got.get(0.2), what="a fresh pause")
    while got.get(0.2) is not None:
        pass
    pause.put(m.QuizPause(paused=False, t=0.0))
    estop.put(m.EmergencyStop(engaged=False, t=0.0))
    transcript.put(m.Transcript(text="twelve", confidence=1.0, start=0.0, end=0.0, engine="x", t=0.0))
    estop.put(m.EmergencyStop(reason="teacher", t=0.0))  # a stop is never refused
    first = got.get(5)
    assert first is not None and isinstance(first.msg, m.EmergencyStop) and first.msg.engaged
    assert got.get(0.5) is None
    wait_for(lambda: receiver.counters.get("rejected", 0) >= 3, timeout=5, what="the three replays counted")
    sender.close()
    receiver.close()


def test_the_logger_process_keeps_the_live_session_and_ends_one_whose_quiz_stopped(tmp_path, router, open_peer, spawn, heedful_env) -> None:
    logger = spawn("logger", "--connect", router, "--robot-id", "marty-1")
    logger.wait_stderr("recording", timeout=30)
    store = SessionStore(tmp_path / "data" / "sessions")
    quiz = Bus(open_peer(), "quiz", "marty-1")  # its liveliness token is the quiz's
    impostor = Bus(open_peer(), "impostor", "marty-1", alive=False)
    started = quiz.publisher(topics.SESSION_STARTED)
    assert started.wait_for_subscribers(20)
    started.put(m.SessionStarted(session_id=LIVE, bank="b", t=time.time()))
    wait_for(lambda: LIVE in store.ids(), timeout=10, what="the live session")
    forged = impostor.publisher(topics.SESSION_STARTED)
    assert forged.wait_for_subscribers(20)
    forged.put(m.SessionStarted(session_id=OTHER, bank="evil", t=time.time()))
    logger.wait_stderr(f"ignored a start of session {OTHER}", timeout=10)
    quiz.publisher(topics.OBSERVATION).put(observation(window_end=time.time()))
    # The quiz is killed mid-session (no end): its token goes, and the session ends after the grace.
    quiz.close()
    wait_for(lambda: store.is_final(LIVE), timeout=20, what="the session whose quiz stopped to end")
    assert json.loads((store.folder(LIVE) / "session.json").read_text())["end_reason"] == "quiz_gone"
    assert "sensing.observation" in kinds(store, LIVE) and OTHER not in store.ids()
    # A new quiz's session is recorded.
    again = Bus(open_peer(), "quiz", "marty-1")
    next_start = again.publisher(topics.SESSION_STARTED)
    wait_for(lambda: next_start.put(m.SessionStarted(session_id="s-44444444", bank="b", t=time.time())) or "s-44444444" in store.ids(),
             timeout=20, what="the next session")
    again.close()
    impostor.close()
    assert logger.stop() == 0
