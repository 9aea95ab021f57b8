"""The quiz's patience (issue 28): words a child may still be finishing are held, and what follows is read with them.

A wrong answer, "I don't know" or words the quiz cannot read wait ``patience_sec`` after the child's last
word; speech-in's ``speech_in/voice`` says the child spoke again, and the next words join the held ones. A
right answer is graded at once. The last test runs it end to end: Piper's voice in a WAV, speech-in and
the quiz as processes on real Zenoh.
"""

from __future__ import annotations

import threading
import time
from pathlib import Path

import numpy as np
import pytest

from heedful.quiz import bank as banks
from heedful.quiz.engine import QuizEngine
from heedful.quiz.patience import Patience, Piece, joined
from heedful.services.quiz.flow import QuizConfig, QuizFlow
from heedful.services.speech_in.__main__ import Listener
from heedful.services.speech_in.config import SpeechInConfig
from heedful.services.speech_in.recognizers import WhisperRecognizer
from heedful.services.speech_out.synth import PiperSynth
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received

from .test_speech import speak, write_wav


def waiting_flow(**config: object) -> QuizFlow:
    """A quiz whose first question has been said: it waits for the answer (at t = 4)."""
    flow = QuizFlow(QuizEngine(banks.builtin(), seed=1), QuizConfig(questions=2, **config))  # type: ignore[arg-type]
    flow.start(0.0)
    flow.tick(4.0)
    assert flow.state == "waiting"
    return flow


def said(text: str, start: float, end: float) -> m.Transcript:
    return m.Transcript(text=text, confidence=0.9, start=start, end=end, engine="test", t=end + 0.3)


def results(out: list[m.Message]) -> list[m.AnswerResult]:
    return [x for x in out if isinstance(x, m.AnswerResult)]


def test_a_wrong_answer_the_child_goes_on_from_is_read_with_what_they_say_next() -> None:
    """ "Sixteen." then, after a pause, "No, seventeen.": one turn, 17 (it was graded 16, wrong, at once)."""
    flow = waiting_flow()
    right = int(flow.engine.expected())
    assert results(flow.handle(said(f"{right - 1}.", 5.0, 5.6), 6.0)) == []  # wrong: held
    assert flow.handle(m.VoiceActivity(state="started", start=7.4, t=7.5), 7.5) == []  # 1.8 s later, the child goes on
    assert results(flow.tick(9.0)) == []  # past the patience from the first piece: its words are awaited
    (result,) = results(flow.handle(said(f"No, {right}.", 7.4, 8.6), 9.2))
    assert result.correct and result.given == str(right)
    heard = [x for x in flow.handle(said("Twenty.", 12.0, 12.5), 12.8) if isinstance(x, m.AnswerHeard)]
    assert heard == [], "the feedback is being said: nothing is graded, nothing held over"


def test_a_right_answer_is_graded_at_once_and_a_wrong_one_after_the_child_s_patience() -> None:
    flow = waiting_flow()
    right = int(flow.engine.expected())
    (result,) = results(flow.handle(said(f"It's {right}.", 5.0, 5.6), 5.9))
    assert result.correct and result.t == 5.9
    flow = waiting_flow()
    assert results(flow.handle(said(f"{right + 3}.", 5.0, 5.6), 5.9)) == []
    assert results(flow.tick(5.6 + 2.4)) == []
    (result,) = results(flow.tick(5.6 + QuizConfig().patience_sec))
    assert not result.correct and result.given == str(right + 3)
    # "I don't know" waits too; with no patience, every piece is acted on as it comes, as before.
    flow = waiting_flow()
    assert [x for x in flow.handle(said("I don't know.", 5.0, 5.6), 5.9) if isinstance(x, m.AnswerHeard)] == []
    flow = waiting_flow(patience_sec=0.0)
    assert len(results(flow.handle(said(f"{right + 3}.", 5.0, 5.6), 5.9))) == 1


def test_speech_that_never_becomes_words_or_a_typed_answer_ends_the_wait() -> None:
    flow = waiting_flow()
    right = int(flow.engine.expected())
    flow.handle(said(f"{right + 1}.", 5.0, 5.6), 5.9)
    flow.handle(m.VoiceActivity(state="started", start=6.5, t=6.6), 6.6)
    assert results(flow.tick(8.5)) == []  # a cough opened an utterance: its words are awaited ...
    flow.handle(m.VoiceActivity(state="dropped", start=6.5, t=8.6), 8.6)
    (result,) = results(flow.tick(8.7))  # ... and there were none: the held answer is graded
    assert not result.correct
    flow = waiting_flow()
    flow.handle(said(f"{right + 1}.", 5.0, 5.6), 5.9)
    (result,) = results(flow.handle(m.TypedAnswer(text=str(right), t=6.0), 6.0))
    assert result.correct and results(flow.tick(20.0)) == []  # what was held is gone


def test_the_next_utterance_can_open_before_the_held_words_are_written() -> None:
    """Speech-in's voice event may come before the transcript of the piece before it (the recogniser is slower)."""
    wait = Patience(2.5, 20.0)
    wait.started(5.0, 5.1)  # the first piece's own start
    wait.started(6.2, 6.3)  # the child goes on while the first piece is still being written
    piece = wait.take(Piece("Fifty.", 5.0, 5.5))
    assert wait.hold(piece, 6.4) and wait.more == 6.2
    assert wait.due(9.0) is None  # its words are awaited past the patience window
    assert wait.take(Piece("Fifty six.", 6.2, 7.0)).text == "Fifty. Fifty six."
    assert joined("Seven", "no, eight") == "Seven, no, eight"


@pytest.fixture(scope="module")
def piper() -> PiperSynth:
    return PiperSynth("en_US-joe-medium", steady=True)


def test_speech_in_says_when_an_utterance_starts_and_when_one_ends_without_words(piper: PiperSynth, open_peer) -> None:
    """A child's answer and then a knock: two starts, the knock dropped (too little voice to be words)."""
    bus = Bus(open_peer(), "speech_in", "marty-1")
    listener = Listener(SpeechInConfig(detector="energy", end_of_turn="silence"), WhisperRecognizer("faster-whisper-tiny.en", "en"), bus)
    seen: Inbox[Received] = Inbox()
    Bus(open_peer(), "quiz", "marty-1").subscribe(topics.VOICE, seen.put)
    time.sleep(1.0)  # the subscription reaches the publisher
    answer = speak(piper, "Fifty six.", silence=1.0)
    answer = np.concatenate([answer, np.zeros(16000 + (-(len(answer) + 16000)) % 512, np.float32)])  # the knock starts on a window
    knock = np.random.default_rng(1).normal(0, 0.3, 4 * 512).astype(np.float32)  # 0.128 s: under min_speech_sec
    audio = np.concatenate([answer, knock, np.zeros(40000, np.float32)])
    zero = time.time()
    listener.listen(iter([audio[i:i + 480] for i in range(0, len(audio), 480)]), threading.Event())
    events = []
    while (item := seen.get(2.0)) is not None:
        events.append(item.msg)
    assert [e.state for e in events] == ["started", "started", "dropped"], events
    assert 0.8 <= events[0].start - zero <= 1.3, events  # where the voice began, on the stream's clock
    assert events[1].start == events[2].start and events[1].start - zero == pytest.approx(len(answer) / 16000, abs=0.1)


def test_the_quiz_reads_a_child_who_corrects_themselves_over_a_pause_as_one_answer(tmp_path: Path, piper: PiperSynth, router,
                                                                                  open_peer, spawn) -> None:
    """ "Seven." and, a second later, "No, eight." to "What is 3 + 5?": speech-in closes "Seven." (a whole answer)
    and the quiz, patient with a wrong one, grades 8 (it graded 7 wrong while the child was still talking)."""
    bank = tmp_path / "eights.toml"
    lines = ['name = "eights"', 'title = "Eights"', 'domain = "adding small numbers"']
    for level in (1, 2, 3):
        lines += ["[[questions]]", f'id = "e-{level}"', f"level = {level}", 'topic = "addition"',
                  'text = "What is 3 + 5?"', 'answers = ["8"]', 'hint = "Start at 5 and count on 3."']
    bank.write_text("\n".join(lines))
    pause = np.zeros(int(1.2 * 16000), np.float32)  # the child thinks, 1.2 s, and goes on
    audio = np.concatenate([pause, speak(piper, "Seven.", silence=0), pause, speak(piper, "No, eight.", silence=0), pause, pause])
    wav = write_wav(tmp_path / "child.wav", audio)
    bus = Bus(open_peer(), "tester", "marty-1")
    inbox: Inbox[Received] = Inbox()
    for topic in (topics.QUIZ_CONTEXT, topics.RESULT, topics.TRANSCRIPT):
        bus.subscribe(topic, inbox.put)
    quiz = spawn("quiz", "--connect", router, "--robot-id", "marty-1", "--bank", str(bank), "--questions", "1")
    deadline, listening, heard, graded = time.monotonic() + 120, None, [], []
    while time.monotonic() < deadline and not (graded and len(heard) >= 2):
        item = inbox.get(1.0)
        if item is None:
            continue
        if isinstance(item.msg, m.QuizContext) and item.msg.state == "waiting" and listening is None:
            listening = spawn("speech-in", "--connect", router, "--robot-id", "marty-1", "--wav", str(wav), "--engine", "whisper")
        elif isinstance(item.msg, m.Transcript):
            heard.append(item.msg.text)
        elif isinstance(item.msg, m.AnswerResult):
            graded.append(item.msg)
    assert listening is not None, quiz.stderr[-15:]
    assert len(heard) == 2, ("speech-in did not cut the turn in two: nothing for patience to mend", heard, graded)
    assert len(graded) == 1 and graded[0].correct and graded[0].given == "8", (graded, heard, quiz.stderr[-10:], listening.stderr[-10:])
