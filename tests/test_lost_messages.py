"""One lost message never freezes a session (issue 17, items 8 to 10): every wait
on another service ends, speech-out's coming and going resets its listeners,
sensing fails loudly, and a torn log line costs nothing more."""

from __future__ import annotations

import json
import signal
import socket
import threading
import time
from pathlib import Path

import cv2
import msgspec
import numpy as np
import pytest

from heedful.services.logger.recorder import Recorder
from heedful.services.sensing.config import SensingConfig
from heedful.services.speech_out.sinks import WavSink
from heedful.services.speech_out.speaker import Speaker
from heedful.services.speech_out.synth import PiperSynth
from heedful.shared import messages as m
from heedful.shared import systemd, topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.sessions import SessionStore

from . import images
from .conftest import wait_for
from .samples import T0, observation

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def piper() -> PiperSynth:
    return PiperSynth("en_US-joe-medium")


# 8. every wait has an end -----------------------------------------------------

def test_killing_speech_out_mid_question_the_session_goes_on_within_seconds(tmp_path, router, open_peer, spawn) -> None:
    bus = Bus(open_peer(), "tester", "marty-1")
    states: Inbox[Received] = Inbox()
    contexts: Inbox[Received] = Inbox()
    bus.subscribe(topics.SPEECH_STATE, states.put)
    bus.subscribe(topics.QUIZ_CONTEXT, contexts.put)
    slow = tmp_path / "host.toml"
    slow.write_text("[speech_out]\nlength_scale = 2.5\n")  # a slow voice: the question plays for seconds, the kill lands inside it
    speech_out = spawn(
        "speech-out", "--connect", router, "--robot-id", "marty-1", "--wav-dir", str(tmp_path / "voice"), "--config", str(slow)
    )
    speech_out.wait_stderr("speech_out ready", timeout=60)
    spawn("quiz", "--connect", router, "--robot-id", "marty-1", "--seed", "5")
    started = wait_for(lambda: next((s for s in iter(lambda: states.get(0.1), None)
                                     if s.msg.state == "started" and s.msg.priority == "question"), None), timeout=30,
                       what="the first question to start playing")
    speech_out.proc.send_signal(signal.SIGKILL)
    killed = time.monotonic()
    speech_out.proc.wait(5)
    ended = [s for s in iter(lambda: states.get(0.1), None) if s.msg.say_id == started.msg.say_id]
    assert not ended, f"the question ended before the kill ({ended[0].msg.state}): the test proves nothing"

    def waiting() -> bool:
        return any(c.msg.state == "waiting" for c in iter(lambda: contexts.get(0.1), None))

    wait_for(waiting, timeout=10, what="the quiz to stop waiting for the dead speaker")
    took = time.monotonic() - killed
    print(f"speech-out killed mid-question ({started.msg.say_id}); the quiz waits for an answer {took:.2f} s later")
    assert took < 5.0
    typed = bus.publisher(topics.TYPED_ANSWER)
    wait_for(lambda: typed.put(m.TypedAnswer(text="I don't know", t=time.time())) or any(
        c.msg.state == "feedback" for c in iter(lambda: contexts.get(0.2), None)), timeout=30,
        what="the session to go on")  # the first words wait for safeguarding to be ready: seconds on a loaded machine


def test_speech_in_listens_again_when_speech_out_dies_or_never_ends(router, open_peer) -> None:
    from heedful.services.speech_in.__main__ import Listener
    from heedful.services.speech_in.config import SpeechInConfig
    from heedful.services.speech_in.recognizers import make_recognizer

    config = SpeechInConfig(engine="whisper")
    recognizer = make_recognizer("whisper", vosk_model=config.vosk_model, whisper_model=config.whisper_model, language="en")
    bus = Bus(open_peer(), "speech_in", "marty-1")
    listener = Listener(config, recognizer, bus)
    bus.watch("speech_out", listener.on_speaker)
    speaker_session = open_peer()
    speaker = Bus(speaker_session, "speech_out", "marty-1")
    time.sleep(0.5)
    started = m.SpeechState(say_id="say-1", state="started", priority="question", requested_at=T0, t=time.time())
    listener.on_speech_state(Received("", "marty-1", started, time.time()))
    assert listener.deaf()
    speaker.close()
    speaker_session.close()  # speech-out is gone: its liveliness token goes with it
    wait_for(lambda: not listener.deaf(), timeout=5, what="speech-in to listen again after speech-out died")

    short = Listener(SpeechInConfig(engine="whisper", robot_speech_max_sec=0.5), recognizer, bus)
    short.on_speech_state(Received("", "marty-1", started, time.time()))
    assert short.deaf()
    wait_for(lambda: not short.deaf(), timeout=3, what="an utterance that never ended to stop deafening speech-in")


def test_an_error_while_playing_reports_the_saying_failed_and_the_speaker_carries_on(tmp_path, piper) -> None:
    states: Inbox[m.SpeechState] = Inbox()
    speaker = Speaker(piper, WavSink(tmp_path, 20), states.put)
    try:
        # Piper itself raises ValueError on a NUL character: the sound library's own error.
        speaker.say(m.SayRequest(id="say-bad", text="Hello\x00 there.", priority="question", t=time.time()))
        speaker.say(m.SayRequest(id="say-next", text="Well done.", priority="feedback", t=time.time()))
        ends = {}
        wait_for(lambda: (s := states.get(0.2)) is not None and s.state != "started" and ends.setdefault(s.say_id, s) and len(ends) == 2,
                 timeout=30, what="both sayings to end")
        assert ends["say-bad"].state == "failed" and "ValueError" in ends["say-bad"].detail
        assert ends["say-next"].state == "finished"
    finally:
        speaker.close()


def test_a_flood_of_say_requests_cannot_bury_the_next_question(tmp_path, piper) -> None:
    states: Inbox[m.SpeechState] = Inbox(100_000)
    speaker = Speaker(piper, WavSink(tmp_path, 20), states.put)
    try:
        flooded = time.monotonic()
        for i in range(300):
            speaker.say(m.SayRequest(id=f"say-flood-{i}", text="Look at me, please.", priority="engagement", t=time.time()))
        speaker.say(m.SayRequest(id="say-question", text="What is six plus two?", priority="question", t=time.time()))
        stale = m.SayRequest(id="say-stale", text="This is old news.", priority="feedback", t=time.time())
        speaker.say(stale, received_at=time.time() - 3600)
        seen: dict[str, m.SpeechState] = {}

        def question_started() -> bool:
            while (s := states.get(0.1)) is not None:
                seen.setdefault(f"{s.say_id}/{s.state}", s)
            return "say-question/started" in seen

        wait_for(question_started, timeout=20, what="the question to be said despite the flood")
        took = time.monotonic() - flooded
        print(f"after 300 engagement say requests, the question started {took:.1f} s later")
        dropped = [s for key, s in seen.items() if key.endswith("/failed") and "dropped" in s.detail]
        assert len(dropped) >= 290, "the flood was not dropped (and reported) as it came"
        wait_for(lambda: (question_started(), "say-stale/failed" in seen)[1], timeout=20, what="the stale feedback to be reported")
        assert "expired" in seen["say-stale/failed"].detail
    finally:
        speaker.close()


def test_the_watchdog_is_fed_only_while_the_worker_threads_live(tmp_path, open_peer, monkeypatch) -> None:
    address = str(tmp_path / "notify")
    listener = socket.socket(socket.AF_UNIX, socket.SOCK_DGRAM)
    listener.bind(address)
    listener.settimeout(0.5)
    monkeypatch.setenv("NOTIFY_SOCKET", address)
    monkeypatch.setenv("WATCHDOG_USEC", "200000")
    bus = Bus(open_peer(), "tester", "marty-1")
    finish = threading.Event()
    worker = threading.Thread(target=finish.wait, daemon=True)
    worker.start()
    bus.keep_alive(worker)
    stop = threading.Event()
    systemd.watchdog(bus.healthy, stop)
    try:
        assert listener.recv(64) == b"WATCHDOG=1"
        finish.set()
        worker.join(2)
        deadline = time.monotonic() + 0.3
        while time.monotonic() < deadline:  # what was sent before the thread ended
            try:
                listener.recv(64)
            except TimeoutError:
                break
        with pytest.raises(TimeoutError):
            listener.recv(64)
    finally:
        stop.set()
        listener.close()
        bus.close()


# 9. sensing fails loudly ------------------------------------------------------

def short_video(path: Path, frames: int = 8) -> Path:
    """A real video file: a camera that gives ``frames`` frames, then none."""
    picture = cv2.resize(images.astronaut()[:, :, ::-1], (320, 240))
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (320, 240))
    for _ in range(frames):
        writer.write(picture)
    writer.release()
    return path


def test_a_camera_that_stops_giving_frames_is_reopened(tmp_path) -> None:
    from heedful.services.sensing.sources import camera_frames

    video = short_video(tmp_path / "camera.avi")
    opened: list[int] = []

    def open_camera() -> cv2.VideoCapture:
        opened.append(1)
        return cv2.VideoCapture(str(video))

    frames = camera_frames(open_camera, SensingConfig(width=320, height=240))
    got = [next(frames) for _ in range(20)]
    frames.close()
    assert len(got) == 20 and len(opened) >= 3, "the camera was not reopened after it stopped"


def test_a_camera_gone_for_good_ends_sensing_with_an_error(tmp_path) -> None:
    from heedful.services.sensing.sources import camera_frames
    from heedful.shared.errors import SensingError

    video = short_video(tmp_path / "camera.avi")
    opened: list[int] = []

    def open_camera() -> cv2.VideoCapture:
        opened.append(1)
        return cv2.VideoCapture(str(video) if len(opened) == 1 else str(tmp_path / "unplugged.avi"))

    started = time.monotonic()
    with pytest.raises(SensingError):
        for _ in camera_frames(open_camera, SensingConfig(width=320, height=240, camera_reopen_sec=1.0)):
            pass
    assert 1.0 <= time.monotonic() - started < 10 and len(opened) >= 2


def test_a_detector_error_ends_sensing_with_the_error() -> None:
    from heedful.services.sensing.__main__ import Sensing
    from heedful.services.sensing.detector import Detector

    with Detector() as detector:
        sensing = Sensing(SensingConfig(), detector)
        sensing.ring.put((np.zeros((10, 10, 3), np.float64), 0.0))  # MediaPipe refuses this frame
        sensing.work(threading.Event())
    assert isinstance(sensing.error, ValueError)


def test_a_live_camera_that_fails_exits_non_zero(tmp_path, router, spawn) -> None:
    # No camera here: sensing must refuse to start, non-zero, not report "source ended" and exit 0.
    sensing = spawn("sensing", "--connect", router, "--robot-id", "marty-1", "--camera", "9")
    assert sensing.proc.wait(timeout=60) != 0
    assert not any("source ended" in line for line in sensing.stderr)


# 10. a torn line --------------------------------------------------------------

def test_a_torn_last_line_is_cut_on_resume_so_the_next_record_is_kept(tmp_path) -> None:
    store = SessionStore(tmp_path)
    folder = store.folder("s-7070abcd")
    folder.mkdir(parents=True)
    (folder / "meta.json").write_text(json.dumps({"session_id": "s-7070abcd", "robot_id": "marty-1", "bank": "b", "started_at": T0}))
    key = topics.OBSERVATION.key("marty-1")
    whole = msgspec.json.encode({"key": key, "at": T0, "msg": observation()})
    (folder / "log.jsonl").write_bytes(whole + b"\n" + whole[:40])  # the power went mid-line
    recorder = Recorder(store)
    assert recorder.resume() == ["s-7070abcd"]
    after = observation(gaze_on_robot=0.25)
    recorder.record(key, T0 + 1, msgspec.json.encode({"key": key, "at": T0 + 1, "msg": after}), after)
    recorder.close()
    records = list(store.records("s-7070abcd"))
    assert [r["msg"]["gaze_on_robot"] for r in records] == [0.9, 0.25]
    assert (folder / "log.jsonl").read_bytes().count(b"\n") == 2
