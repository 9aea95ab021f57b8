"""The README's main command, end to end, as a new user runs it."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import msgspec
import pytest

from heedful.shared.messages import TRIGGER_TYPES
from heedful.shared.sessions import SessionDocument, SessionStore

pytestmark = pytest.mark.slow


def test_demo_runs_a_whole_session_with_every_trigger(tmp_path: Path, heedful_env) -> None:
    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path / "data"))
    started = time.monotonic()
    demo = subprocess.run([sys.executable, "-m", "heedful.services.cli", "demo"], env=env, capture_output=True, text=True, timeout=480)
    elapsed = time.monotonic() - started
    assert demo.returncode == 0, demo.stdout[-3000:] + demo.stderr[-3000:]
    assert elapsed < 480  # about 4.5 minutes on a quiet machine: the session itself is 4 minutes
    store = SessionStore(tmp_path / "data" / "sessions")
    (session_id,) = store.ids()
    document = msgspec.json.decode((store.folder(session_id) / "session.json").read_bytes(), type=SessionDocument)
    assert document.end_reason == "finished"
    fired = {r.msg["id"]: r.msg["type"] for r in document.triggers}
    assert set(fired.values()) == set(TRIGGER_TYPES), f"triggers: {sorted(set(fired.values()))}"
    answered = {r.msg["trigger_id"]: r.msg for r in document.responses if r.msg["message"] == "llm.response"}
    for trigger_id, kind in fired.items():
        response = answered.get(trigger_id)
        assert response is not None, f"{kind} got no response"
        # A model reply passed the checks: its last attempt, or the first sentence said from an attempt
        # whose rest then failed (kept as the reply, marked chosen).
        attempts = response["attempts"]
        # With several candidates the one chosen need not be the last (a later one may have been refused).
        assert response["fallback_used"] or attempts[-1]["verdict"] == "ok" or any(
            a["chosen"] and (a["verdict"] == "ok" or a["raw"].strip().startswith(response["text"])) for a in attempts), attempts
    said = [r.msg for r in document.speech if r.msg["message"] == "speech.say" and r.msg["priority"] == "engagement"]
    assert said, "the robot said nothing about the triggers"
    results = [r for r in document.quiz if r.msg["message"] == "quiz.result"]
    assert len(results) >= 10
    assert (store.folder(session_id) / "report.html").exists()
    for line in ("session log:", "report:", "triggers:"):
        assert line in demo.stdout
    assert_replay_reproduces(session_id, env)


def assert_replay_reproduces(session_id: str, env: dict[str, str], *, exactly: bool = True) -> None:
    """``heedful replay`` with the session's own settings (from its log) fires exactly what fired.

    ``exactly`` False only asks that the session works as replay's input. A
    video session's engagement watched the camera before the session began,
    and the log keeps only the pre-session window of that, so the replay
    starts from another state (seen: 2 fired, 3 would fire, on a borderline
    still/moving clip).
    """
    replay = subprocess.run(
        [sys.executable, "-m", "heedful.services.cli", "replay", session_id], env=env, capture_output=True, text=True, timeout=60
    )
    assert replay.returncode == 0, replay.stderr
    assert "holds no engagement settings" not in replay.stderr
    assert "with the session's own settings" in replay.stdout, replay.stdout
    if exactly:
        assert "same triggers as fired: yes" in replay.stdout, replay.stdout


def test_demo_watches_a_video_with_real_sensing(tmp_path: Path, heedful_env) -> None:
    import cv2

    from . import images

    video = tmp_path / "child.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), 10, (512, 512))
    for i in range(50):
        writer.write(cv2.cvtColor(images.shifted(images.astronaut(), i % 5), cv2.COLOR_RGB2BGR))
    writer.release()
    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path / "data"))
    demo = subprocess.run([sys.executable, "-m", "heedful.services.cli", "demo", "--video", str(video), "--questions", "2", "--no-report"],
                          env=env, capture_output=True, text=True, timeout=240)
    assert demo.returncode == 0, demo.stdout[-2000:] + demo.stderr[-2000:]
    store = SessionStore(tmp_path / "data" / "sessions")
    (session_id,) = store.ids()
    document = msgspec.json.decode((store.folder(session_id) / "session.json").read_bytes(), type=SessionDocument)
    seen = [r.msg for r in document.observations]
    # Observations from MediaPipe on the video (the simulated child only answered).
    assert seen and any(o["face_detected"] and o["body_detected"] and o["frames"] > 0 for o in seen)
    assert len([r for r in document.quiz if r.msg["message"] == "quiz.result"]) == 2
    assert_replay_reproduces(session_id, env, exactly=False)


def _processes_with(marker: str) -> list[int]:
    """Processes whose environment holds ``marker`` (the demo's data folder)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if marker.encode() in (entry / "environ").read_bytes():
                    found.append(int(entry.name))
            except OSError:
                continue
    return found


@pytest.mark.skipif(not Path("/proc/self/environ").exists(), reason="reads /proc")
def test_a_demo_stopped_from_outside_stops_every_service(tmp_path: Path, heedful_env) -> None:
    import signal

    data = str(tmp_path / "data")
    env = dict(heedful_env, HEEDFUL_DATA=data)
    demo = subprocess.Popen([sys.executable, "-m", "heedful.services.cli", "demo", "--no-report"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        assert demo.stdout is not None
        for line in demo.stdout:
            if "the quiz begins" in line:
                break
        assert len(_processes_with(data)) >= 8, "the services are up"
        demo.send_signal(signal.SIGTERM)
        demo.send_signal(signal.SIGTERM)  # twice, as a process supervisor may: the stop still completes
        demo.wait(timeout=60)
        deadline = time.monotonic() + 10
        while _processes_with(data) and time.monotonic() < deadline:
            time.sleep(0.2)
        assert not _processes_with(data), "a service outlived the demo"
    finally:
        if demo.poll() is None:
            demo.kill()
