"""The PC's own voice (the paper speaks through SAPI on Windows), behind Piper's interface.

pyttsx3 drives SAPI5 on Windows, NSSpeechSynthesizer on macOS and espeak-ng on
Linux. Each sentence is rendered to a private temporary WAV file by the
library's ``save_to_file`` and handed out as audio, so the same sinks play it
in blocks and a stop cuts it within one block, exactly as for Piper. Only the
robot's own synthesised voice is written, and the file is removed at once.
Tested here with espeak-ng; the Windows path is pyttsx3's own and untested.
A slower pace is asked of the voice as a lower rate. espeak-ng takes a new
rate through its command queue, so the synthesiser waits for the queue
(``espeak_Synchronize``) before it speaks: without that, the rate of the
sentence before, or none of the change, was heard.
"""

from __future__ import annotations

import contextlib
import io
import logging
import tempfile
import threading
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from heedful.shared.errors import SpeechError

from .synth import sentences

log = logging.getLogger(__name__)

#: pyttsx3's own default speaking rate, in words per minute.
BASE_RATE = 175


class SystemSynth:
    """The operating system's voice; ``chunks`` and ``sample_rate`` as :class:`PiperSynth`."""

    def __init__(self, voice: str = "", *, length_scale: float = 1.0, language: str = "en") -> None:
        try:
            import pyttsx3

            self._engine = pyttsx3.init()
        except (ImportError, RuntimeError, OSError) as exc:
            raise SpeechError(f"no system voice: {exc} (pip install pyttsx3; on Linux apt install espeak-ng)") from exc
        self._lock = threading.Lock()
        self._folder = Path(tempfile.mkdtemp(prefix="heedful-voice-"))
        self._length_scale = length_scale
        self._set("voice", self._pick(voice, language))
        self.sample_rate = 0
        list(self.chunks("Hello."))  # learn the voice's sample rate, and pay for the first synthesis now

    def _set(self, name: str, value: object) -> None:
        # The driver's own setter, at once: pyttsx3's engine.setProperty is queued behind
        # the event loop, and on espeak-ng a queued voice change then resets the rate.
        driver = getattr(getattr(self._engine, "proxy", None), "_driver", None)
        (driver if driver is not None else self._engine).setProperty(name, value)
        if type(driver).__module__.endswith(".espeak"):
            from pyttsx3.drivers import _espeak

            _espeak.Synchronize()  # the change is queued; let it take effect before the next sentence

    def _pick(self, wanted: str, language: str) -> str:
        voices = self._engine.getProperty("voices")
        ids = [v.id for v in voices]
        if wanted:
            if wanted not in ids:
                raise SpeechError(f"no system voice {wanted!r}; there are {', '.join(ids[:20])}")
            return wanted
        def tags(v: object) -> list[str]:
            return [str(getattr(v, "id", "")).lower(), *(str(x).lower() for x in (getattr(v, "languages", None) or []))]

        # The plainest voice of the language first ("en-us", "en"), then any of its variants ("en-029").
        for wanted_tag in (f"{language}-us", f"{language}-gb", language):
            for v in voices:
                if any(t == wanted_tag or t.endswith(f"/{wanted_tag}") for t in tags(v)):
                    return v.id
        for v in voices:
            if any(t.startswith(f"{language}-") or f"/{language}-" in t for t in tags(v)):
                return v.id
        return ids[0] if ids else ""

    def _render(self, text: str, pace: float) -> np.ndarray:
        import wave

        path = self._folder / "utterance.wav"
        with self._lock:
            self._set("rate", int(BASE_RATE / (self._length_scale * pace)))
            # pyttsx3's espeak driver prints a line for each file it saves.
            with contextlib.redirect_stdout(io.StringIO()):
                self._engine.save_to_file(text, str(path))
                self._engine.runAndWait()
            try:
                with wave.open(str(path)) as wav:
                    rate, width, channels = wav.getframerate(), wav.getsampwidth(), wav.getnchannels()
                    raw = wav.readframes(wav.getnframes())
            except (FileNotFoundError, wave.Error, EOFError) as exc:
                raise SpeechError(f"the system voice made no sound for {text[:40]!r}: {exc}") from exc
            finally:
                path.unlink(missing_ok=True)
        if width != 2:
            raise SpeechError(f"the system voice wrote {8 * width}-bit audio; 16-bit is read")
        self.sample_rate = rate
        audio = np.frombuffer(raw, "<i2").astype(np.float32) / 32768.0
        return audio.reshape(-1, channels).mean(axis=1) if channels > 1 else audio

    def chunks(self, text: str, pace: float = 1.0) -> Iterator[np.ndarray]:
        """float32 mono audio at ``sample_rate``, one array per sentence."""
        for sentence in sentences(text):
            audio = self._render(sentence, pace)
            if len(audio):
                yield audio
