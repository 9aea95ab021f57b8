"""Voice activity: is there speech in this 32 ms window?

Two detectors behind one interface, each scoring windows of ``WINDOW``
samples (512 at 16 kHz, Silero's own size) from 0 (no speech) to 1:

- :class:`EnergyDetector`: loudness over an adaptive noise floor. Cheap, and
  fooled by anything loud: a fan close by, another child talking.
- :class:`SileroDetector`: Silero VAD v6 on onnxruntime (no torch), gated by a
  lower loudness bar so that a distant voice (the classroom behind the child)
  does not count as the child's.

Which one speech-in uses, and with which thresholds, comes from
``./run bench listening`` (see ``SpeechInConfig.detector``). Turning window
scores into utterances is :mod:`.turns`' job.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from pathlib import Path
from statistics import NormalDist
from typing import Protocol

import numpy as np

SAMPLE_RATE = 16000
#: Samples per scored window: Silero's fixed 512 at 16 kHz (32 ms).
WINDOW = 512
WINDOW_SEC = WINDOW / SAMPLE_RATE


@dataclass(frozen=True)
class Utterance:
    """A stretch of speech: its audio (float32, 16 kHz) and where it lies in the stream.

    ``closed`` is the stream position at which it was ended and ``why`` says
    what ended it: "finished" (the end-of-turn model heard a finished
    sentence), "silence" (the quiet ran out), "long" (the longest utterance
    allowed) or "end" (the stream ended).
    """

    audio: np.ndarray
    start: float
    end: float
    closed: float = 0.0
    why: str = "silence"
    #: (text, confidence) when the end-of-turn check already transcribed it, else None.
    heard: tuple[str, float] | None = None


def rms(window: np.ndarray) -> float:
    """Root mean square of float audio (0..1 full scale)."""
    return float(np.sqrt(np.mean(np.square(window, dtype=np.float64)))) if len(window) else 0.0


class Detector(Protocol):
    """Scores windows of ``WINDOW`` samples; stateful, one stream at a time."""

    name: str

    def score(self, window: np.ndarray) -> float:
        """Speech probability of the window, 0..1."""

    def reset(self) -> None:
        """Forget the stream so far (the robot talked over it)."""


class NoiseFloor:
    """The room's level, followed while nobody speaks (an exponential average of quiet windows)."""

    def __init__(self, floor: float = 0.003, follow: float = 0.05) -> None:
        self.level = floor
        self._follow = follow

    def update(self, level: float) -> None:
        self.level = (1 - self._follow) * self.level + self._follow * level


class EnergyDetector:
    """Speech is a window louder than ``factor`` times the noise floor (and than ``min_rms``)."""

    name = "energy"

    def __init__(self, factor: float = 3.0, min_rms: float = 0.01) -> None:
        self.factor = factor
        self.min_rms = min_rms
        self.floor = NoiseFloor()

    def threshold(self) -> float:
        return max(self.min_rms, self.floor.level * self.factor)

    def score(self, window: np.ndarray) -> float:
        level = rms(window)
        voiced = level > self.threshold()
        if not voiced:
            self.floor.update(level)
        return 1.0 if voiced else 0.0

    def reset(self) -> None:
        """The floor is the room's, not the stream's: it is kept."""


class RoomLevel:
    """The room's level under everything: a low percentile of the last few seconds' window levels.

    Unlike :class:`NoiseFloor`, it follows every window, speech included: in a
    room full of voices the floor is the babble, which Silero also calls
    speech, so a floor taken only from windows without speech would never rise
    to it. The child's words stand above the 20th percentile; the room sits on it.

    How loud the room gets (:attr:`loud`) is read from the same low half: a
    fan's level hardly moves, so its median is close to its 20th percentile,
    while the talk of a classroom rises and falls, and its median stands well
    above. Taking window levels as log-normal (as a room's are, roughly), the
    99th percentile lies ``TAIL`` times as far above the 20th as the median
    does, in log terms. The child's words, a minority of the last seconds,
    raise the top of the distribution, not its lower half.
    """

    #: (z of 99% - z of 20%) / (z of 50% - z of 20%) for a normal distribution of log levels.
    TAIL = (NormalDist().inv_cdf(0.99) - NormalDist().inv_cdf(0.20)) / (0 - NormalDist().inv_cdf(0.20))

    def __init__(self, seconds: float = 6.0, percentile: float = 20.0, initial: float = 0.003) -> None:
        self._levels: deque[float] = deque(maxlen=max(8, round(seconds / WINDOW_SEC)))
        self._percentile = percentile
        self.level = initial
        #: The room's median level over its ``percentile``-th (1: steady).
        self.spread = 1.0

    @property
    def known(self) -> bool:
        """Whether half a second of the room has been heard (before that, nothing opens)."""
        return len(self._levels) >= 16

    @property
    def loud(self) -> float:
        """The room's loud moments: the 99th percentile of its window levels, as the spread of its lower half puts it."""
        return self.level * self.spread ** self.TAIL

    def update(self, level: float) -> None:
        self._levels.append(level)
        if len(self._levels) >= 8:
            low, middle = np.percentile(self._levels, (self._percentile, 50))
            self.level = float(low)
            self.spread = float(middle / low) if low > 0 else 1.0


class SileroDetector:
    """Silero VAD (ONNX) with its recurrent state and 64 samples of context, as its authors run it.

    The model reads ``[64 samples of the previous window, 512 new]`` and a
    ``(2, 1, 128)`` state it returns updated; ``sr`` is the sample rate as an
    int64 scalar (snakers4/silero-vad ``utils_vad.OnnxWrapper``). Long
    non-speech drifts the state so that the next speech scores low; like
    Pipecat's analyser, the state is cleared every ``RESET_SEC`` of audio, but
    only inside a run of clearly quiet windows, never mid-word.

    Silero hears voices at any distance, and the children at the next table
    are voices too, so loudness over the room (:class:`RoomLevel`) decides
    with it, on two bars: a window opens an utterance only if it is
    ``open_factor`` times louder than the room's loud moments
    (:attr:`RoomLevel.loud`, and than ``min_rms``); one ``hold_factor`` times
    louder only keeps an open one going (its score is capped just under
    ``threshold``); a quieter one is not speech. The bars follow how uneven
    the room is: a fixed 2.5 times the room's 20th percentile kept the
    classroom's talk out (its windows reach 2.3 times it at the 99th
    percentile), but a fan, whose windows reach only 1.4 times it, then hid
    a third of a child's voiced windows at 10 dB and two thirds at 5 dB,
    where 61% of the answers were not heard at all (``./run bench listening
    --noise fan``). The room's loud moments are taken at most ``loudest``
    times its 20th percentile, where the bars are the fixed ones that kept
    the classroom out: in talk alone (no fan under it), the estimate rose to
    6 times and a child at 10 dB was missed half the time.
    """

    name = "silero"
    CONTEXT = 64
    RESET_SEC = 2.0
    RESET_BELOW = 0.1
    RESET_AFTER_LOW = 5

    def __init__(self, model: Path, *, threshold: float = 0.5, open_factor: float = 1.15, hold_factor: float = 1.0,
                 loudest: float = 2.2, min_rms: float = 0.005) -> None:
        import onnxruntime as ort

        options = ort.SessionOptions()
        # One thread: a window takes well under a millisecond, and speech-in shares the cores with Whisper.
        options.intra_op_num_threads = 1
        options.inter_op_num_threads = 1
        self._session = ort.InferenceSession(str(model), sess_options=options, providers=["CPUExecutionProvider"])
        self._sr = np.array(SAMPLE_RATE, dtype=np.int64)
        self.threshold = threshold
        self.open_factor = open_factor
        self.hold_factor = min(hold_factor, open_factor)
        self.loudest = loudest
        self.min_rms = min_rms
        self.room = RoomLevel()
        self.reset()

    def reset(self) -> None:
        self._state = np.zeros((2, 1, 128), np.float32)
        self._context = np.zeros((1, self.CONTEXT), np.float32)
        self._since_reset = 0
        self._low = 0

    def probability(self, window: np.ndarray) -> float:
        """The model's own speech probability for one window (no loudness gate)."""
        x = np.concatenate([self._context, window.astype(np.float32, copy=False).reshape(1, -1)], axis=1)
        out, self._state = self._session.run(None, {"input": x, "state": self._state, "sr": self._sr})
        self._context = x[:, -self.CONTEXT:]
        p = float(out[0, 0])
        self._since_reset += 1
        self._low = self._low + 1 if p < self.RESET_BELOW else 0
        if self._since_reset * WINDOW_SEC >= self.RESET_SEC and self._low >= self.RESET_AFTER_LOW:
            self._state = np.zeros((2, 1, 128), np.float32)
            self._context = np.zeros((1, self.CONTEXT), np.float32)
            self._since_reset = 0
        return p

    def score(self, window: np.ndarray) -> float:
        if len(window) != WINDOW:
            raise ValueError(f"Silero scores windows of {WINDOW} samples, not {len(window)}")
        p = self.probability(window)
        level = rms(window)
        opens, holds = self.bars()
        self.room.update(level)
        if level >= opens and self.room.known:
            return p
        if level >= holds:
            return min(p, self.threshold - 0.05)
        return 0.0

    def bars(self) -> tuple[float, float]:
        """The levels (RMS) from which a window opens an utterance and keeps one open, as the room is now."""
        loud = max(min(self.room.loud, self.loudest * self.room.level), self.min_rms / self.open_factor)
        return self.open_factor * loud, self.hold_factor * loud
