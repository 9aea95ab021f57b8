"""Every file of a session (records, report, the services' logs, the voice) and every export is 0600, in 0700 folders (issue 29.4).

Before: ``report.html``, the demo's service logs and ``sessions export`` files
were 0644 (the umask's), and they hold what the child said. This walks the
data folder after a session made the way the demo makes one, under a umask of 022.
"""

from __future__ import annotations

import os
import stat
import threading
import time
from pathlib import Path

import msgspec
import numpy as np
import pytest

from heedful.services.logger.recorder import Recorder
from heedful.services.speech_out.sinks import WavSink
from heedful.services.tools.demo.__main__ import Fleet, keep_logs_with_session
from heedful.services.tools.report.render import render
from heedful.services.tools.sessions.__main__ import main as sessions_main
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.sessions import SessionStore, private_dir

from .conftest import free_port, wait_for
from .samples import observation

SESSION = "s-0a0b0c0d"


@pytest.fixture
def open_umask():
    old = os.umask(0o022)
    yield
    os.umask(old)


def record(recorder: Recorder, topic: topics.Topic, at: float, msg: m.Message) -> None:
    key = topic.key("marty-1")
    recorder.record(key, at, msgspec.json.encode({"key": key, "at": at, "msg": msg}), msg)


def not_private(root: Path) -> list[str]:
    wrong = []
    for folder, dirs, files in os.walk(root):
        for name in dirs:
            if stat.S_IMODE((Path(folder) / name).stat().st_mode) != 0o700:
                wrong.append(f"{Path(folder, name).relative_to(root)}/ {stat.S_IMODE((Path(folder) / name).stat().st_mode):04o}")
        for name in files:
            if stat.S_IMODE((Path(folder) / name).stat().st_mode) != 0o600:
                wrong.append(f"{Path(folder, name).relative_to(root)} {stat.S_IMODE((Path(folder) / name).stat().st_mode):04o}")
    return wrong


def test_every_file_of_a_session_and_its_exports_is_the_owner_s_only(tmp_path, monkeypatch, open_umask, heedful_env) -> None:
    data = tmp_path / "data"
    monkeypatch.setenv("HEEDFUL_DATA", str(data))
    # The demo's way: the services' logs in a run folder, moved into the session's folder at the end.
    run_dir = data / "demo" / "20261217-101010"
    private_dir(run_dir)
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    fleet = Fleet(endpoint, heedful_env, run_dir)
    fleet.start("router", "--listen", endpoint)
    wait_for(lambda: (run_dir / "router.log").stat().st_size > 0, timeout=30, what="the router's log")
    fleet.stop()
    # The logger's session, with what a child said.
    store = SessionStore()
    recorder = Recorder(store)
    now = time.time()
    record(recorder, topics.SESSION_STARTED, now, m.SessionStarted(session_id=SESSION, bank="maths-7-14", t=now))
    record(recorder, topics.OBSERVATION, now + 1, observation())
    record(recorder, topics.TRANSCRIPT, now + 2, m.Transcript(text="my name is Sam", confidence=0.9, start=now + 1, end=now + 2,
                                                              engine="w", t=now + 2))
    record(recorder, topics.SESSION_ENDED, now + 3, m.SessionEnded(session_id=SESSION, reason="finished", t=now + 3))
    recorder.close()
    keep_logs_with_session(run_dir, store.folder(SESSION))
    # The robot's voice, the report, and the exports.
    sink = WavSink(data / "speech-out", 20)
    sink.play(iter([np.zeros(1600, np.float32)]), 16000, threading.Event(), lambda: None, "say-1")
    render(SESSION, store)
    exports = data / "exports"
    assert sessions_main(["export", SESSION, "--out", str(exports / "session.json")]) == 0
    assert sessions_main(["export", SESSION, "--mcap", str(exports / "session.mcap")]) == 0
    assert (store.folder(SESSION) / "report.html").exists() and (store.folder(SESSION) / "logs" / "router.log").exists()
    assert (exports / "session.mcap").exists()
    assert not_private(data) == []
    assert stat.S_IMODE(data.stat().st_mode) == 0o700


def test_an_export_into_a_folder_of_the_user_s_keeps_that_folder_and_is_0600(tmp_path, monkeypatch, open_umask) -> None:
    monkeypatch.setenv("HEEDFUL_DATA", str(tmp_path / "data"))
    store = SessionStore()
    recorder = Recorder(store)
    now = time.time()
    record(recorder, topics.SESSION_STARTED, now, m.SessionStarted(session_id=SESSION, bank="b", t=now))
    recorder.close()
    mine = tmp_path / "Documents"
    mine.mkdir(mode=0o755)
    os.chmod(mine, 0o755)
    assert sessions_main(["export", SESSION, "--out", str(mine / "s.json")]) == 0
    assert stat.S_IMODE((mine / "s.json").stat().st_mode) == 0o600
    assert stat.S_IMODE(mine.stat().st_mode) == 0o755
