"""Whisper told the quiz's own words before each utterance (speech-in's ``whisper_prompt``, issue 28, round 10).

tiny.en on Piper's steady voice (the same sound every run), with speech-in's configured prompt: numbers it
confuses and requests the quiz knows are written as the quiz's words. The measured figures (babble, many
voices) are ``./run bench listening``'s.
"""

from __future__ import annotations

import numpy as np
import pytest

from heedful.quiz.intent import Intent, classify
from heedful.services.speech_in.config import SpeechInConfig
from heedful.services.speech_in.recognizers import WhisperRecognizer, normalise
from heedful.services.speech_in.sources import to_16k
from heedful.services.speech_in.vad import SAMPLE_RATE
from heedful.services.speech_out.synth import PiperSynth

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def piper() -> PiperSynth:
    return PiperSynth("en_US-joe-medium", steady=True)


@pytest.fixture(scope="module")
def tiny() -> WhisperRecognizer:
    return WhisperRecognizer("faster-whisper-tiny.en", "en", SpeechInConfig().whisper_prompt)


def voice(piper: PiperSynth, text: str) -> np.ndarray:
    """``text`` in Piper's voice at 16 kHz, at the listening bench's speech level."""
    audio = to_16k(np.concatenate(list(piper.chunks(text))), piper.sample_rate)
    return (audio * (0.08 / float(np.sqrt(np.mean(audio[np.abs(audio) > 0.01] ** 2))))).astype(np.float32)


def said(piper: PiperSynth, text: str) -> np.ndarray:
    """``text`` as the segmenter cuts it: a little quiet either side, at the bench's speech level."""
    return np.concatenate([np.zeros(int(0.3 * SAMPLE_RATE), np.float32), voice(piper, text), np.zeros(int(0.2 * SAMPLE_RATE), np.float32)])


@pytest.mark.parametrize(("text", "meant"), [("Eighteen.", Intent("answer", 18.0)), ("Eighty four.", Intent("answer", 84.0))])
def test_a_teen_or_a_ten_is_written_as_the_number(piper: PiperSynth, tiny: WhisperRecognizer, text: str, meant: Intent) -> None:
    """Told only a child thinking aloud came before, tiny.en wrote "taking..." and "Eddie IV.": no answer."""
    heard = normalise(tiny.transcribe(said(piper, text))[0])
    assert classify(heard) == meant, heard


def test_the_quiz_s_requests_and_numbers_still_come_with_the_child_s_um(piper: PiperSynth, tiny: WhisperRecognizer) -> None:
    """The list comes before the thinking-aloud part, so Whisper still writes on in a child's style (the words
    end-of-turn check needs the "um" and the "is" a child stops on): a request and an answer are read as meant."""
    for text, meant in (("Can I have a hint?", Intent("request", request="hint")), ("Um, twelve.", Intent("answer", 12.0)),
                        ("Can you say it again?", Intent("request", request="repeat"))):
        heard = normalise(tiny.transcribe(said(piper, text))[0])
        assert classify(heard) == meant, (text, heard)
