"""Session records: crash safety, the document's schema, delete and purge, the report."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import msgspec
import pytest

from heedful.services.logger.recorder import Recorder
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus
from heedful.shared.sessions import SessionDocument, SessionStore

from .conftest import need_tool, wait_for
from .samples import observation, trigger


def test_killing_the_logger_loses_at_most_the_last_second(tmp_path: Path, router, open_peer, spawn, heedful_env) -> None:
    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path / "data"))
    logger = spawn("logger", "--connect", router, "--robot-id", "marty-1", env=env)
    logger.wait_stderr("recording heedful/marty-1/**", timeout=20)
    bus = Bus(open_peer(), "quiz", "marty-1")
    started, ended = bus.publisher(topics.SESSION_STARTED), bus.publisher(topics.SESSION_ENDED)
    observations = bus.publisher(topics.OBSERVATION)
    store = SessionStore(tmp_path / "data" / "sessions")
    wait_for(lambda: started.put(m.SessionStarted(session_id="s-c0ffee01", bank="maths-7-14", t=time.time())) or store.ids(),
             timeout=20, what="the session folder")
    sent: dict[int, float] = {}

    def publish(seq: int) -> None:
        sent[seq] = time.time()
        observations.put(observation(frames=seq, window_end=time.time()))
        time.sleep(0.02)

    for seq in range(1, 150):  # 3 s of observations at 50 Hz
        publish(seq)
    killed_at = time.time()
    logger.proc.send_signal(signal.SIGKILL)
    logger.proc.wait(timeout=5)
    for lost in range(150, 199):  # lost: no logger is running
        publish(lost)
    again = spawn("logger", "--connect", router, "--robot-id", "marty-1", env=env)
    again.wait_stderr("continuing session s-c0ffee01", timeout=20)
    again.wait_stderr("recording heedful/marty-1/**", timeout=20)
    first_after = lost + 1
    for seq in range(first_after, first_after + 100):
        publish(seq)
    wait_for(lambda: ended.put(m.SessionEnded(session_id="s-c0ffee01", reason="finished", t=time.time())) or store.is_final("s-c0ffee01"),
             timeout=20, what="the finalised document")
    document = msgspec.json.decode((store.folder("s-c0ffee01") / "session.json").read_bytes(), type=SessionDocument)
    logged = {obs.msg["frames"] for obs in document.observations}
    before_kill = {s for s, at in sent.items() if at < killed_at - 1.0}
    assert before_kill and before_kill <= logged, f"missing from before the kill: {sorted(before_kill - logged)[:10]}"
    # After the restart the same session goes on (a late-joining subscriber may miss the first few).
    assert len({s for s in logged if s >= first_after}) >= 90
    assert document.session_id == "s-c0ffee01" and document.robot_id == "marty-1" and document.end_reason == "finished"
    assert again.stop() == 0


def make_session(store: SessionStore, session_id: str, started_at: float, voice_dir: Path) -> None:
    recorder = Recorder(store, voice_dir=voice_dir)
    encoder = msgspec.json.Encoder()
    say = m.SayRequest(id=f"say-{session_id}", text="Hello there, let's begin our quiz!", priority="question", t=started_at)
    voice_dir.mkdir(parents=True, exist_ok=True)
    (voice_dir / f"{say.id}.wav").write_bytes(b"RIFF")
    messages = [
        ("quiz/started", m.SessionStarted(session_id=session_id, bank="maths-7-14", t=started_at)),
        ("sensing/observation", observation()),
        ("engagement/trigger", trigger()),
        ("quiz/say", say),
        ("speech_out/state", m.SpeechState(say_id=say.id, state="finished", priority="question", requested_at=started_at,
                                           started_at=started_at + 0.2, ended_at=started_at + 2.2, t=started_at + 2.2)),
        ("quiz/ended", m.SessionEnded(session_id=session_id, reason="finished", t=started_at + 3)),
    ]
    for key, msg in messages:
        service, name = key.split("/")
        full = topics.Topic(service, name, type(msg)).key("marty-1")
        recorder.record(full, started_at, encoder.encode({"key": full, "at": started_at, "msg": msg}), msg)


def test_document_schema_delete_and_purge_leave_nothing_behind(tmp_path: Path) -> None:
    store, voice = SessionStore(tmp_path / "sessions"), tmp_path / "voice"
    make_session(store, "s-0001aaaa", time.time(), voice)
    make_session(store, "s-0002bbbb", time.time() - 40 * 86400, voice)
    document = msgspec.json.decode((store.folder("s-0001aaaa") / "session.json").read_bytes(), type=SessionDocument)
    assert document.counts["observations"] == 1 and document.counts["triggers"] == 1 and document.counts["quiz"] == 2
    assert store.purge(30, voice_dir=voice) == ["s-0002bbbb"]
    assert store.ids() == ["s-0001aaaa"] and not (voice / "say-s-0002bbbb.wav").exists()
    assert store.delete("s-0001aaaa", voice_dir=voice) == 1
    assert list((tmp_path / "sessions").iterdir()) == [] and list(voice.iterdir()) == []


def test_sessions_command_lists_exports_and_deletes(tmp_path: Path, heedful_env) -> None:
    import sys

    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path))
    store = SessionStore(tmp_path / "sessions")
    make_session(store, "s-0003cccc", time.time(), tmp_path / "speech-out")
    def run(*a: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "heedful.services.cli", "sessions", *a], env=env, capture_output=True, text=True,
                              timeout=60)

    listed = run("list")
    assert "s-0003cccc" in listed.stdout and "finished" in listed.stdout
    exported = json.loads(run("export", "s-0003cccc").stdout)
    assert exported["session_id"] == "s-0003cccc"
    assert run("export", "s-nothere00").returncode == 1
    assert "deleted s-0003cccc and 1 voice files" in run("delete", "s-0003cccc", "--yes").stdout
    assert run("list").stdout.strip() == ""


def test_session_ids_are_random_not_names() -> None:
    from heedful.quiz.bank import builtin
    from heedful.quiz.engine import QuizEngine
    from heedful.services.quiz.flow import QuizConfig, QuizFlow

    ids = {QuizFlow(QuizEngine(builtin()), QuizConfig()).session_id for _ in range(50)}
    assert len(ids) == 50 and all(i.startswith("s-") and len(i) == 14 for i in ids)


@pytest.mark.slow
def test_report_renders_and_shows_in_headless_chromium(tmp_path: Path) -> None:
    from heedful.services.tools.report.render import render

    store, voice = SessionStore(tmp_path / "sessions"), tmp_path / "voice"
    make_session(store, "s-0004dddd", time.time(), voice)
    page = render("s-0004dddd", store)
    text = page.read_text()
    # One plot (the engagement timeline): the others have nothing to show and are left out, not drawn empty.
    assert text.count("<img") == 1 and "Avg TTS Question (s)" in text and "<td>2.00</td>" in text
    chromium = need_tool("chromium", "chromium-browser")
    shot = tmp_path / "report.png"
    subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={tmp_path / 'chrome'}",
                    f"--screenshot={shot}", "--window-size=1200,2400", page.as_uri()], check=True, capture_output=True, timeout=90)
    assert shot.stat().st_size > 20_000, "the screenshot is blank"


def test_monitor_draws_in_a_terminal(router, open_peer, heedful_env, tmp_path: Path) -> None:
    need_tool("tmux")
    import sys

    name = f"heedful-monitor-{os.getpid()}"
    config = heedful_env["HEEDFUL_ZENOH_CONFIG"]
    command = f"env HEEDFUL_ZENOH_CONFIG={config} {sys.executable} -m heedful.services.cli monitor --connect {router}"
    subprocess.run(["tmux", "new-session", "-d", "-s", name, "-x", "140", "-y", "45", command], check=True)
    try:
        engagement = Bus(open_peer(), "engagement", "marty-7")
        sensing = Bus(open_peer(), "sensing", "marty-7")
        observations, triggers = sensing.publisher(topics.OBSERVATION), engagement.publisher(topics.TRIGGER)

        def screen() -> str:
            observations.put(observation(gaze_on_robot=0.25, window_end=time.time()))
            triggers.put(trigger("head_turned", robot_id="marty-7", t=time.time()))
            return subprocess.run(["tmux", "capture-pane", "-p", "-t", name], capture_output=True, text=True).stdout

        drawn = wait_for(lambda: (lambda s: s if "head_turned" in s and "0.25" in s else "")(screen()), timeout=30, what="the dashboard")
        assert "marty-7" in drawn and "engagement" in drawn and "gaze" in drawn
    finally:
        subprocess.run(["tmux", "kill-session", "-t", name], capture_output=True)
