"""Listening benchmark (not a test): voice activity, end of turn and recognisers on a child's quiz talk in noise.

    ./run bench listening [--snr 20 10 5] [--recognizers whisper-tiny.en whisper-base] [--items N] [--part tune|held-out]
                          [--said FILE] [--noise both|babble|fan ...] [--open-factor F --hold-factor F] [--prompt TEXT] [--show]
                          [--join S ...] [--patience S ...] [--pre-roll S] [--question none|asked]

``--join S ...`` adds, per run with transcripts, a row for the child's turns
as a quiz would read them were it to take an utterance that starts within S
seconds of the last one's close as more of the same turn (the wait of S
counted in the close and transcript figures). ``--pre-roll`` sets the audio
kept before an utterance's first voiced window.

``--patience S ...`` (by default the quiz's ``patience_sec``, 2.5 s) adds, per
run with transcripts, rows for the child's turns as the quiz reads them
(:mod:`heedful.quiz.patience`, with the quiz's own rule, ``may_go_on``): a
piece it finds uncertain (a wrong answer, not knowing, words it cannot read)
is held S s after its last word, and the words of an utterance speech-in
starts after that word are read with it as one turn. Which answers are wrong
needs a question: "+wait S right" takes each said utterance's own answer as
the question's (so only a number the child goes on from is wrong), "+wait S
wrong" takes every answer as wrong (the most the quiz holds). In those rows a
said utterance is cut in two when more than one of the quiz's turns overlaps
its voice (a piece held and joined with the next is one turn, as the child
hears it answered once), merged when one turn overlaps two, and its
transcript latency is from the end of its voice to when the quiz acts (the
close, the end-of-turn compute, the recogniser and the wait). A third table
splits that latency between the turns acted on at once and those held.

``--question asked`` tells the recogniser, before each said utterance, the
question the quiz asked (speech-in's ``question_prompt``): one of the bank's
whose answer it is, or "What is A plus B?", never holding that answer.

``--said FILE`` reads the utterances from a file instead of ``SAID`` (one a
line, "|" a pause inside one, blank lines and lines starting with "#"
skipped), so that a held-out set kept outside the repository can be run.
``--noise`` picks the room: babble and the fan together (the default), or
either alone, in turn. ``--prompt`` is the text Whisper is told came before
each utterance (speech-in's ``whisper_prompt``; ``--prompt ''`` for none).

What a child says in this quiz (answers, answers with "um" pauses of 0.6 to
2.0 s inside them, questions, requests, "I don't know", "let me think"),
spoken by Piper at several pitches and rates, one after another in a stream
with the room's noise under it: babble (several Piper talkers at once, as
the tables around the child) and a fan's hum, mixed at 20, 10 and 5 dB SNR
(speech RMS over its voiced samples against the noise's RMS). Between the
utterances are noise-only stretches, and some utterances come in pairs 1.5 s
apart (two turns, which must stay two).

Per detector and end-of-turn choice it prints: utterances cut in two (all,
and those with inner pauses), pairs merged, noise-only stretches opened as
speech, utterances missed, and the delay from the end of speech to the
close of the utterance. Transcripts cost most, so the recognisers run on
Silero with the words (speech-in's default) and with Smart Turn and the words at every SNR for the
first recogniser and at 10 dB (the targets' SNR) for the others, and on
Silero with 1.3 s of silence at 10 dB: end of speech -> final transcript
p50/p95 (the audio clock's wait plus the measured compute of the
end-of-turn model and the recogniser, less the head start the words check
gets by writing the words down 0.1 s into the pause, as it does when the
audio comes in real time), and the quiz's intent accuracy
(quiz/intent.py on the transcript of the first utterance heard in each said
one, against its reading of the words said). The energy detector runs
without a recogniser: it is the earlier listening's segmentation figure.

For each run with transcripts a second table says where intent was lost:
the said utterance was not heard, was cut in two, merged with the next,
heard without the start or end of its voice, written as other words by the
recogniser, or written as the same words (numbers as digits, fillers and
punctuation aside) that the quiz then read otherwise. Beside it, the intent
accuracy of the same recogniser on each said utterance cut perfectly from
the noisy and from the clean audio: what the recogniser alone loses.

Only one Piper voice (en_US-joe-medium) exists in the model store and the
registries here: the speakers are that voice at six pitches (a child's
higher voice by resampling) and three rates, so the figures overstate how
alike children sound. Synthesised audio is cached in
~/.cache/heedful/bench-listening. Measured on this machine's shared cores:
compare the rows of one run, and read ``uptime``'s load printed beside them.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import re
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import numpy as np  # noqa: E402

from heedful.quiz.intent import classify  # noqa: E402
from heedful.quiz.intent import normalise as intent_words  # noqa: E402
from heedful.quiz.patience import Patience, Piece  # noqa: E402
from heedful.services.quiz.flow import QuizConfig, may_go_on  # noqa: E402
from heedful.services.speech_in.config import SpeechInConfig  # noqa: E402
from heedful.services.speech_in.recognizers import WhisperRecognizer, normalise  # noqa: E402
from heedful.services.speech_in.sources import to_16k  # noqa: E402
from heedful.services.speech_in.turns import Segmenter, SmartTurn, SmartTurnAndWords, voice_changes  # noqa: E402
from heedful.services.speech_in.vad import SAMPLE_RATE, EnergyDetector, SileroDetector, Utterance  # noqa: E402
from heedful.shared.models import model_path  # noqa: E402
from heedful.shared.numbers import SCALES, TENS, UNITS, numbers  # noqa: E402

CACHE = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "heedful" / "bench-listening"
#: What a child says; "|" is a pause inside the utterance (the child thinking).
SAID = [
    # answers
    "Fifty six.", "Twelve.", "Seven.", "It's forty two.", "I think it's nine.", "The answer is thirty.", "Eighteen!",
    "One hundred.", "Is it twelve?", "Maybe fifteen.", "Sixty four.", "Twenty four.", "It's eleven.", "Eight.",
    "I'm pretty sure it's sixty three.", "Seven times eight is fifty six.", "Twelve, no, thirteen.", "Zero.",
    "Three.", "Forty five.", "It's a hundred and twenty.", "Nine!",
    # answers with the child thinking inside them
    "Um, | seven.", "It's, um, | forty two.", "I think it's, | twelve.", "Fifty, | fifty six.",
    "Seven times eight is, | um, | fifty six.", "Twelve, no, | thirteen.", "Is it, | twenty four?", "Um, | um, | nine.",
    "Let me think. | It's eight.", "Hmm, | I think, | it's sixty four.", "Wait, | um, | eighteen.", "It's, | thirty six.",
    "The answer is, | um, | forty.", "Um, let me think, | fifteen.", "I think the answer is, | seventy two.",
    "So, | um, | it's six.", "Twenty, | no wait, | twenty one.", "Hmm, | one hundred.", "Maybe, | um, | forty nine.",
    "It could be, | eighty one.", "Er, | twelve?", "Um, | I think it's, | ninety.", "Six times seven is, | forty two.",
    "It's, | it's, | fourteen.", "Let me count. | Ten, | eleven, | twelve.", "Um, | thirty two.",
    # questions
    "Is it more than ten?", "What does times mean?", "Is it an even number?", "How do I do nine times six?",
    "Can I count on my fingers?", "What is half of ten?", "Do I add them?", "Is it less than twenty?",
    "Is it more than, | ten?", "What does, | um, | divided mean?", "How do I, | do this one?", "Is the answer, | between ten and twenty?",
    "Why is it twelve?", "Is it odd?",
    # requests
    "Can you say it again?", "Can I have a hint?", "Can we skip this one?", "Slower please.", "What was the question?",
    "Can you, | um, | say it again?", "I need, | a little help.", "Can you give me, | a clue?", "Say that again please.",
    "Next question please.", "You're talking too fast.", "Can I, | um, | have a hint?",
    # not knowing
    "I don't know.", "Um, | I don't know.", "I'm not sure.", "I give up.", "This is too hard.", "I'm stuck.",
    "Hmm, | I don't know.", "I have no idea.",
]
#: First halves of the pairs (finished turns), each followed 1.5 s later by the next said one.
PAIRS = 16
PAIR_GAP_SEC = 1.5
#: Pauses inside utterances, cycled through.
PAUSES = [0.6, 0.9, 1.2, 1.5, 1.8, 2.0]
#: Speakers: (pitch factor, Piper length scale, noise scale).
VOICES = [(1.0, 1.0, 0.667), (1.15, 0.9, 0.6), (1.3, 1.05, 0.75), (1.25, 0.85, 0.667), (1.1, 1.2, 0.5), (1.4, 1.0, 0.7)]
#: Classroom talk the babble is made of.
BABBLE = [
    "Can you pass me the red pencil please?", "I finished my worksheet already.", "Look at this drawing, it's a dragon.",
    "My turn, my turn, give it back.", "We have football after lunch today.", "What page are we supposed to be on?",
    "I think the answer to number four is wrong.", "Miss, can I go and get some water?", "That's not fair, I was first.",
    "Do you want to sit with me at lunch?", "My dog ate my homework yesterday, really.", "Let's build a tower with the blocks.",
]
LEAD_SEC, TAIL_SEC, NOISE_SEC, NOISE_STRETCHES = 1.0, 4.0, 4.0, 50
SPEECH_RMS = 0.08


class Voices:
    """Piper's joe at several pitches and rates, cached on disk."""

    def __init__(self) -> None:
        from piper import PiperVoice, SynthesisConfig

        folder = model_path("en_US-joe-medium")
        self._voice = PiperVoice.load(next(folder.glob("*.onnx")))
        self._config = SynthesisConfig
        self.rate = self._voice.config.sample_rate
        CACHE.mkdir(parents=True, exist_ok=True)

    def say(self, text: str, voice: tuple[float, float, float]) -> np.ndarray:
        """``text`` at 16 kHz, trimmed to its voiced part."""
        pitch, length, noise = voice
        key = hashlib.sha256(f"{text}|{pitch}|{length}|{noise}".encode()).hexdigest()[:20]
        cached = CACHE / f"{key}.npy"
        if cached.exists():
            return np.load(cached)
        config = self._config(length_scale=length * pitch, noise_scale=noise)
        audio = np.concatenate([c.audio_float_array for c in self._voice.synthesize(text, config)]).astype(np.float32)
        # Played ``pitch`` times faster: higher and (with the longer length scale) as long as asked.
        audio = to_16k(audio, int(round(self.rate * pitch / 100)) * 100)
        level = np.abs(audio)
        voiced = np.flatnonzero(level > 0.02 * level.max())
        audio = audio[max(0, voiced[0] - 80): voiced[-1] + 80]
        np.save(cached, audio)
        return audio


@dataclass
class Said:
    """One utterance in the stream: what was said and where its voice lies."""

    text: str
    start: float
    end: float
    paused: bool
    pair: int = -1
    #: (start, end) of each stretch of voice, the pauses between them.
    parts: list[tuple[float, float]] = field(default_factory=list)
    #: The question the robot asked before it (``--question``: "" when none is told to the recogniser).
    question: str = ""


@dataclass
class Stream:
    audio: np.ndarray
    said: list[Said]
    noise_only: list[tuple[float, float]]


def active_rms(audio: np.ndarray) -> float:
    frames = audio[: len(audio) // 160 * 160].reshape(-1, 160)
    levels = np.sqrt(np.mean(frames ** 2, axis=1))
    return float(np.sqrt(np.mean(levels[levels > 0.1 * levels.max()] ** 2)))


def read_said(path: Path) -> list[str]:
    """Utterances from a file, as ``SAID`` holds them: one a line, "|" a pause; blank and "#" lines skipped."""
    lines = [line.strip() for line in path.read_text(encoding="utf-8").splitlines()]
    said = [line for line in lines if line and not line.startswith("#")]
    bad = [line for line in said if not all(part.strip() for part in line.split("|"))]
    if bad:
        raise SystemExit(f"{path}: an empty stretch between pauses in {bad[0]!r}")
    if not said:
        raise SystemExit(f"{path}: no utterances in it")
    return said


def pick(said: list[str], part: str, items: int | None = None) -> list[str]:
    """The utterances of ``said`` in ``part``: all, or ``items`` of them spread over the whole list (every kind of talk).

    "tune" is every other utterance from the first, "held-out" the others: rules and thresholds are
    tuned on the first and measured again on the second, which they were not written from.
    """
    chosen = {"all": said, "tune": said[0::2], "held-out": said[1::2]}[part]
    if items is None or items >= len(chosen):
        return list(chosen)
    return [chosen[int(i * len(chosen) / items)] for i in range(items)]


def question_for(text: str, n: int) -> str:
    """A question the quiz could have asked before ``text``, never holding the answer ``text`` gives.

    An answer N gets a question of the quiz's bank whose accepted answer is N and whose text does not hold N,
    else "What is A plus B?" with A + B = N (A, B never N): the quiz asks what the child then answers, and
    speech-in hears the question, never the answer. Anything else (a request, a question, not knowing) gets the
    bank's question ``n`` (cycled): the child says it to whatever was asked.
    """
    from heedful.quiz.bank import parse_number, resolve

    bank = resolve("maths-7-14").questions
    meant = classify(text)
    if meant.kind != "answer" or meant.value is None:
        return bank[n * 7 % len(bank)].text
    value = Fraction(meant.value).limit_denominator(100)
    fits = [q.text for q in bank if value in {parse_number(a) for a in q.answers} and value not in set(numbers(q.text))]
    if fits:
        return fits[n % len(fits)]
    whole = int(value)
    if value != whole or whole < 0:
        return bank[n * 7 % len(bank)].text
    if whole < 2:
        return f"What is {whole + 7} take away 7?"
    b = 1 + n % min(9, whole - 1)  # 1 <= b <= N - 1: neither A nor B is N
    return f"What is {whole - b} plus {b}?"


def build_speech(voices: Voices, chosen: list[str], questions: bool = False) -> Stream:
    """The clean speech stream (no noise yet) and where everything lies in it: ``PAIRS`` pairs per ``len(SAID)`` utterances.

    ``questions``: each said utterance has the question asked before it (:func:`question_for`); the second of a
    pair, said before any new question, has its first's.
    """
    pieces: list[np.ndarray] = []
    said: list[Said] = []
    noise_only: list[tuple[float, float]] = []
    at = 0.0
    pause_i = 0

    def silence(sec: float) -> None:
        nonlocal at
        pieces.append(np.zeros(int(round(sec * SAMPLE_RATE)), np.float32))
        at += round(sec * SAMPLE_RATE) / SAMPLE_RATE

    def utterance(text: str, voice: tuple[float, float, float], pair: int = -1) -> None:
        nonlocal at, pause_i
        parts = [p.strip() for p in text.split("|")]
        start = at
        spans: list[tuple[float, float]] = []
        for n, part in enumerate(parts):
            audio = voices.say(part, voice)
            audio = audio * (SPEECH_RMS / active_rms(audio))
            pieces.append(audio.astype(np.float32))
            spans.append((at, at + len(audio) / SAMPLE_RATE))
            at += len(audio) / SAMPLE_RATE
            if n < len(parts) - 1:
                silence(PAUSES[pause_i % len(PAUSES)])
                pause_i += 1
        # A pause is written as a comma, as the quiz reads a pause ("four times six, um, twenty four" is 24, not 4).
        said.append(Said(", ".join(parts), start, at, paused=len(parts) > 1, pair=pair, parts=spans))

    for i, text in enumerate(chosen):
        voice = VOICES[i % len(VOICES)]
        silence(LEAD_SEC)
        utterance(text, voice)
        asked = question_for(said[-1].text, i) if questions else ""
        said[-1].question = asked
        if i < round(len(chosen) * PAIRS / len(SAID)):
            silence(PAIR_GAP_SEC)
            utterance(chosen[(i * 7 + 3) % len(chosen)].replace("|", ""), VOICES[(i + 2) % len(VOICES)], pair=i)
            said[-2].pair = i
            said[-1].question = asked
        silence(TAIL_SEC)
        if i % max(1, len(chosen) // NOISE_STRETCHES) == 0 and len(noise_only) < NOISE_STRETCHES:
            noise_only.append((at, at + NOISE_SEC))
            silence(NOISE_SEC)
    return Stream(np.concatenate(pieces), said, noise_only)


def babble(voices: Voices, seconds: float, talkers: int = 5) -> np.ndarray:
    """Several talkers at once, each a run of classroom sentences, as the room around the child."""
    key = CACHE / f"babble-{talkers}-{seconds:.0f}.npy"
    if key.exists():
        return np.load(key)
    rng = np.random.default_rng(7)
    total = np.zeros(int(seconds * SAMPLE_RATE), np.float32)
    for _ in range(talkers):
        track: list[np.ndarray] = [np.zeros(int(rng.uniform(0, 2) * SAMPLE_RATE), np.float32)]
        length = len(track[0])
        while length < len(total):
            line = voices.say(BABBLE[int(rng.integers(len(BABBLE)))], VOICES[int(rng.integers(len(VOICES)))])
            line = line * (SPEECH_RMS / active_rms(line)) * rng.uniform(0.6, 1.2)
            gap = np.zeros(int(rng.uniform(0.1, 0.6) * SAMPLE_RATE), np.float32)
            track += [line.astype(np.float32), gap]
            length += len(line) + len(gap)
        total += np.concatenate(track)[: len(total)]
    np.save(key, total)
    return total


def fan(samples: int, seed: int = 3) -> np.ndarray:
    """A fan: 100 Hz hum and its harmonics, a slow wobble, and low rumbling broadband noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(samples) / SAMPLE_RATE
    hum = sum(np.sin(2 * np.pi * f * t + rng.uniform(0, 6)) / k for k, f in enumerate((100, 200, 300, 400), start=1))
    wobble = 1 + 0.2 * np.sin(2 * np.pi * 0.7 * t)
    white = rng.normal(0, 1, samples)
    spectrum = np.fft.rfft(white)
    freqs = np.fft.rfftfreq(samples, 1 / SAMPLE_RATE)
    spectrum /= np.maximum(1.0, freqs / 200.0)  # falls off above 200 Hz: a fan's rumble and hiss
    rumble = np.fft.irfft(spectrum, samples)
    out = 0.5 * hum * wobble + rumble / rumble.std()
    return (out / out.std()).astype(np.float32)


def noisy(stream: Stream, room: np.ndarray, snr_db: float) -> np.ndarray:
    """The stream with the room under it at ``snr_db`` (speech's voiced RMS against the noise's RMS)."""
    noise = room * (SPEECH_RMS / 10 ** (snr_db / 20) / float(np.sqrt(np.mean(room ** 2))))
    return np.clip(stream.audio + noise[: len(stream.audio)], -1, 1).astype(np.float32)


@dataclass
class Heard:
    """One utterance the segmenter closed, with what it cost to close and to transcribe."""

    utterance: Utterance
    close_compute: float
    text: str | None = None
    asr_sec: float = 0.0
    #: The quiz held it while the child might go on (a ``+wait`` row's turn).
    held: bool = False


@dataclass
class Result:
    name: str
    heard: list[Heard] = field(default_factory=list)
    seconds: float = 0.0
    #: What speech-in says of the voice (``speech_in/voice``): (state, stream position, where its voice began).
    voice: list[tuple[str, float, float]] = field(default_factory=list)


class Asking:
    """The question the recogniser hears (``hear_question``) at each moment of the stream: a said utterance's
    from half a second before it (the quiz asks it after it has acted on the last answer), as speech-in hears
    ``quiz/question``."""

    def __init__(self, said: list[Said], recognizer: WhisperRecognizer | None) -> None:
        self._recognizer = recognizer if recognizer is not None and any(s.question for s in said) else None
        self._from = [(0.0 if n == 0 else max(said[n - 1].end, s.start - 0.5), s.question) for n, s in enumerate(said)]
        self._now: str | None = None

    def at(self, position: float) -> None:
        if self._recognizer is None:
            return
        asked = next((q for since, q in reversed(self._from) if since <= position), "")
        if asked != self._now:
            self._recognizer.hear_question(asked)
            self._now = asked


def segment(audio: np.ndarray, segmenter: Segmenter, recognizer: WhisperRecognizer | None, said: list[Said] | None = None) -> Result:
    """Run the segmenter over the stream (as speech-in does, in 30 ms blocks); transcribe if asked.

    ``said``: the stream's utterances, whose questions (``Said.question``) the recogniser is told as they come."""
    result = Result("")
    start = time.perf_counter()
    eot = segmenter.end_of_turn
    asking = Asking(said or [], recognizer)
    for i in range(0, len(audio), 480):
        asking.at(i / SAMPLE_RATE)
        opened = segmenter.open_since
        closed = segmenter.feed(audio[i:i + 480])
        result.voice += [(state, segmenter.position, at) for state, at in voice_changes(opened, segmenter.open_since, closed)]
        for u in closed:
            result.heard.append(Heard(u, getattr(eot, "last_sec", 0.0) if u.why == "finished" else 0.0))
    result.heard += [Heard(u, 0.0) for u in segmenter.flush()]
    if recognizer is not None:
        for h in result.heard:
            if h.utterance.heard is not None:
                h.text = h.utterance.heard[0]
                continue
            asking.at(h.utterance.start)
            t0 = time.perf_counter()
            h.text = normalise(recognizer.transcribe(h.utterance.audio)[0])
            h.asr_sec = time.perf_counter() - t0
    result.seconds = time.perf_counter() - start
    return result


def joined(result: Result, join_sec: float) -> Result:
    """The child's turns, were each utterance that starts within ``join_sec`` of the last one's close read as more of it.

    A quiz that took the child's turn to last until the robot answers would read these: "It's nine." then "No wait,
    ten." 0.7 s after its close is one turn, "It's nine. No wait, ten." (10). Its words are the pieces' words in
    order. The quiz knows the turn is over only when ``join_sec`` has passed after its last piece's close with
    nothing more said, so each turn closes that much later than its last piece (the wait is in the close and
    transcript figures).
    """
    turns: list[Heard] = []
    for h in sorted(result.heard, key=lambda h: h.utterance.start):
        if turns and h.utterance.start - turns[-1].utterance.closed <= join_sec:
            last = turns[-1]
            text = None if last.text is None or h.text is None else f"{last.text} {h.text}".strip()
            turns[-1] = Heard(replace(h.utterance, audio=np.concatenate([last.utterance.audio, h.utterance.audio]),
                                      start=last.utterance.start), h.close_compute, text, h.asr_sec)
        else:
            turns.append(h)
    turns = [replace(h, utterance=replace(h.utterance, closed=h.utterance.closed + join_sec)) for h in turns]
    return Result(f"{result.name} joined {join_sec:g} s", turns, result.seconds)


def patient(result: Result, stream: Stream, patience_sec: float, right: bool) -> Result:
    """The child's turns as the quiz reads them (:mod:`heedful.quiz.patience`, as ``services/quiz/flow.py`` uses it).

    Each piece's words reach the quiz when speech-in has closed and written it (its close, the end-of-turn
    compute and the recogniser's time, on the audio's clock); speech-in's voice events reach it as the
    segmenter makes them. A piece the quiz finds uncertain (a wrong answer, not knowing, words it cannot read)
    is held ``patience_sec`` after its last word, and the words of an utterance that started after that
    word are read with it. Which answers are wrong needs a question: with ``right`` each said utterance
    answers its own question (a number it ends on is right, so only a number it goes on from is wrong),
    without it every answer is wrong (the most the quiz holds). A turn's close is when the quiz acts on it.
    """
    events: list[tuple[float, int, str, object]] = [(at, 0, state, start) for state, at, start in result.voice]
    events += [(h.utterance.closed + h.close_compute + h.asr_sec, 1, "words", h) for h in result.heard]
    events.sort(key=lambda e: (e[0], e[1]))
    wait = Patience(patience_sec, QuizConfig().more_wait_sec)
    turns: list[Heard] = []

    def act(piece: Piece, at: float, held: bool = False) -> None:
        h = next(h for h in result.heard if h.utterance.start == piece.start)  # the turn's first piece
        turns.append(Heard(replace(h.utterance, start=piece.start, end=piece.end, closed=at), 0.0, piece.text, 0.0, held))

    def answers(piece: Piece) -> Callable[[float], bool]:
        said = next((s for s in stream.said if s.end > piece.start), None)
        value = classify(said.text).value if said is not None and right else None
        return lambda v: value is not None and abs(v - value) < 1e-6

    def run_due(until: float) -> None:
        while wait.held is not None and wait.until <= until:
            at = wait.until
            act(wait.due(at), at, held=True)  # type: ignore[arg-type]

    for at, _, kind, item in events:
        run_due(at)
        if kind == "started":
            wait.started(item, at)  # type: ignore[arg-type]
        elif kind == "dropped" or not item.text:  # type: ignore[union-attr]
            wait.dropped(item if kind == "dropped" else item.utterance.start, at)  # type: ignore[union-attr, arg-type]
        else:
            piece = wait.take(Piece(item.text, item.utterance.start, item.utterance.end))  # type: ignore[union-attr]
            if may_go_on(piece.text, "", answers(piece)) and wait.hold(piece, at):
                continue
            act(piece, at, held=piece.text != item.text)  # type: ignore[union-attr]
    run_due(float("inf"))
    return Result(f"{result.name} patient {patience_sec:g} s", turns, result.seconds)


def acting(result: Result, stream: Stream) -> tuple[list[float], list[float]]:
    """End of speech -> the quiz acts, for each said utterance heard whole and alone (as ``score`` counts latency):
    those whose turn the quiz acted on at once, and those it held first."""
    at_once: list[float] = []
    held: list[float] = []
    for s in stream.said:
        mine = [h for h in result.heard if overlaps(h.utterance, s.start, s.end)]
        if mine and not any(overlaps(mine[-1].utterance, o.start, o.end) for o in stream.said if o is not s):
            (held if mine[-1].held else at_once).append(mine[-1].utterance.closed - s.end)
    return at_once, held


def overlaps(u: Utterance, a: float, b: float) -> bool:
    return u.start < b and u.end > a


def pct(values: list[float], q: float) -> float:
    return float(np.percentile(values, q)) if values else float("nan")


def score(result: Result, stream: Stream) -> dict[str, object]:
    """Cut, merged, noise opened, missed, close delay, and (with transcripts) latency and intent accuracy."""
    heard = [h for h in result.heard]
    cut = cut_paused = missed = 0
    delays: list[float] = []
    latencies: list[float] = []
    right = 0
    for s in stream.said:
        mine = [h for h in heard if overlaps(h.utterance, s.start, s.end)]
        if not mine:
            missed += 1
            continue
        if len(mine) > 1:
            cut += 1
            cut_paused += s.paused
        last = mine[-1]
        if not any(overlaps(last.utterance, o.start, o.end) for o in stream.said if o is not s):  # not merged into another
            delay = last.utterance.closed - s.end + last.close_compute
            delays.append(delay)
            if last.text is not None:
                latencies.append(delay + last.asr_sec)
        if mine[0].text is not None:
            right += classify(mine[0].text) == classify(s.text)
    pairs = {s.pair for s in stream.said if s.pair >= 0}
    merged = sum(
        any(sum(overlaps(h.utterance, s.start, s.end) for s in stream.said if s.pair == p) >= 2 for h in heard) for p in pairs
    )
    opened = sum(any(overlaps(h.utterance, a, b) and not any(overlaps(h.utterance, s.start, s.end) for s in stream.said)
                     for h in heard) for a, b in stream.noise_only)
    n = len(stream.said)
    paused = sum(s.paused for s in stream.said)
    return {
        "cut": cut / n, "cut_paused": cut_paused / max(1, paused), "merged": merged / max(1, len(pairs)),
        "opened": opened / max(1, len(stream.noise_only)), "missed": missed / n,
        "delay50": pct(delays, 50), "delay95": pct(delays, 95),
        "lat50": pct(latencies, 50), "lat95": pct(latencies, 95),
        "intent": right / n if any(h.text is not None for h in heard) else float("nan"),
    }


#: Where a said utterance's intent was lost, checked in this order: not heard at all, heard in two
#: pieces, heard together with the next one, heard without the start or end of its voice (the
#: voice activity or the end of turn), the recogniser writing other words than were said, or the
#: quiz reading the words as said differently when they are written as the recogniser writes them.
LOSSES = ("missed", "cut", "merged", "clipped", "recogniser", "classifier")
#: Voice lost at an edge of the utterance that counts as clipped: more than a syllable's start.
CLIP_SEC = 0.1
#: The Segmenter's defaults (the bench's segmenters use them): audio kept before the first voiced
#: window and after the last.
PRE_ROLL_SEC, TAIL_SEC_KEPT = 0.5, 0.15
_NUMBER_WORDS = {*UNITS, *TENS, *SCALES, "and", "a", "point", "half"}


def words_of(text: str) -> tuple[tuple[str, ...], tuple[Fraction, ...]]:
    """What a reader compares in two writings of one utterance: its words (fillers and punctuation aside) and its numbers.

    "Fifty, fifty six." and "50, 56." are the same; "Twelve." and "Well." are not.
    """
    tokens = re.findall(r"[a-z']+", intent_words(text).replace("-", " "))
    return tuple(t for t in tokens if t not in _NUMBER_WORDS), tuple(numbers(text))


def oracle(s: Said, audio: np.ndarray) -> np.ndarray:
    """The said utterance cut from ``audio`` as a perfect segmenter would: each stretch of voice with 0.15 s either side."""
    edge = int(0.15 * SAMPLE_RATE)
    return np.concatenate([audio[max(0, int(a * SAMPLE_RATE) - edge): int(b * SAMPLE_RATE) + edge] for a, b in s.parts])


@dataclass
class Loss:
    """A said utterance whose intent was lost, where it was lost, and the transcript the quiz read (None: nothing heard)."""

    said: Said
    why: str
    text: str | None


def losses(result: Result, stream: Stream, pre_roll: float = PRE_ROLL_SEC) -> list[Loss]:
    """Each said utterance whose intent the transcript of its first heard piece lost (as ``score`` counts it), and where."""
    out: list[Loss] = []
    for s in stream.said:
        mine = [h for h in result.heard if overlaps(h.utterance, s.start, s.end)]
        text = mine[0].text if mine else None
        if mine and text is not None and classify(text) == classify(s.text):
            continue
        if not mine:
            why = "missed"
        elif len(mine) > 1:
            why = "cut"
        elif any(overlaps(mine[0].utterance, o.start, o.end) for o in stream.said if o is not s):
            why = "merged"
        elif (mine[0].utterance.start - pre_roll > s.parts[0][0] + CLIP_SEC
              or mine[0].utterance.end + TAIL_SEC_KEPT < s.parts[-1][1] - CLIP_SEC):
            why = "clipped"
        elif words_of(text or "") != words_of(s.text):
            why = "recogniser"
        else:
            why = "classifier"
        out.append(Loss(s, why, text))
    return out


class Oracle:
    """Intent on perfectly cut utterances, noisy and clean: what the recogniser alone gets right."""

    def __init__(self, stream: Stream) -> None:
        self._stream = stream
        self._cache: dict[tuple[str, str], float] = {}

    def intent(self, recognizer: WhisperRecognizer, audio: np.ndarray, key: str) -> float:
        """Intent accuracy of ``recognizer`` on every said utterance cut perfectly from ``audio`` (cached by ``key``)."""
        if (recognizer.name, key) not in self._cache:
            texts = []
            for s in self._stream.said:
                if s.question:
                    recognizer.hear_question(s.question)
                texts.append(normalise(recognizer.transcribe(oracle(s, audio))[0]))
            if any(s.question for s in self._stream.said):
                recognizer.hear_question("")
            right = sum(classify(t) == classify(s.text) for t, s in zip(texts, self._stream.said, strict=True))
            self._cache[(recognizer.name, key)] = right / len(self._stream.said)
        return self._cache[(recognizer.name, key)]


def show_losses(found: list[Loss]) -> None:
    """Each utterance whose intent was lost, why, and what the quiz read."""
    for loss in found:
        heard = "-" if loss.text is None else repr(loss.text)
        print(f"    lost ({loss.why:10}) {loss.said.text!r:44} -> {heard:36} {classify(loss.said.text)} -> "
              f"{'-' if loss.text is None else classify(loss.text)}")


def show(result: Result, stream: Stream) -> None:
    """Each said utterance and what was heard of it."""
    for s in stream.said:
        mine = [h for h in result.heard if overlaps(h.utterance, s.start, s.end)]
        print(f"    {s.start:7.2f}-{s.end:7.2f} {s.text!r:44} -> " + "; ".join(
            f"{h.utterance.start:.2f}-{h.utterance.end:.2f} closed {h.utterance.closed:.2f} {h.utterance.why} {h.text!r}" for h in mine))
    for h in result.heard:
        if not any(overlaps(h.utterance, s.start, s.end) for s in stream.said):
            print(f"    noise opened: {h.utterance.start:.2f}-{h.utterance.end:.2f} {h.utterance.why} {h.text!r}")


def load() -> str:
    return "load {:.1f} {:.1f} {:.1f}".format(*os.getloadavg())


def main() -> None:
    defaults = SpeechInConfig()
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--snr", type=float, nargs="+", default=[20.0, 10.0, 5.0])
    parser.add_argument("--recognizers", nargs="*", default=["faster-whisper-tiny.en", "faster-whisper-base"])
    parser.add_argument("--only", nargs="+", help="only the runs whose label has one of these words")
    parser.add_argument("--show", action="store_true", help="print what each run heard for each said utterance")
    parser.add_argument("--said", type=Path, help='utterances from this file, one a line ("|" a pause inside one), not SAID')
    parser.add_argument("--items", type=int,
                        help=f"said utterances, spread over the list (all by default; pairs add up to {PAIRS} per {len(SAID)} more)")
    parser.add_argument("--part", choices=["all", "tune", "held-out"], default="all",
                        help="every other utterance: the half rules were tuned on, or the half held out")
    parser.add_argument("--noise", nargs="+", choices=["both", "babble", "fan"], default=["both"],
                        help="the room under the speech: babble and the fan together (the default), or either alone; several run in turn")
    parser.add_argument("--pause-sec", type=float, default=defaults.pause_sec,
                        help="quiet after which the end of turn is asked (speech-in's pause_sec)")
    parser.add_argument("--open-factor", type=float, default=defaults.vad_open_factor,
                        help="Silero's level gate: louder than the room by this to open an utterance (speech-in's vad_open_factor)")
    parser.add_argument("--hold-factor", type=float, default=defaults.vad_hold_factor,
                        help="and by this to keep one open (speech-in's vad_hold_factor)")
    parser.add_argument("--pre-roll", type=float, default=PRE_ROLL_SEC,
                        help="audio kept from before an utterance's first voiced window (the Segmenter's pre_roll_sec)")
    parser.add_argument("--prepare-sec", type=float, default=0.1,
                        help="quiet after which the words check starts writing the words down (the Segmenter's prepare_sec)")
    parser.add_argument("--join", type=float, nargs="*", default=[],
                        help="also score the child's turns, an utterance that starts within this many seconds of the last"
                             " one's close read as more of it (a row per value, '+join S')")
    parser.add_argument("--again-after", type=float, default=defaults.again_after_sec,
                        help="the words check: a pause after a number that can go on is judged again after this much quiet"
                             " (speech-in's again_after_sec)")
    parser.add_argument("--patience", type=float, nargs="*", default=[QuizConfig().patience_sec],
                        help="score the child's turns as the quiz reads them with this patience (quiz's patience_sec),"
                             " rows '+wait S right' and '+wait S wrong'; none: no such rows")
    parser.add_argument("--question", choices=["none", "asked"], default="none",
                        help="asked: the recogniser is told the question asked before each said utterance (speech-in hears"
                             " quiz/question), one of the bank's or 'What is A plus B?', never holding its answer")
    parser.add_argument("--prompt", default=defaults.whisper_prompt,
                        help="the text Whisper is told came before each utterance (speech-in's whisper_prompt; '' for none)")
    args = parser.parse_args()

    print(f"synthesising (cached in {CACHE}) ...", flush=True)
    voices = Voices()
    said = read_said(args.said) if args.said else SAID
    stream = build_speech(voices, pick(said, args.part, args.items), questions=args.question == "asked")
    talk = babble(voices, 120.0)
    talk = talk / float(np.sqrt(np.mean(talk ** 2)))
    hum = fan(len(talk))
    kinds = {"both": np.sqrt(0.6) * talk + np.sqrt(0.4) * hum, "babble": talk, "fan": hum}
    rooms = {kind: np.tile(kinds[kind], int(np.ceil(len(stream.audio) / len(talk))))[: len(stream.audio)] for kind in args.noise}
    paused = sum(s.paused for s in stream.said)
    pairs = len({s.pair for s in stream.said if s.pair >= 0})
    print(f"{len(stream.said)} utterances ({paused} with inner pauses of {min(PAUSES)}-{max(PAUSES)} s, {pairs} pairs "
          f"{PAIR_GAP_SEC} s apart), {len(stream.noise_only)} noise-only stretches of {NOISE_SEC:g} s; "
          f"{len(stream.audio) / SAMPLE_RATE / 60:.1f} min of audio per SNR; end of turn asked after {args.pause_sec:g} s;"
          f" {load()}", flush=True)
    for s in stream.said:
        if classify(s.text).kind == "unclear":
            print(f"  note: the quiz reads {s.text!r} as unclear", flush=True)

    smart = SmartTurn(model_path("smart-turn-v3.2-cpu.onnx"))
    vad_model = model_path("silero_vad.onnx")
    recognizers = {name: WhisperRecognizer(name, "en", args.prompt) for name in args.recognizers}

    def silero() -> SileroDetector:
        return SileroDetector(vad_model, threshold=defaults.vad_threshold, open_factor=args.open_factor, hold_factor=args.hold_factor)

    def turn(detector: SileroDetector, end_of_turn: SmartTurn | SmartTurnAndWords) -> Segmenter:
        """A segmenter that ends turns by ``end_of_turn``, with speech-in's settings (``--pause-sec`` aside)."""
        return Segmenter(detector, end_of_turn=end_of_turn, pause_sec=args.pause_sec, max_pause_sec=defaults.max_pause_sec,
                         finished_above=defaults.finished_above, min_speech_sec=defaults.min_speech_sec, pre_roll_sec=args.pre_roll,
                         prepare_sec=args.prepare_sec)

    rows: list[tuple[str, str, float, dict[str, object], float, str]] = []
    acts: list[tuple[str, str, float, list[float], list[float]]] = []
    breakdown: list[tuple[str, str, float, list[Loss], float, float]] = []
    perfect = Oracle(stream)
    for kind, room in rooms.items():
        for snr in args.snr:
            audio = noisy(stream, room, snr)
            combos: list[tuple[str, Segmenter, WhisperRecognizer | None]] = [
                ("energy  silence 1.3 s", Segmenter(EnergyDetector()), None),
                ("silero  silence 1.3 s", Segmenter(silero()), None),
            ]
            if snr == args.snr[0] or len(args.snr) == 1 or snr == 10:
                combos.append(("silero  smart-turn", turn(silero(), smart), None))
            # Transcripts cost most: the first recogniser at every SNR, the others at 10 dB (the targets' SNR).
            for n, (name, rec) in enumerate(recognizers.items()):
                if n and snr != 10 and len(args.snr) > 1:
                    continue
                short = name.removeprefix("faster-whisper-")
                if snr == 10 or len(args.snr) == 1:
                    combos.append((f"silero  silence 1.3 s  {short}", Segmenter(silero()), rec))
                again = args.again_after
                combos.append((f"silero  smart-turn+words  {short}", turn(silero(), SmartTurnAndWords(smart, rec, again)), rec))
                combos.append((f"silero  words  {short}", turn(silero(), SmartTurnAndWords(None, rec, again)), rec))
            for label, segmenter, rec in combos:
                if args.only and not any(word in label for word in args.only):
                    continue
                result = segment(audio, segmenter, rec, stream.said)
                print(f"  {kind:6} {snr:4.0f} dB  {label:36} done in {result.seconds:5.1f} s ({load()})", flush=True)
                views = [(label, result)]
                if rec is not None:  # the child's turns, were the quiz to join an utterance started soon after a close
                    views += [(f"{label} +join {sec:g}", joined(result, sec)) for sec in args.join]
                    # ... and as the quiz reads them, with its patience: each answer taken as right, then as wrong.
                    views += [(f"{label} +wait {sec:g} {how}", patient(result, stream, sec, how == "right"))
                              for sec in args.patience for how in ("right", "wrong")]
                for name, view in views:
                    rows.append((kind, name, snr, score(view, stream), result.seconds, load()))
                    if "+wait" in name:
                        acts.append((kind, name, snr, *acting(view, stream)))
                    if args.show:
                        print(f"  {name}:")
                        show(view, stream)
                    if rec is not None:
                        found = losses(view, stream, args.pre_roll)
                        if args.show:
                            show_losses(found)
                        breakdown.append((kind, name, snr, found, perfect.intent(rec, audio, f"{kind} {snr}"),
                                          perfect.intent(rec, stream.audio, "clean")))

    print("\nper noise, SNR, detector and end of turn (recogniser where transcripts were made):")
    print(f"{'noise':6} {'SNR':>4} {'detector / end of turn / recogniser':36} {'cut':>6} {'cut|pause':>9} {'merged':>6} {'noise':>6}"
          f" {'missed':>6} {'close p50/p95 s':>15} {'transcript p50/p95 s':>20} {'intent':>6}")
    for kind, label, snr, f, _sec, _load in rows:
        lat = f"{f['lat50']:.2f}/{f['lat95']:.2f}" if f["lat50"] == f["lat50"] else "-"
        intent = f"{f['intent']:.0%}" if f["intent"] == f["intent"] else "-"
        print(f"{kind:6} {snr:4.0f} {label:36} {f['cut']:6.1%} {f['cut_paused']:9.1%} {f['merged']:6.1%} {f['opened']:6.1%}"
              f" {f['missed']:6.1%} {f['delay50']:7.2f}/{f['delay95']:.2f} {lat:>20} {intent:>6}")
    if acts:
        print("\nend of speech -> the quiz acts (s), the turns it acted on at once (a right answer, a question, a request)"
              " and those it held first (a wrong answer, not knowing, words it cannot read):")
        print(f"{'noise':6} {'SNR':>4} {'detector / end of turn / recogniser':36} {'at once: n':>10} {'p50/p95':>11}"
              f" {'held: n':>8} {'p50/p95':>11}")
        for kind, label, snr, now, later in acts:
            print(f"{kind:6} {snr:4.0f} {label:36} {len(now):10d} {pct(now, 50):5.2f}/{pct(now, 95):.2f}"
                  f" {len(later):8d} {pct(later, 50):5.2f}/{pct(later, 95):.2f}")
    if breakdown:
        n = len(stream.said)
        print(f"\nwhere intent was lost, of {n} said (the first of {len(LOSSES)} that applies; 'classifier': the words as said,"
              " written otherwise), and intent on utterances cut perfectly from the noisy and from the clean audio:")
        print(f"{'noise':6} {'SNR':>4} {'detector / end of turn / recogniser':36} {'lost':>5} "
              + " ".join(f"{why:>10}" for why in LOSSES) + f" {'cut perfectly':>13} {'clean':>6}")
        for kind, label, snr, found, noisy_cut, clean_cut in breakdown:
            counts = " ".join(f"{sum(loss.why == why for loss in found):10d}" for why in LOSSES)
            print(f"{kind:6} {snr:4.0f} {label:36} {len(found):5d} {counts} {noisy_cut:13.0%} {clean_cut:6.0%}")
    print(f"\n{load()}")
    print("targets: cut in two <= 5% of utterances with inner pauses up to 2 s; noise opened <= 2% of noise-only stretches at 10 dB;"
          " end of speech -> transcript p50 <= 0.5 s (tiny.en), <= 0.4 s (base); intent accuracy >= 90% at 10 dB")


if __name__ == "__main__":
    main()
