"""Round 11 of issue 28: a request broken off on its verb waits, a one-number answer in little voice is kept, and the
quiz's question can reach Whisper's prompt.

Piper's steady voice and tiny.en, both real, through the real segmenter and words check (Silero where the voice's
own pauses matter); the figures in babble are ``./run bench listening``'s.
"""

from __future__ import annotations

import threading
import time

import numpy as np
import pytest

from heedful.quiz.intent import Intent, classify
from heedful.services.speech_in.config import SpeechInConfig
from heedful.services.speech_in.recognizers import WhisperRecognizer
from heedful.services.speech_in.turns import Segmenter, SmartTurnAndWords, unfinished
from heedful.services.speech_in.vad import SAMPLE_RATE, SileroDetector
from heedful.services.speech_out.synth import PiperSynth
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus
from heedful.shared.models import model_path

from .test_listen_turns import Loudness, Writes, burst, quiet, run
from .test_speech_in_prompt import voice

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def piper() -> PiperSynth:
    return PiperSynth("en_US-joe-medium", steady=True)


@pytest.fixture(scope="module")
def tiny() -> WhisperRecognizer:
    return WhisperRecognizer("faster-whisper-tiny.en", "en", SpeechInConfig().whisper_prompt)


@pytest.mark.parametrize("said", ["can you say?", "could you speak?", "will you read?", "can you go?", "would you please give"])
def test_a_request_broken_off_on_its_verb_is_not_a_finished_turn(said: str) -> None:
    """What tiny.en writes at the pause of "Can you say... the numbers again?": the quiz reads a question, and the
    child's request was cut in two (four of five such requests at 10 dB babble, ``listening_tune11.txt``)."""
    assert unfinished(said)


def test_a_whole_request_still_ends_the_turn() -> None:
    assert not unfinished("can you say it again?") and not unfinished("could you speak a bit slower?")
    assert not unfinished("can you help me?") and not unfinished("can you go slower please?")


def test_a_request_said_over_a_pause_is_one_turn(piper: PiperSynth, tiny: WhisperRecognizer) -> None:
    """Piper says "Can you say," then, after 1.2 s, "the numbers again?": one utterance, read as asking again
    (cut at the pause before, "Can you say?" then "The numbers again.")."""
    audio = np.concatenate([quiet(1.0), voice(piper, "Can you say,"), quiet(1.2), voice(piper, "the numbers again?"), quiet(4.0)])
    segmenter = Segmenter(SileroDetector(model_path("silero_vad.onnx")), end_of_turn=SmartTurnAndWords(None, tiny))
    heard = run(segmenter, audio)
    assert len(heard) == 1, [(u.start, u.end, u.why, u.heard) for u in heard]
    assert classify(heard[0].heard[0]) == Intent("request", request="repeat"), heard[0].heard


def test_a_one_number_answer_in_little_voice_is_kept(piper: PiperSynth, tiny: WhisperRecognizer) -> None:
    """At 10 dB babble a child's "Thirty." had 3 windows (0.1 s) over the room's level, under ``min_speech_sec``, and
    was dropped: the answer never reached the quiz. Here the voice is Piper's "Thirty." and the bar for enough voice
    stands above it (as the room's level did); its words are one number, so it is kept."""
    said = voice(piper, "Thirty.")
    loud = Loudness()
    voiced = sum(loud.score(said[i:i + 512]) for i in range(0, len(said) - 511, 512)) * 512 / SAMPLE_RATE
    audio = np.concatenate([quiet(1.0), said, quiet(4.0)])
    heard = run(Segmenter(Loudness(), end_of_turn=SmartTurnAndWords(None, tiny), min_speech_sec=voiced + 0.1), audio)
    assert len(heard) == 1 and heard[0].why == "finished", [(u.start, u.end, u.why, u.heard) for u in heard]
    assert classify(heard[0].heard[0]) == Intent("answer", 30.0), heard[0].heard


@pytest.mark.parametrize("written", ["And, I like it all.", "Yeah.", "Uh, what's the five and six?", ""])
def test_little_voice_written_as_anything_but_one_number_is_still_dropped(written: str) -> None:
    """A cough, a door or the room's talk, 0.1 s over the room's level, written as words that are not one number."""
    audio = np.concatenate([quiet(1.0), burst(3), quiet(4.0)])
    assert run(Segmenter(Loudness(), end_of_turn=SmartTurnAndWords(None, Writes(written)), min_speech_sec=0.15), audio) == []


def test_the_quiz_s_question_reaches_whisper_s_prompt_when_asked_for(open_peer, tiny: WhisperRecognizer) -> None:
    """speech-in hears ``quiz/question`` on the bus; with ``question_prompt`` the question's words go before the
    fixed prompt in Whisper's previous-text slot (off by default: it did not change intent, ``SpeechInConfig``)."""
    from heedful.services.speech_in.__main__ import Listener

    quiz = Bus(open_peer(), "quiz", "marty-1")
    ears = Bus(open_peer(), "speech_in", "marty-1")
    fixed = SpeechInConfig().whisper_prompt
    for on in (False, True):
        tiny.hear_question("")
        listener = Listener(SpeechInConfig(question_prompt=on), tiny, ears, segmenter=Segmenter(Loudness()))
        ears.subscribe(topics.QUESTION, listener.on_question)
        question = quiz.publisher(topics.QUESTION)
        asked = m.QuestionAsked(session_id="s-0001", question_id="mul-1-01", number=1, text="What is 7 times 8?",
                                topic="multiplication", level=1, t=time.time())
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and tiny._initial == fixed and on:  # noqa: SLF001 - the prompt Whisper is given
            question.put(asked)
            threading.Event().wait(0.2)
        if not on:
            question.put(asked)
            threading.Event().wait(1.0)
            assert tiny._initial == fixed  # noqa: SLF001
        else:
            assert tiny._initial == f"What is 7 times 8? {fixed}"  # noqa: SLF001
    tiny.hear_question("")
