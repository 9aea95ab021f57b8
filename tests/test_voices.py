"""The PC's system voice (pyttsx3 on espeak-ng) behind Piper's interface, and speaking slower on request."""

from __future__ import annotations

import time

import numpy as np
import pytest

from heedful.services.speech_in.sources import read_wav
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received

from .conftest import need_tool, wait_for

pytestmark = pytest.mark.slow


@pytest.fixture(autouse=True)
def _espeak() -> None:
    need_tool("espeak-ng", library="espeak-ng")


def test_the_system_voice_makes_speech_that_whisper_understands() -> None:
    from heedful.services.speech_in.recognizers import WhisperRecognizer
    from heedful.services.speech_in.sources import to_16k
    from heedful.services.speech_out.system_voice import SystemSynth

    voice = SystemSynth()
    audio = np.concatenate(list(voice.chunks("What is seven times eight? Take your time.")))
    assert voice.sample_rate > 8000 and len(audio) / voice.sample_rate > 1.0
    text, _ = WhisperRecognizer("faster-whisper-base", "en").transcribe(to_16k(audio, voice.sample_rate))
    assert "seven" in text.lower() or "7" in text, text


def test_the_system_voice_speaks_more_slowly_when_asked_and_back_at_its_pace_after() -> None:
    from heedful.services.speech_out.system_voice import SystemSynth

    voice = SystemSynth()
    text = "What is seven times eight?"
    lengths = [sum(len(c) for c in voice.chunks(text, pace=pace)) for pace in (1.0, 1.4, 1.0, 1.4)]
    normal, slower, again, slower_again = lengths
    assert slower > 1.25 * normal and slower_again > 1.25 * normal, lengths  # espeak-ng's rate is exact: 1.4 here
    assert abs(again - normal) < 0.05 * normal, lengths  # the rate after a slow sentence is the normal one again


def test_piper_speaks_more_slowly_when_asked() -> None:
    from heedful.services.speech_out.synth import PiperSynth

    piper = PiperSynth("en_US-joe-medium")
    normal = sum(len(c) for c in piper.chunks("What is seven times eight?"))
    slower = sum(len(c) for c in piper.chunks("What is seven times eight?", pace=1.4))
    # Pace 1.4 stretches the phonemes, not the silence around them, and Piper's
    # noise varies durations from run to run: 1.25 to 1.35 times as long here.
    assert slower > 1.15 * normal


def test_speech_out_with_the_system_voice_says_reports_and_stops_within_100_ms(tmp_path, router, open_peer, spawn) -> None:
    out = spawn("speech-out", "--connect", router, "--robot-id", "marty-1", "--wav-dir", str(tmp_path / "voice"), "--system-voice")
    out.wait_stderr("speaking with the system voice", timeout=60)
    bus = Bus(open_peer(), "quiz", "marty-1")
    states: Inbox[Received] = Inbox()
    bus.subscribe(topics.SPEECH_STATE, states.put)
    quiz, stop = bus.publisher(topics.QUIZ_SAY), bus.publisher(topics.STOP_SPEECH)
    said: list[str] = []

    def finished_one() -> bool:
        request = m.SayRequest(id=f"say-{time.monotonic_ns()}", text="Ready.", priority="feedback", t=time.time())
        said.append(request.id)
        quiz.put(request)
        while (item := states.get(0.5)) is not None:
            if item.msg.say_id in said and item.msg.state == "finished":
                return True
        return False

    wait_for(finished_one, timeout=20, what="speech-out to say something")
    while states.get(1.0) is not None:
        pass  # let earlier pings finish
    ping = next(i for i in said if (tmp_path / "voice" / f"{i}.wav").exists())
    assert len(read_wav(tmp_path / "voice" / f"{ping}.wav")) > 1600, "the saved voice is silent"

    long = "Let's count together slowly. One, two, three, four, five, six, seven, eight, nine, ten. Now back down again."
    request = m.SayRequest(id="say-long", text=long, priority="question", t=time.time())
    quiz.put(request)
    begun = states.get(10)
    assert begun is not None and begun.msg.say_id == "say-long" and begun.msg.state == "started"
    time.sleep(0.5)  # let it play a while: the stop must cut speech, not a queue
    stopped_at = time.time()
    stop.put(m.StopSpeech(reason="hand_raised", t=stopped_at))
    ended = states.get(5)
    assert ended is not None and ended.msg.say_id == "say-long" and ended.msg.state == "interrupted"
    assert ended.msg.ended_at - stopped_at <= 0.1, f"stopped {ended.msg.ended_at - stopped_at:.3f} s after the stop"
    assert out.stop() == 0
