"""Utterances out of scored windows, and when the child has finished: the end of a turn.

:class:`Segmenter` opens an utterance on speech and closes it after a pause.
How long a pause is enough is the end-of-turn question:

- without a model, a fixed ``end_silence_sec`` of quiet (1.3 s), which keeps a
  child who stops to think in one piece but makes one who has finished wait;
- with :class:`SmartTurn`, after ``pause_sec`` of quiet (0.2 s) the model hears
  the utterance so far and says whether it is finished. Finished ("Fifty
  six."): closed at once. Unfinished ("Is it more than... um"): waited for, up
  to ``max_pause_sec`` of quiet; when the child speaks again the model is
  asked again at the next pause;
- with :class:`SmartTurnAndWords`, the recogniser also
  reads the words where the model says finished, and words that cannot end a
  sentence ("than", "it's", "um", "let me think", "I need", "How do I", "Four
  times six"), a child counting aloud ("Ten, eleven") or words the quiz cannot
  read yet from little of the child's voice make it wait, to ``max_pause_sec``
  (a round number said alone, to ``again_after_sec``); the transcript made
  there is the one the quiz gets, also when the wait runs out.

Pure and clocked by the audio itself: a test feeds windows and reads utterances.
"""

from __future__ import annotations

import logging
import re
import time
from collections import deque
from concurrent.futures import Future, ThreadPoolExecutor
from pathlib import Path
from typing import TYPE_CHECKING, Protocol

import numpy as np

from heedful.shared.fillers import FILLER_WORDS, HESITATIONS
from heedful.shared.numbers import SCALES, TENS, UNITS, numbers

from .vad import SAMPLE_RATE, WINDOW, WINDOW_SEC, Detector, EnergyDetector, SileroDetector, Utterance

if TYPE_CHECKING:
    from .config import SpeechInConfig
    from .recognizers import Recognizer

log = logging.getLogger(__name__)


class EndOfTurn(Protocol):
    """Hears whether an utterance is finished."""

    name: str
    #: Whether it reads the words: then ``heard`` None means "no words read yet in this pause", and a stretch
    #: with too little voice to judge by its sound may be judged by its words (:meth:`Segmenter._one_number`).
    #: Without (Smart Turn alone), ``heard`` is always None.
    reads_words: bool
    #: (text, confidence) of the audio last judged finished, else None.
    heard: tuple[str, float] | None
    #: After an "unfinished" verdict: ask again after this much quiet in the same pause (0: not again).
    ask_again_after: float

    def prepare(self, words: np.ndarray, quiet: float) -> None:
        """The child has been quiet ``quiet`` s: a head start on ``words`` (the utterance, its long pauses shortened)."""

    def forget(self) -> None:
        """The child spoke again, or the utterance ended: what was prepared or read for this pause is stale."""

    def finished(self, audio: np.ndarray, since: int = 0, words: np.ndarray | None = None, quiet: float = 0.0,
                 spoken: float = 0.0, voiced: float = 0.0) -> float:
        """P(the speaker has finished) for an utterance so far (float32, 16 kHz).

        ``since`` is the sample from which the voice is to be judged: after an
        "unfinished", Pipecat's analyser judges only what came after it (the
        model, trained on single stretches of speech, hears a long pause inside
        one as unfinished), while the words are read from the start.
        ``words`` is the same utterance with its long pauses shortened (see
        :meth:`Segmenter.audio`), for a check that reads the words; ``quiet``
        the seconds of quiet after it so far; ``spoken`` the seconds from its
        first voiced window to its last (0: not known); ``voiced`` the seconds
        of its windows voiced over the room (the child's own voice; 0: not known).
        """


class SmartTurn:
    """Pipecat's Smart Turn v3 on onnxruntime: the last 8 s of an utterance in, P(finished) out.

    The model's contract (pipecat ``local_smart_turn_v3.py``): 16 kHz audio,
    the last 8 s kept, zero-padded at the front to 8 s; zero-mean,
    unit-variance normalised; Whisper's 80-bin log-mel features, 800 frames,
    as ``input_features`` of shape (1, 80, 800); one sigmoid output.
    The features are faster-whisper's own numpy extractor (the same as
    transformers' and Pipecat's numpy copy, to float32 rounding).
    """

    name = "smart-turn"
    SECONDS = 8
    reads_words = False
    heard = None
    ask_again_after = 0.0

    def __init__(self, model: Path, threads: int = 1) -> None:
        import onnxruntime as ort
        from faster_whisper.feature_extractor import FeatureExtractor

        options = ort.SessionOptions()
        options.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        options.graph_optimization_level = ort.GraphOptimizationLevel.ORT_ENABLE_ALL
        self._session = ort.InferenceSession(str(model), sess_options=options, providers=["CPUExecutionProvider"])
        self._features = FeatureExtractor(feature_size=80, chunk_length=self.SECONDS)
        #: Seconds the last call took (features and model), for the log and the benchmark.
        self.last_sec = 0.0
        self.finished(np.zeros(SAMPLE_RATE, np.float32))  # first-run allocations at start-up, not on the child's words

    def features(self, audio: np.ndarray) -> np.ndarray:
        """The (1, 80, 800) input for ``audio``."""
        n = self.SECONDS * SAMPLE_RATE
        audio = audio[-n:].astype(np.float32)
        x = np.zeros(n, np.float32)
        x[n - len(audio):] = audio
        x = (x - x.mean()) / np.sqrt(x.var() + 1e-7)
        return self._features(x, padding=0)[None, :, :800].astype(np.float32)

    def prepare(self, words: np.ndarray, quiet: float) -> None:
        """The sound alone is judged, when asked: nothing to start early."""

    def forget(self) -> None:
        """Nothing kept between pauses."""

    def finished(self, audio: np.ndarray, since: int = 0, words: np.ndarray | None = None, quiet: float = 0.0,
                 spoken: float = 0.0, voiced: float = 0.0) -> float:
        start = time.perf_counter()
        out = self._session.run(None, {"input_features": self.features(audio[since:])})[0]
        self.last_sec = time.perf_counter() - start
        return float(np.asarray(out).reshape(-1)[0])


#: Words an English sentence does not end on, and a child's "still thinking": stopping after
#: one of them ("Is it more than...", "It's, um...", "Let me think") is a pause, not an end.
#: "no" and "actually" start a correction ("Twelve, no... thirteen").
UNFINISHED = re.compile(
    rf"\b({HESITATIONS}|the|a|an|and|or|but|so|if|because|then|is|are|was|it'?s|that'?s|than|of|to|for|by|with"
    r"|from|in|into|on|at|about|between|times|plus|minus|divided|multiplied|add|take|equals"
    r"|let me think|i think it'?s|wait|hold on|i mean|no|actually"
    # A sentence broken off before its verb or its object: a subject with no verb yet ("How do I...",
    # "Can we..."), a question word with only its helper ("What does..."), a modal with no verb ("It
    # could be..."), a verb with nothing after it ("I need...", "Give me...", "I think it...").
    r"|i|we|they|he|she|(could|might|would|should|must|may|will|can) be|let'?s|(can|could|will|would) you"
    r"|(what|how|why|where|when|who|which) (do|does|did|can|could|would|should|will)"
    r"|(i|we)( really| just| still)? (need|want|think|guess|reckon|have|got|get|'?d say|would say|will say)"
    r"|let me|give me|(?<!you )(tell|show) me|i think (it|that|the answer)"
    # A request opened on a verb that needs what it asks for ("Can you say...", "Could you speak...", "Can you
    # go... slower please?"): tiny.en writes "Can you say?" at the pause, and the quiz reads a question.
    r"|(can|could|will|would) you( please)? (say|read|speak|talk|go|do|give)"
    # A helper verb with its verb still to come: "I really don't...", "It doesn't...".
    r"|(i|you|we|it|that)( really| just| still)? (don'?t|doesn'?t|didn'?t|can'?t|won'?t|haven'?t)"
    # A hedge with nothing after it ("I think, maybe..."), a decimal point with no digits yet ("Two
    # point..."), and a child saying they are still working it out ("Hang on", "Let me see").
    r"|maybe|probably|perhaps|like|point|hang on|let me (see|count|work it out)|one (sec|second|moment)"
    r"|(just|wait) a (sec|second|minute|moment)|(i'?m |i am )?(still )?thinking"
    r")\W*$"
    # Whisper writes a voice that trails off with a comma, a dash or dots ("Fifty,", "I think it's...").
    r"|(,|-|\.\.\.|…)\s*$"
)
#: A question's opening and nothing else, said once or again, after a filler: "Is it...", "Hmm, is it",
#: "Is it, is it" (tiny.en writes a "hmm" as "M"). The fillers are the quiz's. Only a helper that opens
#: a question: "do it", "do that" are an instruction, whole.
_QUESTION_OPENING = re.compile(rf"^((h?m|{FILLER_WORDS}|and|like)\b[\s,.!?…-]*)*"
                               r"((is|are|was|can|could|does|did) (it|this|that|the answer)\b[\s,.?…-]*)+$")
_TRAILING_OFF = re.compile(r"(,|-|\.\.\.|…)\s*$")
#: "... what the question was.", "I don't know where it is.": a clause opened by a question word
#: ends on its verb, so "was" or "is" there ends the sentence (alone, "Twelve plus five is" does not).
#: So does a question word's question with its helper and subject: "What do I get?", "How many sweets do we need?"
#: (alone, "I get", "We need" do not).
_CLAUSE_ENDS_ON_VERB = re.compile(r"\b(what|where|who|which|how (much|many|big|long|old))\b"
                                  r"((\s+[\w']+)+\s+(is|are|was|were)|((\s+[\w']+)*\s+(do|does|did|can|could|will|would|should)"
                                  r"\s+(i|we|you|they)(\s+(really|just|still))?\s+(need|want|think|guess|reckon|have|got|get)))\W*$")
_NUMBER = rf"(\d+(\.\d+)?|(?:(?:{'|'.join(sorted({*UNITS, *TENS, *SCALES}, key=len, reverse=True))})[\s-]*)+)"
#: A sum said over with no result yet ("Four times six.", "Twelve plus five", or as tiny.en hears
#: it, "Well, plus five."): the child is working it out aloud; the result comes after the pause.
#: A question ("Four times six?") is a whole turn.
#: A part of a number said with no result yet ("Half of sixty...", "Three quarters of forty") is one too.
_SUM_SO_FAR = re.compile(rf"\b(times|plus|minus|divided by|multiplied by|take away|add"
                         rf"|(half|halves|thirds?|quarters?|fifths?|tenths?) of)[\s,]+{_NUMBER}\s*[.!]?\s*$")
#: A child who said they would count ("Let me count. Ten, eleven...") is counting while numbers come.
_COUNTING = re.compile(rf"\b(let me|i'?ll|i will|i'?m going to|i need to) count\b[^?]*{_NUMBER}[\s,.!…-]*$")


#: A question whose preposition stands at its end, as English puts it: "What's the sign with two lines for?",
#: "Which one do I take away from?", "What is it made of?". Written with its question mark (Whisper's ear for the
#: voice rising to an end), it is whole; "Is it more than?" (no question word) and "What is ten divided by?" are not.
_STRANDED = re.compile(r"\b(what|which|who|whom|where)\b[^?]*\b(for|from|with|about|of|on|in|into|to|at"
                       r"|(?<!divided )(?<!multiplied )by)\?\s*$")
#: A preposition whose object is the number still to come, not the question word: a part or a lot of something ("What is a
#: quarter of?", "What's half of?", "What is ten lots of?"), or a sum waiting for its number ("What do you get if you
#: take six away from?", "What is the answer to?", "What do I times it with?"). The child is thinking of the number.
_OF_A_NUMBER = re.compile(r"\b(half|halves|quarters?|thirds?|fifths?|sixths?|eighths?|tenths?|hundredths?|lots|groups|sets|double"
                          r"|twice|percent|per cent|(take|took|taking) \w+( \w+)? away|answer|total|sum|times it|times them"
                          r"|multiply it|divide it|share it) (of|from|to|with|by|into|between)\?\s*$")
#: An answer with a hedge after it: "Twenty seven, maybe.", "Twenty five, I think.", "Fifteen, I'm pretty sure.". The
#: hedge alone ("Maybe...", "I think") is a start; after a number and ended with a stop, it is the answer's end.
_HEDGED_ANSWER = re.compile(rf"{_NUMBER}[\s,]+(maybe|probably|perhaps|i think|i guess|i reckon|i'?m (pretty |quite )?sure)"
                            r"\s*(?<![.…])[.!?]\s*$")


def unfinished(said: str) -> bool:
    """Whether a transcript so far (lower case) cannot end the child's turn: the words check waits on it to the bound."""
    if not said:
        return True
    if _CLAUSE_ENDS_ON_VERB.search(said) or (_STRANDED.search(said) and not _OF_A_NUMBER.search(said)) \
            or _HEDGED_ANSWER.search(said):
        return bool(_TRAILING_OFF.search(said))
    # A child counting aloud ("Ten, eleven...") is working the answer out.
    return bool(UNFINISHED.search(said) or _QUESTION_OPENING.match(said) or _SUM_SO_FAR.search(said) or _COUNTING.search(said)
                or counting_on(said))


#: Number words a number can go on from ("Fifty... six", "A hundred... and twenty"), and a part that
#: can go on to what it is a part of ("Three quarters... of forty"): an utterance ending on one is
#: asked again after ``again_after_sec`` of quiet rather than closed at once.
GOES_ON = re.compile(r"\b(twenty|thirty|forty|fifty|sixty|seventy|eighty|ninety|hundred|thousand|[2-9]0|[1-9]00"
                     r"|half|halves|thirds|quarters)\W*$")
#: A number and nothing else, but fillers and "it's" ("Fifty.", "Um, three quarters.", "It's a hundred"): a child
#: building a number may go on from it; in a sentence ("My answer is eighty.") it ends it.
_NUMBER_WORDS = "|".join(sorted({*UNITS, *TENS, *SCALES, "and", "a", "half", "halves", "thirds", "quarters"}, key=len, reverse=True))
BARE_NUMBER = re.compile(rf"^(?:\b(?:{FILLER_WORDS}|it'?s|it is|\d+|{_NUMBER_WORDS})\b|[\s,;.!?…-])+$")
#: The numbers at the end of what was said, with the pause marks between them ("... 10, 11.", "ten eleven").
_NUMBERS_AT_END = re.compile(
    rf"(?:\b(?:\d+|{'|'.join(sorted({*UNITS, *TENS, *SCALES, 'and', 'a'}, key=len, reverse=True))})\b|[\s,;.-])+$"
)


#: How much of the end of a transcript counting on reads: many more than the last two numbers and their
#: pauses. A bound, so a long run of marks ("...." from Whisper, or a hostile message) is not read over
#: again from every mark in it.
_TAIL_CHARS = 240


def _last_words(said: str) -> str:
    """The last :data:`_TAIL_CHARS` characters of ``said``, starting at a word."""
    if len(said) <= _TAIL_CHARS:
        return said
    cut = said[-_TAIL_CHARS:]
    return cut[cut.index(" ") + 1:] if " " in cut else cut


def counting_on(said: str) -> bool:
    """Whether ``said`` ends counting up ("Ten, eleven...", "Let me count. 10, 11."): the child may count on.

    Its last two numbers are whole and the second is one more than the first, with nothing but
    pauses between them; the quiz would read the last as the answer. A run with no marks is split as
    the quiz splits it, each number the longest: "twenty one twenty two" and "forty nine fifty" count
    on too, so the turn waits for the next number (to the bound, if none comes).
    """
    tail = _NUMBERS_AT_END.search(_last_words(said.lower()))
    if tail is None:
        return False
    stretches = [part for part in re.split(r"[,;]|\.(?!\d)", tail.group()) if part.strip()]
    if len(stretches) >= 2:  # "21, 22": each stretch one number
        values = [numbers(part) for part in stretches[-2:]]
        if any(len(v) != 1 for v in values):
            return False
        last = [v[0] for v in values]
    else:  # "10 11", written without marks
        last = numbers(tail.group())[-2:]
    return len(last) == 2 and all(v.denominator == 1 for v in last) and last[1] - last[0] == 1


class SmartTurnAndWords:
    """Smart Turn and the words: finished only if the voice sounds finished and the words end a sentence.

    Smart Turn hears the melody of a sentence; Piper's voice, and a child's,
    can sound finished after "Is it more than". While the model listens, the
    recogniser writes the utterance down (on a second thread: both libraries
    let go of the GIL, so on two cores the transcript costs no extra wait) and
    :data:`UNFINISHED` reads its last words. The transcript is kept
    (``heard``), so an utterance closed here is not transcribed twice: the
    words the quiz gets are the ones that ended the turn. Without a model
    (``smart_turn=None``, "words") the words alone decide.
    """

    reads_words = True

    def __init__(self, smart_turn: SmartTurn | None, recognizer: Recognizer, again_after_sec: float = 2.5,
                 little_voice_sec: float = 0.5) -> None:
        self.smart_turn = smart_turn
        self.recognizer = recognizer
        self.name = "words" if smart_turn is None else "smart-turn+words"
        #: Quiet after which a pause is judged again when its words may go on ("fifty...") or mean nothing yet.
        self.again_after_sec = again_after_sec
        #: Less of the child's voice than this (windows over the room's level) is a start: words that mean nothing yet
        #: or a number that may go on are heard out. From more, they end the turn unless they cannot end a sentence.
        self.little_voice_sec = little_voice_sec
        #: (text, confidence) of the audio last judged finished, else None.
        self.heard: tuple[str, float] | None = None
        #: When the last verdict was "unfinished" for now: ask again after this much quiet (else 0).
        self.ask_again_after = 0.0
        #: The wait the last verdict added after the pause had lasted long enough to ask, were the
        #: audio coming in real time: the recogniser's time less the head start :meth:`prepare`
        #: gave it, or Smart Turn's, whichever is longer (for the log and the benchmark).
        self.last_sec = 0.0
        self._writer = ThreadPoolExecutor(1, thread_name_prefix="speech-in-words")
        self._prepared: tuple[Future[tuple[str, float, float]], float] | None = None
        self._written: tuple[str, float] | None = None  # this pause's words, once read

    def _write(self, audio: np.ndarray) -> tuple[str, float, float]:
        start = time.perf_counter()
        text, confidence = self.recognizer.transcribe(audio)
        return text, confidence, time.perf_counter() - start

    def prepare(self, words: np.ndarray, quiet: float) -> None:
        """The child has been quiet ``quiet`` s: start writing ``words`` down, to be ready when asked."""
        self._prepared = (self._writer.submit(self._write, words), quiet)

    def forget(self) -> None:
        """The child spoke again: the words prepared or read for this pause are stale."""
        self._prepared, self._written, self.heard = None, None, None

    def finished(self, audio: np.ndarray, since: int = 0, words: np.ndarray | None = None, quiet: float = 0.0,
                 spoken: float = 0.0, voiced: float = 0.0) -> float:
        from heedful.quiz.intent import classify

        from .recognizers import normalise

        self.heard, self.ask_again_after = None, 0.0
        start = time.perf_counter()
        if self._written is None:  # asked again in the same pause: the words are the same
            written, head = self._prepared or (self._writer.submit(self._write, audio if words is None else words), quiet)
            self._prepared = None
        p = 1.0 if self.smart_turn is None else self.smart_turn.finished(audio, since)
        model_sec = time.perf_counter() - start
        if self._written is None:
            text, confidence, took = written.result()
            self._written = (normalise(text), confidence)
            self.last_sec = max(model_sec, took - (quiet - head))
        else:
            self.last_sec = model_sec
        if p < 0.5:
            return p
        self.heard = self._written
        said = self.heard[0].lower()
        if unfinished(said) or too_many_words(said, spoken):
            return 0.0
        # Words that mean nothing yet to the quiz ("Maybe", "I really don't": a child who has finished has said an
        # answer, a question or a request) are heard out when they come from little of the child's voice: a first
        # word or a filler before a thinking pause ("Um," "Oh,"), which babble makes the room's words ("Thank you.",
        # "Let's go."). From more voice they are what the child said, a sentence misheard ("I think it, um, not point
        # seven five."): heard out, the child waited 3 s for nothing, and the quiz's own patience holds words it
        # cannot read and reads with them what the child says next. A number that may go on ("Fifty...", "Three
        # quarters...") is heard out a little longer when it is all that was said; one ending a sentence ("My answer
        # is eighty.", "Is it more than forty?") is whole (issue 28, round 12).
        if voiced < self.little_voice_sec and classify(said).kind == "unclear":
            return 0.0  # to the bound: heard out 1 s only, "Hmm... I really don't... know this one" was cut
        if quiet < self.again_after_sec and GOES_ON.search(said) and BARE_NUMBER.match(said):
            self.ask_again_after = self.again_after_sec
            return 0.0
        return p


#: The most words of an answer kept from less voice than ``min_speech_sec`` ("It's sixty.", "Thirty five.").
SHORT_ANSWER_WORDS = 3

#: The most words a child says in a second of voice, and a few more for the start (a child says two or three a second).
WORDS_PER_SEC, WORDS_EXTRA = 5.0, 2


def too_many_words(said: str, spoken: float) -> bool:
    """Whether ``said`` has more words than ``spoken`` seconds of voice can hold: Whisper writing the talk behind the
    child as words ("And, I like it all." for 0.12 s of a child's "um" in babble, "So, my ten." for a "hmm"). Such a
    turn is heard out as an unfinished one is: the child's next words are read with it. 0 s: not known, never."""
    return spoken > 0 and len(re.findall(r"[a-z0-9']+", said)) > WORDS_EXTRA + WORDS_PER_SEC * spoken


def voice_changes(opened: float | None, now: float | None, closed: list[Utterance]) -> list[tuple[str, float]]:
    """What became of the voice over one block: ("dropped", start) for the utterance open before it (its voice
    from ``opened``) if it ended with none of ``closed`` (the block's completed utterances) its own, and
    ("started", start) for one open now (from ``now``, :attr:`Segmenter.open_since`) that was not before."""
    out: list[tuple[str, float]] = []
    if opened is not None and now != opened and all(u.start != opened for u in closed):
        out.append(("dropped", opened))  # a cough, a door, or the robot began talking
    if now is not None and now != opened:
        out.append(("started", now))
    return out


class Segmenter:
    """Finds utterances in a stream of blocks (any length), scoring 512-sample windows.

    A window scoring ``threshold`` or more is voiced; an utterance opens when
    ``start_windows`` of the last ``start_windows + 1`` windows are voiced,
    keeping ``pre_roll_sec`` of audio from before (the first consonant is
    quiet, and Smart Turn hears a finished sentence better with quiet before it).
    Inside one, a window counts as quiet below ``threshold - 0.15``
    (Silero's own hysteresis; the energy detector scores 0 or 1). An utterance
    with less than ``min_speech_sec`` of voiced windows is dropped: a cough, a
    door.

    The audio handed on (:meth:`audio`, ``Utterance.audio``) has each quiet
    stretch inside it longer than ``squeeze_above_sec`` shortened to
    ``squeeze_to_sec``: Whisper, on a child's "Let me think. ... It's eight.",
    wrote the first sentence and stopped at the pause, and in a noisy room it
    wrote the talk behind the child heard in the pause as the child's words.
    """

    def __init__(self, detector: Detector, *, end_of_turn: EndOfTurn | None = None, threshold: float = 0.5,
                 end_silence_sec: float = 1.3, pause_sec: float = 0.3, max_pause_sec: float = 3.0,
                 finished_above: float = 0.5, start_windows: int = 3, pre_roll_sec: float = 0.5,
                 min_speech_sec: float = 0.15, max_speech_sec: float = 15.0, tail_sec: float = 0.15,
                 squeeze_above_sec: float = 0.5, squeeze_to_sec: float = 0.3, prepare_sec: float = 0.1) -> None:
        self.detector = detector
        self.end_of_turn = end_of_turn
        self.threshold = threshold
        self.end_silence_sec = end_silence_sec
        self.pause_sec = pause_sec
        self.prepare_sec = min(prepare_sec, pause_sec)
        self.max_pause_sec = max_pause_sec
        self.finished_above = finished_above
        self.start_windows = start_windows
        self.min_speech_sec = min_speech_sec
        self.max_speech_sec = max_speech_sec
        self.tail_sec = tail_sec
        self.squeeze_above = max(1, round(squeeze_above_sec / WINDOW_SEC))
        self.squeeze_to = max(2, round(squeeze_to_sec / WINDOW_SEC))
        self.quiet_below = max(0.05, threshold - 0.15)
        self.position = 0.0  # seconds of stream scored so far
        #: The end-of-turn model's answers in this stream: (position, P(finished)), for the benchmark.
        self.verdicts: list[tuple[float, float]] = []
        self._pending = np.zeros(0, np.float32)
        self._pre: deque[np.ndarray] = deque(maxlen=max(1, round(pre_roll_sec / WINDOW_SEC)))
        self._recent: deque[bool] = deque(maxlen=start_windows + 1)
        self._speech: list[np.ndarray] = []
        self._quiet: list[bool] = []  # per window of ``_speech``: scored as quiet
        self._start = 0.0
        self._last_voiced = 0.0
        self._voiced_sec = 0.0
        self._asked = False
        self._again_at = 0.0  # quiet at which to ask the end of turn again in this pause (0: not again)
        self._prepared = False  # the end of turn was told to prepare for this pause
        self._pause_since = 0
        self._judge_from = 0  # the window from which the end-of-turn model hears the utterance
        self._run = 0  # voiced windows in a row

    @property
    def speaking(self) -> bool:
        """Whether an utterance is open."""
        return bool(self._speech)

    @property
    def open_since(self) -> float | None:
        """Where the open utterance's voice began (its ``Utterance.start`` once closed); None with none open."""
        return self._start if self._speech else None

    def feed(self, block: np.ndarray) -> list[Utterance]:
        """Add audio (float32, -1..1, 16 kHz); returns the utterances it completed."""
        self._pending = np.concatenate([self._pending, block.astype(np.float32, copy=False)])
        out: list[Utterance] = []
        while len(self._pending) >= WINDOW:
            window, self._pending = self._pending[:WINDOW], self._pending[WINDOW:]
            out += self._window(window)
        return out

    def _window(self, window: np.ndarray) -> list[Utterance]:
        score = self.detector.score(window)
        at, self.position = self.position, self.position + WINDOW_SEC
        if not self._speech:
            self._maybe_start(window, score, at)
            return []
        self._speech.append(window)
        self._quiet.append(score < self.quiet_below)
        if self.position - self._start >= self.max_speech_sec:
            return self._close("long")
        if score >= self.quiet_below:
            if score >= self.threshold:
                self._voiced_sec += WINDOW_SEC
            self._run += 1
            # One 32 ms window of voice inside a pause is a blip of the room, not the child
            # going on: only two in a row end the pause (a syllable is longer than that).
            if self._run >= 2 or self.position - self._last_voiced <= 2 * WINDOW_SEC:
                if self._asked:  # speaking again after an "unfinished": the model hears from here (and a little before)
                    self._judge_from = max(self._judge_from, len(self._speech) - 1 - self._pre.maxlen)
                self._last_voiced = self.position
                if self._asked or self._prepared:
                    self._forget()
                self._asked, self._again_at = False, 0.0
                return []
        else:
            self._run = 0
        quiet = self.position - self._last_voiced
        if self.end_of_turn is None:
            return self._close("silence") if quiet >= self.end_silence_sec else []
        if quiet >= self.max_pause_sec:
            return self._close("silence")
        short = self._voiced_sec < self.min_speech_sec
        if short and not self.end_of_turn.reads_words:
            # Too little voice to judge yet: at 10 dB a child's "Wait," or the "Why" of "Why is it twelve?" had
            # 0.16-0.19 s of windows over the room's level, and closing it after 0.2 s of quiet dropped it. It is
            # waited for as an unfinished turn is, to ``max_pause_sec``: a child's first word before a thinking pause
            # ("Fifty... fifty six") can be that short in a noisy room. With the words read, it may be kept (below).
            return []
        if not self._prepared and not self._asked and quiet >= self.prepare_sec:
            # Start writing the words down while the pause goes on: ready, or nearly, when the pause is long enough to judge.
            self._prepared = True
            self.end_of_turn.prepare(self.audio(), quiet)
        again = self._asked and 0 < self._again_at <= quiet
        if (quiet >= self.pause_sec and not self._asked) or again:
            if not again:  # the first question in this pause: the voice is judged from here
                self._pause_since = sum(len(w) for w in self._speech[:self._judge_from])
            self._asked = True
            p = self.end_of_turn.finished(np.concatenate(self._speech), self._pause_since, words=self.audio(), quiet=quiet,
                                          spoken=self._last_voiced - self._start, voiced=self._voiced_sec)
            self.verdicts.append((self.position, p))
            log.debug("end of turn: P(finished) %.2f after %.2f s of quiet", p, quiet)
            if p >= self.finished_above and (not short or self._one_number()):
                return self._close("finished", short_answer=short)
            # "Fifty..." may go on: the end of turn asks to hear the pause out a little longer.
            wait = self.end_of_turn.ask_again_after
            self._again_at = wait if wait > quiet else 0.0
            self._judge_from = len(self._speech)
        return []

    def _maybe_start(self, window: np.ndarray, score: float, at: float) -> None:
        """Before an utterance: start one once ``start_windows`` of the recent windows are voiced."""
        self._recent.append(score >= self.threshold)
        if sum(self._recent) < self.start_windows:
            self._pre.append(window)
            return
        # The utterance starts at the first voiced window of the run; its audio a little before.
        first = list(self._recent).index(True)
        self._start = at - (len(self._recent) - 1 - first) * WINDOW_SEC
        self._speech = [*self._pre, window]
        self._quiet = [True] * len(self._pre) + [False]
        self._last_voiced, self._voiced_sec, self._asked = self.position, WINDOW_SEC * self.start_windows, False
        self._again_at = 0.0
        self._judge_from, self._run = 0, self.start_windows
        self._recent.clear()
        self._pre.clear()

    def _forget(self) -> None:
        """The child spoke again (or the utterance ended): what the end of turn prepared for the pause is stale."""
        self._prepared = False
        if self.end_of_turn is not None:
            self.end_of_turn.forget()

    def _one_number(self) -> bool:
        """Whether the words read in this pause are an answer of one number and little else ("Thirty.", "It's sixty."):
        the one thing a child says in less voice than ``min_speech_sec`` over a loud room. At 10 dB babble a
        child's "Thirty.", "Fifty." or "Sixteen." had 3 windows (0.1 s) over the room's level and was dropped, so
        the answer was never heard (``./run bench listening``). The room's talk Whisper writes as words is rarely a
        lone number, and then only as loud as the child."""
        from heedful.quiz.intent import classify

        heard = None if self.end_of_turn is None else self.end_of_turn.heard
        if not heard or not heard[0]:
            return False
        said = heard[0].lower()
        return (classify(said).kind == "answer" and len(numbers(said)) == 1
                and len(re.findall(r"[a-z0-9']+", said)) <= SHORT_ANSWER_WORDS)

    def _close(self, why: str, short_answer: bool = False) -> list[Utterance]:
        """The open utterance, closed for ``why``; dropped with too little voice unless ``short_answer`` (its words one number)."""
        end = min(self.position, self._last_voiced + self.tail_sec)
        keep = max(1, len(self._speech) - round((self.position - end) / WINDOW_SEC))
        audio = self.audio(keep)
        voiced, start = self._voiced_sec, self._start
        # The words the end of turn read in this pause are the utterance's, also when the pause ran
        # out to the bound with nothing said since: written again from a slightly longer tail,
        # Whisper wrote other words ("I forgot what the question was." then "... what was last year was.").
        heard = None
        if self.end_of_turn is not None and (why == "finished" or (why == "silence" and self._asked)):
            heard = self.end_of_turn.heard
        self._speech, self._quiet, self._asked = [], [], False
        self._forget()
        self._recent.clear()
        if voiced < self.min_speech_sec and not short_answer:
            return []
        return [Utterance(audio, start, self._last_voiced, closed=self.position, why=why, heard=heard)]

    def audio(self, keep: int | None = None) -> np.ndarray:
        """The open utterance's first ``keep`` windows (all by default), its long inner pauses shortened.

        A pause keeps its first and last ``squeeze_to / 2`` windows; the quiet
        before the first voiced window and after the last is left as it is.
        """
        windows, quiet = self._speech[:keep], self._quiet[:keep]
        # One window of the room's noise inside a pause (as in ``_window``) does not end it.
        voiced = [n for n, q in enumerate(quiet)
                  if not q and ((n > 0 and not quiet[n - 1]) or (n + 1 < len(quiet) and not quiet[n + 1]))]
        if not voiced:
            return np.concatenate(windows)
        out: list[np.ndarray] = windows[:voiced[0]]
        half = self.squeeze_to // 2
        for a, b in zip(voiced, [*voiced[1:], None], strict=True):
            out.append(windows[a])
            end = len(windows) if b is None else b
            gap = windows[a + 1:end]
            if b is not None and len(gap) > self.squeeze_above:
                gap = gap[:half] + gap[-half:]
            out += gap
        return np.concatenate(out)

    def flush(self) -> list[Utterance]:
        """End the stream: an utterance still open is complete."""
        return self._close("end") if self._speech else []

    def reset(self) -> None:
        """Forget audio in progress (the robot started talking)."""
        self._speech, self._quiet, self._asked, self._pending = [], [], False, np.zeros(0, np.float32)
        self._forget()
        self._pre.clear()
        self._recent.clear()
        self.detector.reset()


def segmenter_for(config: SpeechInConfig, recognizer: Recognizer | None = None) -> Segmenter:
    """The detector, end-of-turn model and segmenter that ``config`` names, models loaded.

    ``recognizer`` reads the words for ``end_of_turn = "smart-turn+words"``.
    """
    from heedful.shared.errors import SpeechError
    from heedful.shared.models import model_path

    try:
        detector: Detector = (SileroDetector(model_path(config.vad_model), threshold=config.vad_threshold,
                                             open_factor=config.vad_open_factor, hold_factor=config.vad_hold_factor)
                              if config.detector == "silero" else EnergyDetector(config.vad_factor, config.vad_min_rms))
        end_of_turn: EndOfTurn | None = None
        if config.end_of_turn in ("smart-turn", "smart-turn+words"):
            end_of_turn = SmartTurn(model_path(config.turn_model))
        if config.end_of_turn in ("smart-turn+words", "words"):
            if recognizer is None:
                raise SpeechError(f"end_of_turn = \"{config.end_of_turn}\" needs the recogniser")
            end_of_turn = SmartTurnAndWords(end_of_turn, recognizer, again_after_sec=config.again_after_sec)
    except (OSError, RuntimeError) as exc:  # onnxruntime's load errors
        raise SpeechError(f"cannot load the voice activity or end-of-turn model: {exc}") from exc
    return Segmenter(detector, end_of_turn=end_of_turn, threshold=config.vad_threshold if config.detector == "silero" else 0.5,
                     end_silence_sec=config.end_silence_sec, pause_sec=config.pause_sec, max_pause_sec=config.max_pause_sec,
                     finished_above=config.finished_above, min_speech_sec=config.min_speech_sec,
                     max_speech_sec=config.max_speech_sec)
