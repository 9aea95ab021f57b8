"""Speech-out's part of a streamed reply (issue 15), with the real Piper voice
into WAV files: the rest of a reply follows its beginning, ahead of other
queued speech, and is not said when the beginning was cut off."""

from __future__ import annotations

import queue
import time
from pathlib import Path

import pytest

from heedful.services.speech_out.sinks import WavSink
from heedful.services.speech_out.speaker import Speaker
from heedful.services.speech_out.synth import PiperSynth
from heedful.shared import messages as m


def say(text: str, priority: str = "engagement", continues: str = "") -> m.SayRequest:
    return m.SayRequest(id=f"say-{time.monotonic_ns()}", text=text, priority=priority, t=time.time(), continues=continues)  # type: ignore[arg-type]


def ended(states: queue.Queue, count: int, timeout: float = 60.0) -> list[m.SpeechState]:
    out: list[m.SpeechState] = []
    deadline = time.monotonic() + timeout
    while len(out) < count:
        state = states.get(timeout=max(0.01, deadline - time.monotonic()))
        if state.state != "started":
            out.append(state)
    return out


@pytest.mark.slow
def test_the_rest_of_a_reply_follows_its_beginning_and_is_dropped_when_it_was_cut(tmp_path: Path) -> None:
    states: queue.Queue[m.SpeechState] = queue.Queue()
    speaker = Speaker(PiperSynth("en_US-joe-medium"), WavSink(tmp_path, 20), states.put)
    try:
        first = say("I can see that your hand is up high in the air.")
        speaker.say(first)
        question = say("What is seven plus five?", "question")
        speaker.say(question)
        rest = say("What would you like to ask me?", continues=first.id)
        speaker.say(rest)
        done = ended(states, 3)
        assert [s.say_id for s in done] == [first.id, rest.id, question.id]
        assert all(s.state == "finished" for s in done)

        cut = say("I can see that your hand is up high in the air, and I am so glad to see it.")
        speaker.say(cut)
        started = states.get(timeout=30)
        assert started.say_id == cut.id and started.state == "started"
        speaker.stop(m.StopSpeech(reason="hand_raised", t=time.time()))
        speaker.say(say("Tell me what you are thinking.", continues=cut.id))
        stopped, dropped = ended(states, 2)
        assert stopped.state == "interrupted" and dropped.state == "interrupted" and "cut off" in dropped.detail
        assert not (tmp_path / f"{dropped.say_id}.wav").exists()
    finally:
        speaker.close()


class Counting:
    """The real Piper voice, counting the sentences it is asked to synthesise."""

    def __init__(self, synth: PiperSynth) -> None:
        self.synth, self.sample_rate, self.made = synth, synth.sample_rate, []

    def chunks(self, text: str, pace: float = 1.0):
        self.made.append(text)
        return self.synth.chunks(text, pace)


@pytest.mark.slow
def test_a_reply_prepared_while_the_robot_speaks_is_made_meanwhile_not_after(tmp_path: Path) -> None:
    """A trigger announced during a question: its sound is made while the question plays (its own thread),
    so when it fires as the question ends it is ready."""
    states: queue.Queue[m.SpeechState] = queue.Queue()
    voice = Counting(PiperSynth("en_US-joe-medium"))
    made_at: dict[str, float] = {}
    plain = voice.chunks

    def timed(text: str, pace: float = 1.0):
        yield from plain(text, pace)
        made_at[text] = time.monotonic()

    voice.chunks = timed  # type: ignore[method-assign]
    speaker = Speaker(voice, RealTimeWav(tmp_path / "rt"), states.put)
    try:
        question = say("Leo reads nine pages a day. How many pages does he read in a whole week, do you think?", "question")
        speaker.say(question)
        while not voice.made:
            time.sleep(0.01)
        speaker.prepare(m.SpeechPrepare(text="You have been very still. Shall we stretch?", about="t-0002", t=time.time()))
        (done,) = ended(states, 1)
        finished = time.monotonic()
        assert done.state == "finished"
        assert "You have been very still." in made_at and made_at["You have been very still."] < finished, \
            "the prepared sound was made only after the question ended"
    finally:
        speaker.close()


class RealTimeWav(WavSink):
    """A WAV sink that takes as long as the sound lasts, as a loudspeaker does."""

    def __init__(self, folder: Path) -> None:
        super().__init__(folder, 20)

    def play(self, chunks, sample_rate, stop, on_first_audio, name):  # type: ignore[no-untyped-def]
        def paced():
            for chunk in chunks:
                time.sleep(len(chunk) / sample_rate)
                yield chunk
        return super().play(paced(), sample_rate, stop, on_first_audio, name)


@pytest.mark.slow
def test_a_reply_prepared_ahead_is_synthesised_once_when_idle_and_played_from_its_kept_sound(tmp_path: Path) -> None:
    states: queue.Queue[m.SpeechState] = queue.Queue()
    voice = Counting(PiperSynth("en_US-joe-medium"))
    speaker = Speaker(voice, WavSink(tmp_path / "ahead", 20), states.put)
    try:
        text = "I can't see you right now. Please come back so we can carry on."
        speaker.prepare(m.SpeechPrepare(text=text, about="t-0001", t=time.time()))
        deadline = time.monotonic() + 30
        while len(voice.made) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(0.3)
        assert voice.made == ["I can't see you right now.", "Please come back so we can carry on."]
        assert states.empty(), "preparing played nothing"
        request = say(text)
        speaker.say(request)
        (done,) = ended(states, 1)
        assert done.state == "finished" and speaker.prepared_hits == 2
        assert len(voice.made) == 2, "the kept sound was played, not made again"
        # The same sound as a reply that was not prepared.
        fresh = Speaker(PiperSynth("en_US-joe-medium"), WavSink(tmp_path / "fresh", 20), states.put)
        try:
            again = say(text)
            fresh.say(again)
            assert ended(states, 1)[0].state == "finished"
        finally:
            fresh.close()
        import wave

        lengths = [wave.open(str(tmp_path / folder / f"{r.id}.wav")).getnframes() for folder, r in (("ahead", request), ("fresh", again))]
        assert abs(lengths[0] - lengths[1]) < 0.15 * lengths[1], lengths  # Piper's noise varies durations a little
    finally:
        speaker.close()


@pytest.mark.slow
def test_an_engagement_say_s_first_sentence_is_made_while_it_is_checked(tmp_path: Path) -> None:
    """The check reads a say's meaning (tens of milliseconds, more while a model server writes); an
    engagement say's first sound is made meanwhile, on the prepare thread, not after the check."""
    import threading

    states: queue.Queue[m.SpeechState] = queue.Queue()
    voice = Counting(PiperSynth("en_US-joe-medium"))
    makers: dict[str, str] = {}
    plain = voice.chunks

    def named(text: str, pace: float = 1.0):
        makers[text] = threading.current_thread().name
        return plain(text, pace)

    voice.chunks = named  # type: ignore[method-assign]
    speaker = Speaker(voice, WavSink(tmp_path / "first", 20), states.put)
    try:
        speaker.say(say("Can you look back at me, please? Let's finish this one together."))
        assert ended(states, 1)[0].state == "finished"
        assert makers["Can you look back at me, please?"] == "prepare-ahead", makers
        assert makers["Let's finish this one together."] != "prepare-ahead", "only the first sentence is made ahead"
        assert voice.made.count("Can you look back at me, please?") == 1, "made once, and played from what was kept"
        # A question is not an engagement reply: it is made as it plays.
        speaker.say(say("What is seven times eight?", "question"), origin="quiz")
        assert ended(states, 1)[0].state == "finished"
        assert makers["What is seven times eight?"] != "prepare-ahead", makers
    finally:
        speaker.close()


@pytest.mark.slow
def test_an_engagement_reply_cuts_a_question_only_as_it_begins(tmp_path: Path) -> None:
    """A trigger and the quiz's next question cross on the bus: the reply is said first, the question is
    cut (the quiz asks it again); a question heard for longer, or feedback, is not cut."""
    states: queue.Queue[m.SpeechState] = queue.Queue()
    speaker = Speaker(PiperSynth("en_US-joe-medium"), RealTimeWav(tmp_path / "cut"), states.put)

    def when_started(timeout: float = 30.0) -> m.SpeechState:
        deadline = time.monotonic() + timeout
        while True:
            state = states.get(timeout=max(0.01, deadline - time.monotonic()))
            if state.state == "started":
                return state

    try:
        for priority, wait, cut in (("question", 0.0, True), ("question", 1.5, False), ("feedback", 0.0, False)):
            first = say("Leo reads nine pages a day. How many pages does he read in a whole week?", priority)
            speaker.say(first, origin="quiz")
            assert when_started().say_id == first.id
            time.sleep(wait)
            reply = say("I can't see you right now. Please come back so we can carry on.")
            speaker.say(reply)
            done = {s.say_id: s for s in ended(states, 2)}
            assert done[reply.id].state == "finished"
            if cut:
                assert done[first.id].state == "interrupted" and "engagement reply" in done[first.id].detail, done[first.id]
            else:
                assert done[first.id].state == "finished", (priority, wait, done[first.id])
                assert done[first.id].ended_at <= done[reply.id].started_at, "the reply waited for what was being said"
    finally:
        speaker.close()
