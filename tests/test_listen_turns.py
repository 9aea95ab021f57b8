"""The segmenter's turns on scripted voice (issue 28, round 10): a short first word before a thinking pause.

The detector here scores a window by its loudness alone, so the test says exactly which windows are voice;
the real models' figures are ``./run bench listening``'s.
"""

from __future__ import annotations

import numpy as np

from heedful.services.speech_in.turns import Segmenter, SmartTurnAndWords, too_many_words, unfinished
from heedful.services.speech_in.vad import SAMPLE_RATE, WINDOW, WINDOW_SEC


class Loudness:
    """Voice is a window louder than 0.01 RMS: the script's bursts, nothing else."""

    name = "loudness"

    def score(self, window: np.ndarray) -> float:
        return 1.0 if float(np.sqrt(np.mean(window ** 2))) > 0.01 else 0.0

    def reset(self) -> None:
        pass


class Finished:
    """An end of turn that hears every pause as the end."""

    name = "finished"
    reads_words = False
    heard = None
    ask_again_after = 0.0

    def prepare(self, words: np.ndarray, quiet: float) -> None:
        pass

    def forget(self) -> None:
        pass

    def finished(self, audio: np.ndarray, since: int = 0, words: np.ndarray | None = None, quiet: float = 0.0,
                 spoken: float = 0.0, voiced: float = 0.0) -> float:
        return 1.0


def burst(windows: int) -> np.ndarray:
    t = np.arange(windows * WINDOW) / SAMPLE_RATE
    return (0.1 * np.sin(2 * np.pi * 220 * t)).astype(np.float32)


def quiet(seconds: float) -> np.ndarray:
    return np.zeros(int(seconds * SAMPLE_RATE), np.float32)


def run(segmenter: Segmenter, audio: np.ndarray) -> list:
    return [u for i in range(0, len(audio), 480) for u in segmenter.feed(audio[i:i + 480])] + segmenter.flush()


def test_a_short_first_word_before_a_thinking_pause_is_kept_with_what_follows() -> None:
    """In babble the room's level hides most of a child's short first word ("Fifty... fifty six."): a stretch with
    less voice than ``min_speech_sec`` is waited for over a pause up to ``max_pause_sec`` (1.5 s here), as an
    unfinished turn is, not dropped after the silence rule's 1.3 s with the answer's start."""
    first = 2  # windows of 512, over four of the segmenter's: 0.128 s of voice, under min_speech_sec (0.15 s)
    audio = np.concatenate([quiet(1.0), burst(first), quiet(1.5), burst(20), quiet(3.5)])
    heard = run(Segmenter(Loudness(), end_of_turn=Finished(), min_speech_sec=0.15, max_pause_sec=3.0), audio)
    assert len(heard) == 1, [(u.start, u.end, u.why) for u in heard]
    assert abs(heard[0].start - 1.0) <= 2 * WINDOW_SEC, heard[0].start  # from the first word, not the second
    assert heard[0].why == "finished"


def test_a_short_noise_with_nothing_after_it_is_still_dropped() -> None:
    """A cough or a door (less voice than ``min_speech_sec``) with nothing after it within the bound is no utterance."""
    audio = np.concatenate([quiet(1.0), burst(3), quiet(4.0)])
    assert run(Segmenter(Loudness(), end_of_turn=Finished(), min_speech_sec=0.15, max_pause_sec=3.0), audio) == []


class Writes:
    """A recogniser that writes the same words whatever it hears, as Whisper writes the room's talk in a pause."""

    name = "writes"

    def __init__(self, text: str) -> None:
        self.text = text

    def transcribe(self, audio: np.ndarray) -> tuple[str, float]:
        return self.text, 0.5


def test_more_words_than_the_voice_can_hold_are_heard_out_as_unfinished() -> None:
    """0.13 s of a child's "um" in babble, written "And, I like it all.", is not a finished turn: the child's answer
    after the pause is read with it (it was closed on its own and the answer cut off)."""
    words = SmartTurnAndWords(None, Writes("And, I like it all."))
    audio = np.concatenate([quiet(1.0), burst(5), quiet(1.2), burst(25), quiet(3.5)])
    heard = run(Segmenter(Loudness(), end_of_turn=words, min_speech_sec=0.15, max_pause_sec=3.0), audio)
    assert len(heard) == 1, [(u.start, u.end, u.why) for u in heard]
    # The same words over a second of voice are a finished turn, closed after the pause.
    audio = np.concatenate([quiet(1.0), burst(32), quiet(1.2), burst(25), quiet(3.5)])
    heard = run(Segmenter(Loudness(), end_of_turn=SmartTurnAndWords(None, Writes("And, I like it all.")), max_pause_sec=3.0), audio)
    assert len(heard) == 2 and heard[0].why == "finished", [(u.start, u.end, u.why) for u in heard]


def test_a_child_s_short_answer_has_room_for_its_words() -> None:
    """A word or three in a fraction of a second is what a child says: "Nine." in 0.2 s, "I don't know." in 0.3 s."""
    assert not too_many_words("nine.", 0.2) and not too_many_words("i don't know.", 0.3)
    assert not too_many_words("can i have a hint?", 0.7) and not too_many_words("anything at all here", 0.0)
    assert too_many_words("and, i like it all.", 0.12) and too_many_words("so, my ten.", 0.15)


def test_words_the_quiz_cannot_read_from_much_voice_end_the_turn_at_the_pause() -> None:
    """A sentence tiny.en misheard in babble ("Let's remain here." for "What's a remainder?") from most of a second of
    the child's voice is what the child said: closed after the pause, not heard out to the bound (3 s), where waiting
    makes it no more readable and the quiz's patience holds it anyway (issue 28, round 12)."""
    audio = np.concatenate([quiet(1.0), burst(25), quiet(3.5)])
    (heard,) = run(Segmenter(Loudness(), end_of_turn=SmartTurnAndWords(None, Writes("Let's remain here.")), max_pause_sec=3.0), audio)
    assert heard.why == "finished" and heard.closed - heard.end <= 0.3 + 2 * WINDOW_SEC, (heard.why, heard.closed - heard.end)


def test_words_the_quiz_cannot_read_from_a_first_word_are_heard_out() -> None:
    """A child's "Um," (0.2 s of voice) written as the room's words ("Thank you.") before a 1.5 s thinking pause is the
    start of the turn: the answer after the pause is read with it."""
    audio = np.concatenate([quiet(1.0), burst(6), quiet(1.5), burst(25), quiet(3.5)])
    heard = run(Segmenter(Loudness(), end_of_turn=SmartTurnAndWords(None, Writes("Thank you.")), max_pause_sec=3.0), audio)
    assert len(heard) == 1, [(u.start, u.end, u.why) for u in heard]


def test_a_round_number_ending_a_sentence_is_not_waited_for() -> None:
    """ "My answer is eighty." and "Is it more than forty?" are whole: closed after the pause, not heard out 2.5 s as
    "Fifty." and "Three quarters." are, said alone over as much voice (the child may say "fifty... six")."""
    audio = np.concatenate([quiet(1.0), burst(30), quiet(3.5)])
    for whole in ("My answer is eighty.", "Is it more than forty?"):
        (heard,) = run(Segmenter(Loudness(), end_of_turn=SmartTurnAndWords(None, Writes(whole)), max_pause_sec=3.0), audio)
        assert heard.why == "finished" and heard.closed - heard.end <= 0.3 + 2 * WINDOW_SEC, (whole, heard.why, heard.closed - heard.end)
    for alone in ("Fifty.", "Um, three quarters."):
        (heard,) = run(Segmenter(Loudness(), end_of_turn=SmartTurnAndWords(None, Writes(alone)), max_pause_sec=3.0), audio)
        assert heard.closed - heard.end >= 2.5, (alone, heard.why, heard.closed - heard.end)


def test_a_question_ending_on_its_preposition_or_an_answer_with_a_hedge_after_it_is_whole() -> None:
    """English leaves a question's preposition at its end ("What's the sign with two lines for?") and puts a hedge
    after an answer ("Twenty seven, maybe."): written with a stop or a question mark, both end the turn. Broken off
    ("Is it more than?", "Twelve, I think...", "Maybe") they do not."""
    for whole in ("what's the sign with two little lines for?", "which one do i take away from?", "what is it made of?",
                  "mmm, twenty seven, maybe.", "twenty five, i think.", "fifteen, i'm pretty sure.", "sixty, probably."):
        assert not unfinished(whole), whole
    for broken in ("is it more than?", "what is ten divided by?", "twelve, i think...", "maybe", "i think", "it's, um, maybe",
                   "what is it for", "twenty seven, maybe,"):
        assert unfinished(broken), broken
