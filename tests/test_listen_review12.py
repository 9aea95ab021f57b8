"""A question ending on its preposition (``services/speech_in/turns.py``, ``_STRANDED``, issue 28) on a second reading:
"What's the sign with two lines for?" is whole, but "What is a quarter of?" and "What's half of?" wait for the number
the child is still thinking of. The merged tree closed them after the pause and cut the number off into an utterance of
its own; 4877747 heard them out. Scripted voice, as in ``test_listen_turns.py``."""

from __future__ import annotations

import numpy as np
import pytest

from heedful.services.speech_in.turns import Segmenter, SmartTurnAndWords, unfinished

from .test_listen_turns import Loudness, Writes, burst, quiet, run


@pytest.mark.parametrize("said", ["what is a quarter of?", "what's half of?", "what is a third of?", "what is ten lots of?",
                                  "what do you get if you take six away from?", "what is the answer to?",
                                  "what do i times it with?"])
def test_a_question_waiting_for_its_number_is_unfinished(said: str) -> None:
    assert unfinished(said), said


@pytest.mark.parametrize("said", ["what's the sign with two little lines for?", "which one do i take away from?",
                                  "what is it made of?"])
def test_a_question_whose_preposition_belongs_to_its_question_word_is_whole(said: str) -> None:
    assert not unfinished(said), said


@pytest.mark.parametrize("words", ["What's a quarter of?", "What is half of?"])
def test_the_number_after_a_thinking_pause_is_heard_with_its_question(words: str) -> None:
    audio = np.concatenate([quiet(1.0), burst(20), quiet(1.5), burst(12), quiet(3.5)])
    heard = run(Segmenter(Loudness(), end_of_turn=SmartTurnAndWords(None, Writes(words)), max_pause_sec=3.0), audio)
    assert len(heard) == 1, [(u.start, u.end, u.why) for u in heard]


@pytest.mark.parametrize(("said", "value"), [
    ("It's point two five, not point five.", 0.25), ("Point seven five, not point five.", 0.75),
    ("I think it's zero point five, not point seven five.", 0.5), ("Um, not point seven five.", 0.75),
])
def test_a_decimal_ruled_out_with_not_is_not_the_answer(said: str, value: float) -> None:
    """Whisper's "not" for "nought" (``recognizers._NOT_POINT``) only after a filler: the merged tree read every "not
    point five" as 0.5, so "It's point two five, not point five." was graded 0.5 (4877747: 0.25)."""
    from heedful.quiz.intent import Intent, classify
    from heedful.services.speech_in.recognizers import normalise

    assert classify(normalise(said)) == Intent("answer", value), normalise(said)


def test_not_before_a_decimal_with_no_filler_is_left_as_said() -> None:
    from heedful.services.speech_in.recognizers import normalise

    assert normalise("It's not point five.") == "It's not point five."
