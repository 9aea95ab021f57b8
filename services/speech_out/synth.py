"""Piper text-to-speech, one sentence at a time, so playback starts after the
first sentence rather than after the whole text."""

from __future__ import annotations

import functools
import logging
import re
import threading
from collections.abc import Iterator
from typing import Protocol

import numpy as np

from heedful.shared.errors import SpeechError
from heedful.shared.models import model_path

log = logging.getLogger(__name__)

_SENTENCE = re.compile(r"(?<=[.!?])\s+")


class Synth(Protocol):
    """A voice: Piper, or the system's (``system_voice.py``)."""

    sample_rate: int

    def chunks(self, text: str, pace: float = 1.0) -> Iterator[np.ndarray]:
        """float32 mono audio at ``sample_rate``, one array per sentence."""


#: A sentence longer than this is synthesised in pieces (at commas, else between words), so that
#: its first sound never waits for the whole of it, and a stop never waits for a long synthesis.
MAX_PIECE = 160


def _pieces(sentence: str) -> list[str]:
    out: list[str] = []
    rest = sentence
    while len(rest) > MAX_PIECE:
        head = rest[:MAX_PIECE]
        cut = max(head.rfind(", "), head.rfind("; "))
        cut = cut + 1 if cut > MAX_PIECE // 3 else (head.rfind(" ") if " " in head else MAX_PIECE)
        out.append(rest[:cut].strip())
        rest = rest[cut:].strip()
    return [*out, rest] if rest else out


def sentences(text: str) -> list[str]:
    """Split text into sentences for synthesis (a very long one into pieces)."""
    return [piece for s in (part.strip() for part in _SENTENCE.split(text.strip())) if s for piece in _pieces(s) if piece]


class PiperSynth:
    """A Piper voice behind a lock (one ONNX session, used from one thread at a time)."""

    def __init__(self, voice: str, *, length_scale: float = 1.0, steady: bool = False) -> None:
        """``steady`` switches off Piper's sampled noise: the same text gives the same sound on every run (tests)."""
        try:
            from piper import PiperVoice, SynthesisConfig
        except ImportError as exc:
            raise SpeechError(f"piper-tts is not installed ({exc}): run ./run setup") from exc

        folder = model_path(voice)
        onnx = next(folder.glob("*.onnx"), None)
        if onnx is None:
            raise SpeechError(f"{folder} holds no .onnx voice: run `heedful models fetch --force {voice}`")
        self._voice = PiperVoice.load(onnx)
        noise = {"noise_scale": 0.0, "noise_w_scale": 0.0} if steady else {}
        self._config = SynthesisConfig(length_scale=length_scale, **noise)
        self._length_scale = length_scale
        self._make_config = functools.partial(SynthesisConfig, **noise)
        self._lock = threading.Lock()
        self.sample_rate = self._voice.config.sample_rate
        list(self.chunks("Hello."))  # the first synthesis is slow; pay for it at start-up

    def chunks(self, text: str, pace: float = 1.0) -> Iterator[np.ndarray]:
        """float32 mono audio at ``sample_rate``, one array per sentence, as each is made.

        ``pace`` above 1 speaks more slowly (Piper's length scale times ``pace``), for a child who asked.
        """
        config = self._config if pace == 1.0 else self._make_config(length_scale=self._length_scale * pace)
        for sentence in sentences(text):
            with self._lock:
                pieces = [c.audio_float_array for c in self._voice.synthesize(sentence, config)]
            if pieces:
                yield np.concatenate(pieces).astype(np.float32)
