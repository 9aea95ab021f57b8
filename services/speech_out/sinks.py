"""Where the robot's voice goes: the default sound device, or WAV files.

Both play in blocks of ``block_ms`` and check ``stop`` between blocks, so a
stop (a hand went up) cuts the voice within one block. The WAV sink paces
itself in real time, so speech states carry the durations a speaker would.
Only the robot's own synthesised voice is ever written: never a recording.
"""

from __future__ import annotations

import logging
import threading
import time
import wave
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Protocol

import numpy as np

from heedful.shared.sessions import private_dir, private_write

log = logging.getLogger(__name__)


class Sink(Protocol):
    def play(self, chunks: Iterator[np.ndarray], sample_rate: int, stop: threading.Event,
             on_first_audio: Callable[[], None], name: str) -> bool:
        """Play until done (True) or stopped (False)."""


def _blocks(chunks: Iterator[np.ndarray], size: int) -> Iterator[np.ndarray]:
    for chunk in chunks:
        for start in range(0, len(chunk), size):
            yield chunk[start:start + size]


class WavSink:
    """Writes each utterance to ``<dir>/<name>.wav``, as fast as it would play."""

    def __init__(self, folder: Path, block_ms: int) -> None:
        self.folder = folder
        self.block_ms = block_ms
        private_dir(folder)

    def play(self, chunks: Iterator[np.ndarray], sample_rate: int, stop: threading.Event,
             on_first_audio: Callable[[], None], name: str) -> bool:
        size = sample_rate * self.block_ms // 1000
        path = self.folder / f"{name}.wav"
        with private_write(path) as file, wave.open(file, "wb") as out:
            out.setnchannels(1)
            out.setsampwidth(2)
            out.setframerate(sample_rate)
            clock: float | None = None
            for block in _blocks(chunks, size):
                if stop.is_set():
                    return False
                if clock is None:
                    clock = time.monotonic()
                    on_first_audio()
                out.writeframes((np.clip(block, -1, 1) * 32767).astype("<i2").tobytes())
                clock += len(block) / sample_rate
                if stop.wait(max(0.0, clock - time.monotonic())):
                    return False
        return not stop.is_set()


class DeviceSink:
    """The default sound device, through sounddevice."""

    def __init__(self, block_ms: int) -> None:
        import sounddevice  # noqa: F401 - fail here, at start-up, if there is no PortAudio

        self.block_ms = block_ms

    def play(self, chunks: Iterator[np.ndarray], sample_rate: int, stop: threading.Event,
             on_first_audio: Callable[[], None], name: str) -> bool:
        import sounddevice as sd

        size = sample_rate * self.block_ms // 1000
        first = True
        with sd.OutputStream(samplerate=sample_rate, channels=1, dtype="float32", blocksize=size) as stream:
            for block in _blocks(chunks, size):
                if stop.is_set():
                    stream.abort()
                    return False
                if first:
                    on_first_audio()
                    first = False
                stream.write(block.reshape(-1, 1))
        return not stop.is_set()


def has_output_device() -> bool:
    """Whether a default output device exists."""
    try:
        import sounddevice as sd

        sd.query_devices(kind="output")
        return True
    except Exception:  # noqa: BLE001 - PortAudio missing or no device: both mean "none"
        return False
