"""Listening with real models on real Piper speech: Silero VAD, Smart Turn, the words, and ``heedful listen``.

Each test runs in seconds: short utterances, the real ONNX models, tiny.en.
The measured figures (noise, SNR, many voices) are ``./run bench listening``'s.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import wave
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from heedful.quiz.intent import Intent, classify
from heedful.services.speech_in.config import SpeechInConfig
from heedful.services.speech_in.recognizers import WhisperRecognizer, normalise
from heedful.services.speech_in.sources import to_16k
from heedful.services.speech_in.turns import (
    GOES_ON,
    UNFINISHED,
    Segmenter,
    SmartTurn,
    SmartTurnAndWords,
    counting_on,
    segmenter_for,
    unfinished,
)
from heedful.services.speech_in.vad import SAMPLE_RATE, WINDOW, WINDOW_SEC, EnergyDetector, RoomLevel, SileroDetector
from heedful.services.speech_out.synth import PiperSynth
from heedful.services.tools.models.catalogue import for_profile
from heedful.shared.config import load_section
from heedful.shared.errors import ConfigError
from heedful.shared.models import model_path

from .conftest import REPO

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def piper() -> PiperSynth:
    return PiperSynth("en_US-joe-medium", steady=True)  # the same sound every run: a recogniser's slip is not luck


@pytest.fixture(scope="module")
def smart() -> SmartTurn:
    return SmartTurn(model_path("smart-turn-v3.2-cpu.onnx"))


@pytest.fixture(scope="module")
def tiny() -> WhisperRecognizer:
    return WhisperRecognizer("faster-whisper-tiny.en", "en")


def voice(piper: PiperSynth, text: str) -> np.ndarray:
    return to_16k(np.concatenate(list(piper.chunks(text))), piper.sample_rate)


def quiet(seconds: float) -> np.ndarray:
    return np.zeros(int(seconds * SAMPLE_RATE), np.float32)


def fan(seconds: float, level: float, seed: int = 0) -> np.ndarray:
    """A fan's hum and rumble at ``level`` RMS."""
    rng = np.random.default_rng(seed)
    t = np.arange(int(seconds * SAMPLE_RATE)) / SAMPLE_RATE
    rumble = np.convolve(rng.normal(0, 1, len(t)), np.ones(40) / 40, "same")
    out = np.sin(2 * np.pi * 100 * t) + 0.5 * np.sin(2 * np.pi * 200 * t) + rumble / rumble.std()
    return (out * level / out.std()).astype(np.float32)


def run(segmenter: Segmenter, audio: np.ndarray) -> list:
    """Feed ``audio`` in speech-in's 30 ms blocks."""
    return [u for i in range(0, len(audio), 480) for u in segmenter.feed(audio[i:i + 480])] + segmenter.flush()


def silero() -> SileroDetector:
    return SileroDetector(model_path("silero_vad.onnx"))


def test_silero_hears_speech_and_not_a_fan(piper: PiperSynth) -> None:
    detector = silero()
    speech = voice(piper, "Fifty six.")
    scores = [detector.probability(speech[i:i + WINDOW]) for i in range(0, len(speech) - WINDOW, WINDOW)]
    assert max(scores) > 0.9, scores
    detector.reset()
    noise = fan(3.0, 0.05)
    scores = [detector.probability(noise[i:i + WINDOW]) for i in range(0, len(noise) - WINDOW, WINDOW)]
    assert max(scores) < 0.5, max(scores)


def test_a_loud_fan_opens_the_energy_detector_but_not_silero(piper: PiperSynth) -> None:
    """The room's noise does not open an utterance; the same fan fools loudness alone."""
    noise = fan(6.0, 0.05)
    assert run(Segmenter(silero()), noise) == []
    assert run(Segmenter(EnergyDetector()), np.concatenate([quiet(1.0), noise])) != [], "the fan is not loud enough to prove anything"
    speech = np.concatenate([quiet(1.0), voice(piper, "Fifty six."), quiet(1.0)])
    heard = run(Segmenter(silero()), speech + fan(len(speech) / SAMPLE_RATE, 0.01))
    assert len(heard) == 1 and 0.9 <= heard[0].start <= 1.2, heard


def babble(piper: PiperSynth, level: float) -> np.ndarray:
    """Five other children talking at once (Piper at five pitches) and a fan, at ``level`` RMS, as the bench's room.

    Each talker says its line and the next one's, so the five are never the same sound repeated. ``piper`` is
    the steady voice: the babble is the same on every run (with Piper's sampled noise, Silero called 7 to 77
    of its 83 windows speech from one run to the next).
    """
    lines = ["Can you pass me the red pencil please?", "We have football after lunch today.", "My turn, my turn, give it back.",
             "What page are we supposed to be on?", "Let's build a tower with the blocks."]
    talkers = []
    for n, line in enumerate(lines):
        raw = np.concatenate([*piper.chunks(line), *piper.chunks(lines[(n + 1) % len(lines)])])
        talkers.append(to_16k(raw, int(piper.sample_rate * (1.0 + 0.1 * n) / 100) * 100))
    length = min(len(t) for t in talkers)
    talk = sum(np.roll(t[:length], 4000 * n) for n, t in enumerate(talkers))
    room = np.sqrt(0.6) * talk / talk.std() + np.sqrt(0.4) * fan(length / SAMPLE_RATE, 1.0)
    return (room * level / room.std()).astype(np.float32)


def test_the_next_table_s_talk_does_not_open_an_utterance(piper: PiperSynth) -> None:
    room = babble(piper, 0.02)
    assert run(Segmenter(silero()), room) == []
    # Silero's own scores call the babble speech: the level gate is what keeps it out.
    model = silero()
    scores = [model.probability(room[i:i + WINDOW]) for i in range(0, len(room) - WINDOW, WINDOW)]
    speech = sum(p > model.threshold for p in scores)
    assert speech >= len(scores) // 2, f"Silero alone calls {speech} of {len(scores)} windows speech: the test proves nothing"
    # The child close to the microphone, 10 dB above the room, is heard over it.
    child = np.concatenate([quiet(1.5), voice(piper, "Fifty six."), quiet(1.0)])
    child = np.pad(child * (0.02 * np.sqrt(10) / np.sqrt(np.mean(child[child != 0] ** 2))), (0, max(0, len(room) - len(child))))
    heard = run(Segmenter(silero()), child[: len(room)] + room[: len(child)])
    assert len(heard) == 1 and 1.4 <= heard[0].start <= 1.8, [(u.start, u.end) for u in heard]


def test_a_child_is_heard_over_a_steady_fan_at_5_db(piper: PiperSynth) -> None:
    """A fan's level hardly moves, so a child a little louder than it is heard; a fixed bar over the room missed them."""
    level = 0.02
    said = ["Fifty six.", "Can I have a hint?", "It's forty two."]
    parts = [quiet(2.0)]
    for text in said:
        speech = voice(piper, text)
        parts += [speech * (level * 10 ** (5 / 20) / float(np.sqrt(np.mean(speech[np.abs(speech) > 0.01] ** 2)))), quiet(2.0)]
    child = np.concatenate(parts)
    heard = run(Segmenter(silero()), child + fan(len(child) / SAMPLE_RATE, level, seed=1))
    assert len(heard) == len(said), [(round(u.start, 2), round(u.end, 2)) for u in heard]
    # The fan alone, as loud, still opens nothing.
    assert run(Segmenter(silero()), fan(8.0, level, seed=2)) == []


def test_the_room_s_loud_moments_follow_how_uneven_it_is() -> None:
    """A steady room's loud moments are close to its floor; talk that rises and falls reaches far above it, to a bound."""
    rng = np.random.default_rng(0)
    steady, uneven = RoomLevel(), RoomLevel()
    for _ in range(200):
        steady.update(0.01 * rng.uniform(0.95, 1.05))
        uneven.update(0.01 * float(np.exp(rng.normal(0, 0.5))))
    assert steady.loud < 1.2 * steady.level, (steady.loud, steady.level)
    # Log-normal levels with sigma 0.5: the 99th percentile is exp(0.5 * (2.33 + 0.84)) = 4.9 times the 20th.
    assert 3.5 * uneven.level < uneven.loud < 7 * uneven.level, (uneven.loud, uneven.level)
    # Silero's bars stand on the loud moments, but never higher than the fixed bars that kept a classroom out.
    detector = silero()
    detector.room = uneven
    assert detector.bars()[1] < detector.bars()[0] < 2.6 * uneven.level < uneven.loud, "the uneven room's bar was not capped"
    detector.room = steady
    assert detector.bars()[0] < 1.5 * steady.level, "a steady room's bar is not lower than the fixed 2.5 times it"


def test_smart_turn_closes_a_finished_answer_within_a_third_of_a_second(piper: PiperSynth, smart: SmartTurn) -> None:
    audio = np.concatenate([quiet(1.0), voice(piper, "Fifty six."), quiet(3.0)])
    (heard,) = run(Segmenter(silero(), end_of_turn=smart), audio)
    assert heard.why == "finished"
    assert heard.closed - heard.end <= 0.3 + WINDOW_SEC, heard  # 0.3 s of quiet, to the next 32 ms window
    (by_silence,) = run(Segmenter(silero()), audio)
    assert by_silence.closed - by_silence.end >= 1.2, "without the model the same answer waits out 1.3 s"


def test_the_words_keep_a_child_who_stops_mid_question_in_one_utterance(piper: PiperSynth, smart: SmartTurn,
                                                                         tiny: WhisperRecognizer) -> None:
    audio = np.concatenate([quiet(1.0), voice(piper, "Is it more than,"), quiet(1.5), voice(piper, "ten?"), quiet(3.5)])
    heard = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(smart, tiny)), audio)
    assert len(heard) == 1, [(u.start, u.end, u.heard) for u in heard]
    assert re.search(r"\b(10|ten)\b", (heard[0].heard or tiny.transcribe(heard[0].audio))[0].lower()), heard[0]
    # The energy detector's fixed 1.3 s cuts the same question in two.
    assert len(run(Segmenter(EnergyDetector()), audio)) == 2


def test_still_thinking_is_waited_for_up_to_the_bound(piper: PiperSynth, smart: SmartTurn, tiny: WhisperRecognizer) -> None:
    thinking = np.concatenate([quiet(1.0), voice(piper, "Um, let me think."), quiet(2.0), voice(piper, "Eight."), quiet(3.5)])
    heard = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(smart, tiny)), thinking)
    assert len(heard) == 1, [(u.why, u.heard) for u in heard]
    # Closed by the model (its transcript kept) or, if it heard "Eight." as unfinished, by the 3 s bound.
    assert classify((heard[0].heard or tiny.transcribe(heard[0].audio))[0]) == Intent("answer", 8.0), heard[0]
    # Nothing more comes: the utterance is closed by the bound, not held for ever.
    stopped = np.concatenate([quiet(1.0), voice(piper, "It's, um,"), quiet(5.0)])
    segmenter = Segmenter(silero(), end_of_turn=SmartTurnAndWords(smart, tiny), max_pause_sec=3.0)
    (heard,) = run(segmenter, stopped)
    # By the bound, or after ``again_after_sec`` where Whisper wrote words the quiz reads as nothing
    # ("It's done."): never at the first short pause.
    assert segmenter.end_of_turn.again_after_sec - 0.05 <= heard.closed - heard.end <= 3.1, heard


def test_unfinished_words_are_read_from_the_end() -> None:
    # Whisper marks a voice trailing off with a comma or dots; "no" starts a correction.
    for said in ("Is it more than?", "It's, um.", "Seven times", "Let me think.", "I think it's", "50,", "I think it's...",
                 "Twelve, no.", "Seven, actually"):
        assert UNFINISHED.search(said.lower()), said
    for said in ("56.", "Is it more than 10?", "Can I have a hint?", "I don't know.", "It's 42.", "No idea."):
        assert not UNFINISHED.search(said.lower()), said
    # A number that can go on ("fifty... six") is heard out longer; one that cannot is not.
    for said in ("Fifty.", "It's 40", "A hundred", "300."):
        assert GOES_ON.search(said.lower()), said
    for said in ("56.", "Twelve.", "It's 15", "Nineteen."):
        assert not GOES_ON.search(said.lower()), said


def test_a_sentence_broken_off_before_its_verb_or_object_is_unfinished() -> None:
    """A thinking child stops after a subject, a helper or a verb that needs what follows; Whisper still writes a full stop."""
    for said in ("Can we?", "I want.", "Tell me.", "What does?", "How do I?", "It might be...", "I think that.", "Does it?",
                 "Could you?", "We really need", "Show me", "Could I get?"):
        assert unfinished(said.lower()), said
    for said in ("Can you help me?", "It could be twelve.", "What do I do?", "Thank you.", "I need a hint.", "Why is it?",
                 "Tell me again.", "Is it odd?", "I get it.", "Can I get a drink?"):
        assert not UNFINISHED.search(said.lower()), said
    # Counting aloud is working the answer out; a correction or a sum is not counting.
    for said in ("10. 11.", "Let me count. 7, 8,", "twenty one, twenty two",
                 # no marks: each number the longest, as the quiz reads the run
                 "twenty one twenty two", "forty nine fifty"):
        assert counting_on(said), said
    for said in ("12, no, 13.", "Seven times eight is 56.", "10, 12.", "1.5, 2.5", "Eleven.", "twenty one twenty three",
                 "fifty six"):
        assert not counting_on(said), said


def test_a_child_who_stops_after_i_need_or_counting_is_waited_for(piper: PiperSynth, tiny: WhisperRecognizer) -> None:
    """tiny.en writes "I need." and "10. 11." at the pause: read as a whole sentence, each was closed there.

    A finished request after them still closes after 0.3 s of quiet.
    """
    for first, then in (("I need,", "a hint."), ("Ten, eleven,", "twelve.")):
        audio = np.concatenate([quiet(1.0), voice(piper, first), quiet(1.5), voice(piper, then), quiet(3.5)])
        heard = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, tiny)), audio)
        assert len(heard) == 1, [(u.end, u.why, u.heard) for u in heard]
    (heard,) = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, tiny)),
                   np.concatenate([quiet(1.0), voice(piper, "I need a hint."), quiet(2.0)]))
    assert heard.why == "finished" and heard.closed - heard.end <= 0.3 + WINDOW_SEC, (heard.closed - heard.end, heard.heard)


def test_a_sum_a_hedge_or_a_helper_with_nothing_after_it_is_unfinished() -> None:
    """The pauses a thinking child makes where the words so far read as a sentence to the old rules."""
    for said in ("Four times six.", "Well, plus five.", "12 plus 5", "I think maybe.", "Two point.", "Hang on.", "Let me see.",
                 "I really don't.", "I'm still thinking.", "300 in.", "So, if you take them away...", "",
                 # A question's opening after a filler, or said again: tiny.en wrote "Hmm, is it, one hundred" as "M is it?"
                 "M is it?", "Hmm, is it", "Is it, is it", "So, can it"):
        assert unfinished(said.lower()), said
    for said in ("What is four times six?", "Six times seven is forty two.", "I forgot what the question was.",
                 "I don't know what it is.", "Three hundred and forty.", "2.5", "Fifty six.", "I don't know.", "Can I have a hint?",
                 "I like it.", "Hmm, is it odd?", "Um, is it twelve?"):
        assert not unfinished(said.lower()), said


def test_a_part_of_a_number_a_sum_over_a_pause_or_counting_announced_is_unfinished() -> None:
    """tiny.en at a thinking pause: "Half of six." ("half of sixty... is thirty"), "Seven times, eight." and "Let me
    count, I'm ten." were closed as finished answers; "Can you give me?" as a finished question."""
    for said in ("Half of six.", "Three quarters of 40", "Seven times, eight.", "Let me count, I'm ten.", "Let me count. 10, 11.",
                 "Can you give me?"):
        assert unfinished(said.lower()), said
    for said in ("What is half of six?", "Half of six is three.", "Let me count the blocks. Is it twelve?", "Can you show me?",
                 "Give me a clue."):
        assert not unfinished(said.lower()), said
    # A part that may go on to what it is a part of ("three quarters... of forty") is heard out longer.
    for said in ("Three quarters.", "A half", "3 quarters."):
        assert GOES_ON.search(said.lower()), said


def test_whisper_s_split_numbers_are_joined_and_its_loops_written_once() -> None:
    """tiny.en writes "thirty three" as "30 3" (the quiz read 3) and loops on a short utterance."""
    assert classify(normalise("300 and 40.")) == Intent("answer", 340.0)
    assert classify(normalise("30 3")) == Intent("answer", 33.0)
    assert normalise("Is it? Is it? Is it? Is it") == "Is it?"
    assert normalise("Can we have a break? Can we have a break?") == "Can we have a break?"
    assert normalise("49 49 49") == "49"
    # A child's own repeats and corrections, and decimals, stay as written.
    for kept in ("Fifty, fifty six.", "Two, two.", "Is it 2.5? Yes.", "30, 3", "It's 20.5", "Ten, eleven, twelve."):
        assert normalise(kept) == kept, kept


@pytest.fixture(scope="module")
def child_tiny() -> WhisperRecognizer:
    """tiny.en told, as speech-in tells it, that a child thinking aloud came before."""
    return WhisperRecognizer("faster-whisper-tiny.en", "en", SpeechInConfig().whisper_prompt)


def test_told_a_child_came_before_whisper_keeps_the_word_a_child_stops_on(piper: PiperSynth, child_tiny: WhisperRecognizer) -> None:
    """Left to itself tiny.en writes a child's "Nine, no wait..." as "9, no way.", a whole sentence: it was cut there.

    A finished answer still closes after 0.3 s of quiet, and its words are the quiz's.
    """
    for first, then in (("Nine, no wait", "ten."), ("Two point", "five.")):
        audio = np.concatenate([quiet(1.0), voice(piper, first), quiet(1.5), voice(piper, then), quiet(3.5)])
        heard = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, child_tiny)), audio)
        assert len(heard) == 1, [(u.end, u.why, u.heard) for u in heard]
    (heard,) = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, child_tiny)),
                   np.concatenate([quiet(1.0), voice(piper, "Twenty four."), quiet(2.0)]))
    assert heard.why == "finished" and heard.closed - heard.end <= 0.3 + WINDOW_SEC, (heard.closed - heard.end, heard.heard)
    assert heard.heard is not None and classify(heard.heard[0]) == Intent("answer", 24.0), heard.heard


def test_an_utterance_waited_for_to_the_bound_keeps_the_words_read_in_its_pause(piper: PiperSynth, tiny: WhisperRecognizer) -> None:
    """Written again from a longer tail at the bound, Whisper wrote other words than those the check had read."""
    audio = np.concatenate([quiet(1.0), voice(piper, "I think, maybe"), quiet(3.5)])
    segmenter = Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, tiny), max_pause_sec=3.0)
    (heard,) = run(segmenter, audio)
    assert heard.why == "silence" and heard.closed - heard.end >= 3.0 - 0.2, heard
    assert heard.heard is not None and unfinished(heard.heard[0].lower()), heard.heard


@pytest.fixture(scope="module")
def steady(piper: PiperSynth) -> Callable[[str], np.ndarray]:
    """Piper's joe without its sampled noise (the module's ``piper``): the same sound every run."""
    return lambda text: voice(piper, text)


def test_a_child_s_one_word_answers_are_not_dropped_as_noise(steady: Callable[[str], np.ndarray], tiny: WhisperRecognizer) -> None:
    """Whisper scores a lone word poorly: a no-speech rule stricter than faster-whisper's dropped "Nine!" and "Six."."""
    for said, value in (("Nine!", 9), ("Six.", 6), ("Three.", 3), ("Seven.", 7), ("Twelve.", 12)):
        text, _ = tiny.transcribe(np.concatenate([quiet(0.5), steady(said), quiet(0.2)]))  # as the segmenter cuts it
        assert classify(text) == Intent("answer", float(value)), (said, text)


def test_the_words_alone_close_a_finished_answer_at_once_and_hear_fifty_out(steady: Callable[[str], np.ndarray],
                                                                           tiny: WhisperRecognizer) -> None:
    answer = np.concatenate([quiet(1.0), steady("Fifty six."), quiet(2.0)])
    (heard,) = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, tiny)), answer)
    assert heard.why == "finished" and heard.closed - heard.end <= 0.3 + WINDOW_SEC, heard
    assert heard.heard is not None and classify(heard.heard[0]) == Intent("answer", 56.0), heard.heard  # the check's own words
    # "Fifty." is a whole answer to the words, but a number that can go on: the pause is heard out.
    thinking = np.concatenate([quiet(1.0), steady("Fifty."), quiet(0.7), steady("six."), quiet(2.0)])
    heard = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, tiny)), thinking)
    assert len(heard) == 1, [(u.why, u.heard) for u in heard]


def test_a_number_or_a_part_that_can_go_on_is_heard_out_over_a_two_second_pause(steady: Callable[[str], np.ndarray],
                                                                                tiny: WhisperRecognizer) -> None:
    """A child's thinking pause lasts up to 2 s (issue 28): heard out 1 s, "Three quarters... of forty" was cut in two."""
    config = SpeechInConfig()
    for first, then in (("Three quarters.", "of forty."), ("Fifty.", "six.")):
        audio = np.concatenate([quiet(1.0), steady(first), quiet(2.0), steady(then), quiet(3.5)])
        heard = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, tiny, config.again_after_sec)), audio)
        assert len(heard) == 1, [(u.why, u.heard) for u in heard]


def test_whisper_hears_the_words_either_side_of_a_long_pause(steady: Callable[[str], np.ndarray], tiny: WhisperRecognizer) -> None:
    """The pause inside an utterance is shortened before Whisper hears it (it stopped at "Let me think.")."""
    said = [steady("Let me think."), steady("It's eight.")]
    audio = np.concatenate([quiet(1.0), said[0], quiet(2.0), said[1], quiet(3.5)])
    (heard,) = run(Segmenter(silero(), end_of_turn=SmartTurnAndWords(None, tiny), max_pause_sec=3.0), audio)
    spoken = sum(len(part) for part in said) / SAMPLE_RATE
    assert len(heard.audio) / SAMPLE_RATE <= spoken + 1.2, "the 2 s pause reached the recogniser whole"
    assert classify((heard.heard or tiny.transcribe(heard.audio))[0]) == Intent("answer", 8.0), heard.heard


def test_speech_in_config_bounds_the_turn_settings() -> None:
    config = load_section({"speech_in": {"max_pause_sec": 3.0, "end_of_turn": "smart-turn+words"}}, "speech_in", SpeechInConfig)
    assert config.max_pause_sec == 3.0
    for bad in ({"max_pause_sec": 30}, {"pause_sec": 0}, {"end_of_turn": "guess"}, {"detector": "loud"}):
        with pytest.raises(ConfigError) as error:
            load_section({"speech_in": bad}, "speech_in", SpeechInConfig)
        assert f"speech_in.{next(iter(bad))}" in str(error.value), error.value


def test_the_segmenter_speech_in_builds_is_the_configured_one(tiny: WhisperRecognizer) -> None:
    built = segmenter_for(SpeechInConfig(end_of_turn="smart-turn+words"), tiny)
    assert isinstance(built.detector, SileroDetector) and isinstance(built.end_of_turn, SmartTurnAndWords)
    default = segmenter_for(SpeechInConfig(), tiny)  # the measured best: the words alone
    assert isinstance(default.detector, SileroDetector) and isinstance(default.end_of_turn, SmartTurnAndWords)
    assert default.end_of_turn.smart_turn is None and default.pause_sec == 0.3
    plain = segmenter_for(SpeechInConfig(detector="energy", end_of_turn="silence"))
    assert isinstance(plain.detector, EnergyDetector) and plain.end_of_turn is None


def test_the_pi_fetches_its_listening_models() -> None:
    edge = {model.name for model in for_profile("edge")}
    assert {"faster-whisper-tiny.en", "silero_vad.onnx", "smart-turn-v3.2-cpu.onnx"} <= edge


def write_wav(path: Path, audio: np.ndarray, rate: int = SAMPLE_RATE, channels: int = 1) -> Path:
    samples = (np.clip(audio, -1, 1) * 32767).astype("<i2")
    with wave.open(str(path), "wb") as out:
        out.setnchannels(channels)
        out.setsampwidth(2)
        out.setframerate(rate)
        out.writeframes(np.repeat(samples, channels).tobytes())
    return path


def test_heedful_listen_prints_one_json_line_per_utterance(tmp_path: Path, piper: PiperSynth) -> None:
    first = write_wav(tmp_path / "two.wav", np.concatenate([quiet(1.0), voice(piper, "Fifty six."), quiet(2.0),
                                                            voice(piper, "Can I have a hint?"), quiet(1.0)]))
    # Piper's own 22.05 kHz, in stereo: resampled and mixed down.
    raw = np.concatenate([np.zeros(piper.sample_rate // 2, np.float32), *piper.chunks("Twelve."), np.zeros(piper.sample_rate, np.float32)])
    second = write_wav(tmp_path / "stereo.wav", raw, rate=piper.sample_rate, channels=2)
    command = [sys.executable, "-m", "heedful.services.cli", "listen", "--recognizer", "whisper-tiny.en", str(first), str(second)]
    out = subprocess.run(command,
                         capture_output=True, text=True, timeout=240, cwd=REPO)
    assert out.returncode == 0, out.stderr[-2000:]
    lines = [json.loads(line) for line in out.stdout.splitlines()]
    assert [set(line) for line in lines] == [{"file", "start", "end", "text"}] * 3, lines
    assert [line["file"] for line in lines] == [str(first), str(first), str(second)]
    # Told a child came before (speech-in's whisper_prompt), Whisper writes numbers as said: "Fifty-six.".
    assert classify(lines[0]["text"]) == Intent("answer", 56.0) and "hint" in lines[1]["text"].lower(), lines
    assert classify(lines[2]["text"]) == Intent("answer", 12.0), lines
    assert 0.9 <= lines[0]["start"] < lines[0]["end"] < lines[1]["start"] < lines[1]["end"], lines


def test_heedful_listen_names_a_bad_file(tmp_path: Path) -> None:
    bad = tmp_path / "not.wav"
    bad.write_text("not a wav")
    out = subprocess.run([sys.executable, "-m", "heedful.services.cli", "listen", "--recognizer", "whisper-tiny.en", str(bad)],
                         capture_output=True, text=True, timeout=120, cwd=REPO)
    assert out.returncode == 2 and "not.wav" in out.stderr, out.stderr[-2000:]


def test_a_question_word_s_question_ends_on_its_verb_and_an_instruction_is_whole() -> None:
    """ "What do I get?" was held as unfinished ("I get" alone is), and so were "Well, do it" and "Hmm... do that."
    (read as a question's opening); "ok is it" was not, its filler missing from the list."""
    for said in ("What do I get?", "How many sweets do I get?", "So what do we get", "What do you think?",
                 "Well, do it", "Hmm... do that.", "Do it."):
        assert not unfinished(said.lower()), said
    for said in ("Could I get?", "I get", "What does?", "How do I?", "What do I get,", "ok is it", "Okay, is it", "Hmm, is it",
                 "So, can it", "Does it?"):
        assert unfinished(said.lower()), said
