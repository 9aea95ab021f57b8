"""Sound in 30 ms blocks of 16 kHz mono float32: the microphone or a WAV file.

Audio exists only in these blocks, in memory: it is never written or sent.
"""

from __future__ import annotations

import queue
import time
import wave
from collections.abc import Iterator
from pathlib import Path

import numpy as np
from scipy.signal import resample_poly

from heedful.shared.errors import ConfigError

from .vad import SAMPLE_RATE

BLOCK = SAMPLE_RATE * 30 // 1000


def to_16k(audio: np.ndarray, rate: int) -> np.ndarray:
    """Resample float audio to 16 kHz (polyphase: no aliasing into the speech band)."""
    if rate == SAMPLE_RATE:
        return audio.astype(np.float32)
    g = np.gcd(rate, SAMPLE_RATE)
    return resample_poly(audio, SAMPLE_RATE // g, rate // g).astype(np.float32)


def read_wav(path: Path) -> np.ndarray:
    """A WAV file as float32 mono at 16 kHz."""
    try:
        with wave.open(str(path)) as wav:
            rate, channels, width = wav.getframerate(), wav.getnchannels(), wav.getsampwidth()
            raw = wav.readframes(wav.getnframes())
    except (FileNotFoundError, wave.Error, EOFError) as exc:
        raise ConfigError("speech_in.path", f"{path}: {exc}") from exc
    if width != 2:
        raise ConfigError("speech_in.path", f"{path}: only 16-bit WAV is read")
    audio = np.frombuffer(raw, "<i2").astype(np.float32) / 32768.0
    if channels > 1:
        audio = audio.reshape(-1, channels).mean(axis=1)
    return to_16k(audio, rate)


def wav_blocks(path: Path, realtime: bool, tail_sec: float = 1.0) -> Iterator[np.ndarray]:
    """The file in blocks, then ``tail_sec`` of silence so the last utterance ends."""
    audio = np.concatenate([read_wav(path), np.zeros(int(tail_sec * SAMPLE_RATE), np.float32)])
    start = time.monotonic()
    for i in range(0, len(audio), BLOCK):
        if realtime:
            time.sleep(max(0.0, start + i / SAMPLE_RATE - time.monotonic()))
        yield audio[i:i + BLOCK]


def mic_blocks(stop) -> Iterator[np.ndarray]:  # noqa: ANN001 - threading.Event
    """The default input device, until ``stop``."""
    import sounddevice as sd

    blocks: queue.Queue[np.ndarray] = queue.Queue(maxsize=200)

    def on_audio(data: np.ndarray, _frames: int, _time: object, _status: object) -> None:
        try:
            blocks.put_nowait(data[:, 0].copy())
        except queue.Full:
            pass  # the recogniser fell behind: dropping old sound beats growing without bound

    with sd.InputStream(samplerate=SAMPLE_RATE, channels=1, dtype="float32", blocksize=BLOCK, callback=on_audio):
        while not stop.is_set():
            try:
                yield blocks.get(timeout=0.1)
            except queue.Empty:
                continue
