"""Speech with real models: Piper speaks, faster-whisper and Vosk hear, over real Zenoh."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
import wave
from pathlib import Path

import numpy as np
import pytest

from heedful.quiz.answers import parse
from heedful.services.speech_in.recognizers import VoskRecognizer, WhisperRecognizer, normalise
from heedful.services.speech_in.sources import read_wav, to_16k
from heedful.services.speech_in.turns import Segmenter
from heedful.services.speech_in.vad import SAMPLE_RATE, EnergyDetector
from heedful.services.speech_out.synth import PiperSynth, sentences
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received

from .conftest import need_tool, service_counters, wait_for

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def piper() -> PiperSynth:
    return PiperSynth("en_US-joe-medium", steady=True)  # the same sound every run: a recogniser's slip is not luck


@pytest.fixture(scope="module")
def whisper() -> WhisperRecognizer:
    return WhisperRecognizer("faster-whisper-base", "en")


def speak(piper: PiperSynth, text: str, silence: float = 0.5) -> np.ndarray:
    """Piper's voice for ``text`` at 16 kHz, with silence around it."""
    audio = to_16k(np.concatenate(list(piper.chunks(text))), piper.sample_rate)
    pad = np.zeros(int(silence * SAMPLE_RATE), np.float32)
    return np.concatenate([pad, audio, pad])


def write_wav(path: Path, audio: np.ndarray) -> Path:
    with wave.open(str(path), "wb") as out:
        out.setnchannels(1)
        out.setsampwidth(2)
        out.setframerate(SAMPLE_RATE)
        out.writeframes((np.clip(audio, -1, 1) * 32767).astype("<i2").tobytes())
    return path


def test_sentences_split_for_streaming() -> None:
    assert sentences("Well done! What is 7 plus 5? Take your time.") == ["Well done!", "What is 7 plus 5?", "Take your time."]


def test_maths_symbols_become_words() -> None:
    assert normalise("What is 7x8?") == "What is 7 times 8?"
    assert normalise("3 + 4 = 7") == "3 plus 4 equals 7"


def test_a_decimal_whisper_writes_as_points_or_not_point_is_a_decimal() -> None:
    """tiny.en in babble wrote "Ah, two point five." as "Ah, in two points five." and "Erm, nought point seven five." as
    "Um, not point seven five.": the quiz read 5 and nothing. "Not" and "points" elsewhere are the words as said."""
    from heedful.quiz.intent import Intent, classify

    assert classify(normalise("Ah, in two points five.")) == Intent("answer", 2.5)
    assert classify(normalise("That'd be four points five.")) == Intent("answer", 4.5)
    assert classify(normalise("Um, not point seven five.")) == Intent("answer", 0.75)
    for said in ("Not now, please.", "I got ten points.", "Is it not twelve?", "Points five and six are the same."):
        assert normalise(said) == said


def test_piper_says_a_question_and_whisper_hears_it(piper, whisper) -> None:
    text, confidence = whisper.transcribe(speak(piper, "What is seven times eight?"))
    heard = normalise(text).lower()
    assert "7 times 8" in heard or "seven times eight" in heard, heard
    assert 0 < confidence <= 1


def test_voice_activity_finds_the_utterance(piper) -> None:
    audio = speak(piper, "Fifty six.", silence=1.0)
    vad = Segmenter(EnergyDetector())
    found = []
    for i in range(0, len(audio), 480):
        found += vad.feed(audio[i:i + 480])
    found += vad.flush()
    assert len(found) == 1
    assert 0.7 <= found[0].start <= 1.1 and found[0].end <= len(audio) / SAMPLE_RATE - 0.9


@pytest.mark.parametrize(("said", "value"), [("Fifty six.", 56), ("I think it's twelve.", 12), ("Five and a half.", 5.5)])
def test_child_like_answers_reach_the_quiz_parser_through_speech_in(tmp_path, piper, router, open_peer, spawn, said, value) -> None:
    wav = write_wav(tmp_path / "answer.wav", speak(piper, said, silence=1.0))
    bus = Bus(open_peer(), "quiz", "marty-1")
    heard: Inbox[Received] = Inbox()
    bus.subscribe(topics.TRANSCRIPT, heard.put)
    listener = spawn("speech-in", "--connect", router, "--robot-id", "marty-1", "--wav", str(wav), "--engine", "whisper")
    assert listener.proc.wait(timeout=120) == 0, listener.stderr[-15:]
    item = heard.get(5)
    assert item is not None, listener.stderr[-15:]
    transcript: m.Transcript = item.msg
    assert transcript.engine == "whisper" and transcript.end > transcript.start
    answer = parse(transcript.text)
    assert answer.kind == "number" and answer.value == pytest.approx(value), transcript.text


def test_speech_in_ignores_the_robot_s_own_voice(piper, open_peer) -> None:
    from heedful.services.speech_in.__main__ import END, Listener
    from heedful.services.speech_in.config import SpeechInConfig

    class NeverCalled:
        name = "none"

        def transcribe(self, audio):  # noqa: ANN001, ANN201
            raise AssertionError("the robot's own voice was sent to the recogniser")

    bus = Bus(open_peer(), "speech_in", "marty-1")
    listener = Listener(SpeechInConfig(), NeverCalled(), bus)
    listener.on_speech_state(
        Received("", "marty-1", m.SpeechState(say_id="s1", state="started", priority="question", requested_at=0, t=0), 0)
    )
    audio = speak(piper, "What is seven times eight?")
    listener.listen(iter([audio[i:i + 480] for i in range(0, len(audio), 480)]), __import__("threading").Event())
    assert listener.work.get(0.1) is END, "an utterance was queued while the robot was talking"


# speech-out --------------------------------------------------------------------

def say(bus_pub, text: str, priority: str = "engagement") -> m.SayRequest:
    request = m.SayRequest(id=f"say-{time.monotonic_ns()}", text=text, priority=priority, t=time.time())  # type: ignore[arg-type]
    bus_pub.put(request)
    return request


def test_speech_out_plays_by_priority_and_a_stop_cuts_it_within_100_ms(tmp_path, router, open_peer, spawn) -> None:
    out = spawn("speech-out", "--connect", router, "--robot-id", "marty-1", "--wav-dir", str(tmp_path / "voice"))
    out.wait_stderr("speaking with", timeout=60)
    bus = Bus(open_peer(), "engagement", "marty-1")
    states: Inbox[Received] = Inbox()
    bus.subscribe(topics.SPEECH_STATE, states.put)
    engagement, quiz, stop = bus.publisher(topics.ENGAGEMENT_SAY), bus.publisher(topics.QUIZ_SAY), bus.publisher(topics.STOP_SPEECH)

    for publisher in (engagement, quiz, stop):
        assert publisher.wait_for_subscribers(20), f"speech-out never subscribed to {publisher.key}"

    long = "Let's count together slowly. One, two, three, four, five, six, seven, eight, nine, ten. Now let's count back down again."
    request = say(quiz, long, "question")
    begun = states.get(10)
    assert begun is not None and begun.msg.say_id == request.id and begun.msg.state == "started"
    assert begun.msg.first_audio_sec is not None and begun.msg.first_audio_sec < 2.0
    # While the long question plays, queue feedback, then a question, then an engagement response.
    queued = [say(quiz, "Well done, that is right.", "feedback"), say(quiz, "What is two plus two?", "question"),
              say(engagement, "I see your hand is up, what would you like to ask?", "engagement")]
    received_says = 1 + len(queued)
    wait_for(lambda: service_counters(bus.session, "marty-1", "speech_out").get("received.say", 0) >= received_says,
             timeout=10, what="speech-out to queue the three requests")
    stopped_at = time.time()
    stop.put(m.StopSpeech(reason="hand_raised", t=stopped_at))
    order, interrupted = [], None
    while len(order) < 3:
        item = states.get(30)
        assert item is not None, out.stderr[-10:]
        state = item.msg
        if state.say_id == request.id and state.state in ("interrupted", "finished"):
            interrupted = state
        elif state.state == "finished":
            order.append(state.say_id)
    assert interrupted is not None and interrupted.state == "interrupted"
    assert interrupted.ended_at - stopped_at <= 0.1, f"stopped {interrupted.ended_at - stopped_at:.3f} s after the stop"
    assert order == [queued[2].id, queued[1].id, queued[0].id]
    assert (tmp_path / "voice" / f"{queued[2].id}.wav").exists()
    assert out.stop() == 0


# Vosk --------------------------------------------------------------------------

def test_vosk_adapter_runs_on_a_real_model_and_real_speech(tmp_path, router, open_peer, spawn) -> None:
    need_tool("espeak-ng")
    wav = tmp_path / "ko.wav"
    subprocess.run(["espeak-ng", "-v", "ko", "-s", "130", "-w", str(wav), "안녕하세요. 저는 로봇입니다."], check=True)
    text, confidence = VoskRecognizer("vosk-model-small-ko-0.22").transcribe(read_wav(wav))
    assert text.strip() and 0 < confidence <= 1, (text, confidence)
    # And the same through the speech-in process, as the Pi runs it.
    bus = Bus(open_peer(), "quiz", "marty-1")
    heard: Inbox[Received] = Inbox()
    bus.subscribe(topics.TRANSCRIPT, heard.put)
    listener = spawn("speech-in", "--connect", router, "--robot-id", "marty-1", "--wav", str(wav),
                     "--engine", "vosk", "--vosk-model", "vosk-model-small-ko-0.22")
    assert listener.proc.wait(timeout=60) == 0, listener.stderr[-15:]
    item = heard.get(5)
    assert item is not None and item.msg.engine == "vosk" and item.msg.text.strip()


# patient listening ---------------------------------------------------------------

def pause_between(piper: PiperSynth, first: str, second: str, pause: float) -> np.ndarray:
    """Piper saying ``first``, a pause of ``pause`` seconds, then ``second``, as a child who stops to think."""
    def voice(text: str) -> np.ndarray:
        return to_16k(np.concatenate(list(piper.chunks(text))), piper.sample_rate)

    silence = np.zeros(SAMPLE_RATE // 2, np.float32)
    gap = np.zeros(int(pause * SAMPLE_RATE), np.float32)
    return np.concatenate([silence, voice(first), gap, voice(second), silence, silence, silence, silence])


def utterances(audio: np.ndarray, end_silence_sec: float) -> int:
    vad = Segmenter(EnergyDetector(), end_silence_sec=end_silence_sec)
    found = []
    for i in range(0, len(audio), 480):
        found += vad.feed(audio[i:i + 480])
    return len(found + vad.flush())


@pytest.mark.parametrize("pause", [0.5, 0.75, 1.0])
def test_the_default_end_of_utterance_waits_out_a_child_s_pause(piper, pause: float) -> None:
    from heedful.services.speech_in.config import SpeechInConfig

    audio = pause_between(piper, "Is it more than", "ten?", pause)
    assert utterances(audio, SpeechInConfig().end_silence_sec) == 1, f"a {pause} s pause cut the question in two"
    assert utterances(audio, 0.5) == 2, "the pause is not long enough to cut at the old setting: the test proves nothing"


def test_two_utterances_with_a_long_gap_stay_two(piper) -> None:
    from heedful.services.speech_in.config import SpeechInConfig

    assert utterances(pause_between(piper, "Twelve.", "Is it more than ten?", 2.5), SpeechInConfig().end_silence_sec) == 2


@pytest.mark.slow
def test_whisper_on_its_short_window_hears_a_child_s_words_and_not_noise(piper: PiperSynth, whisper: WhisperRecognizer) -> None:
    for said, heard in (("Twelve.", "12"), ("Is it more than ten?", "more than 10"), ("Can I have a hint?", "hint")):
        text, confidence = whisper.transcribe(speak(piper, said))
        assert heard in text and confidence > 0.4, (said, text, confidence)
    rng = np.random.default_rng(0)
    for level in (0.003, 0.01, 0.03):
        assert whisper.transcribe(rng.normal(0, level, 2 * SAMPLE_RATE).astype(np.float32)) == ("", 0.0), level
    # Longer than the short window: the library's own 30 s path.
    long = np.concatenate([speak(piper, "Is it more than ten?"), np.zeros(10 * SAMPLE_RATE, np.float32)])
    assert "more than 10" in whisper.transcribe(long)[0]


#: Run in a fresh process, whose OpenBLAS reads OPENBLAS_NUM_THREADS when numpy loads: Whisper base and tiny.en, with
#: no prompt and with speech-in's, on 2 s of faint noise at several levels and seeds; prints what each wrote.
_NOISE_DECODES = """
import json, sys
import numpy as np
from heedful.services.speech_in.config import SpeechInConfig
from heedful.services.speech_in.recognizers import WhisperRecognizer
written = []
for model in ("faster-whisper-base", "faster-whisper-tiny.en"):
    for prompt in ("", SpeechInConfig().whisper_prompt):
        whisper = WhisperRecognizer(model, "en", prompt)
        for seed in range(10, 14):  # not the seeds the rule was measured on (0-5)
            rng = np.random.default_rng(seed)
            for level in (0.003, 0.006, 0.01, 0.02, 0.03):
                text, _ = whisper.transcribe(rng.normal(0, level, 32000).astype(np.float32))
                if text:
                    written.append([model, bool(prompt), seed, level, text])
print(json.dumps(written))
"""


@pytest.mark.slow
@pytest.mark.parametrize("threads", ["1", "2"])
def test_whisper_writes_nothing_for_faint_noise_on_one_blas_thread_or_two(threads: str) -> None:
    """Faint noise is nothing said, whichever way the BLAS threads round: on one thread Whisper base wrote "I'm going
    to put the" for 2 s of it (no-speech 0.52, decode -2.5, just inside faster-whisper's rule), and with speech-in's
    prompt "I'm not sure if I can make it." (-1.9), which the quiz reads as not knowing."""
    env = {**os.environ, "OPENBLAS_NUM_THREADS": threads}
    done = subprocess.run([sys.executable, "-c", _NOISE_DECODES], env=env, capture_output=True, text=True, timeout=600, check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads(done.stdout.strip().splitlines()[-1]) == []
