"""The ``[speech_out]`` table of a host config file."""

from __future__ import annotations

from typing import Annotated, Literal

from msgspec import Meta

from heedful.shared.config import Settings


class SpeechOutConfig(Settings, frozen=True, kw_only=True):
    """Which voice, and where its audio goes."""

    #: "piper" (a neural voice from the models directory) or "system": the PC's own voice
    #: through pyttsx3 (SAPI5 on Windows, untested there; espeak-ng on Linux).
    engine: Literal["piper", "system"] = "piper"
    #: A Piper voice in the models directory.
    voice: str = "en_US-joe-medium"
    #: With engine "system": a voice id of the system's (empty: the first for ``language``).
    system_voice: str = ""
    language: str = "en"
    #: "device" plays on the default sound device; "wav" writes one file per
    #: utterance (paced in real time, as if played); "auto" picks device when there is one.
    output: Literal["auto", "device", "wav"] = "auto"
    #: Where "wav" output goes (default: <data dir>/speech-out).
    wav_dir: str = ""
    #: Playback block: a stop is noticed within one block.
    block_ms: Annotated[int, Meta(ge=5, le=100)] = 20
    #: Speed: Piper's length scale (above 1 is slower, kinder for young children).
    length_scale: Annotated[float, Meta(gt=0.3, le=3)] = 1.0
    #: Requests kept waiting per priority; beyond that the oldest of that priority is dropped.
    queue_per_priority: Annotated[int, Meta(ge=1, le=100)] = 2
    #: A request that waited longer than this is not said (reported failed).
    say_ttl_sec: Annotated[float, Meta(gt=0, le=600)] = 30.0
    #: The longest say, in characters: a longer one is cut at the last sentence that fits.
    max_say_chars: Annotated[int, Meta(ge=40, le=2000)] = 400
    #: The longest say, in seconds of sound: cut off after that, whatever its length.
    max_say_sec: Annotated[float, Meta(ge=1, le=120)] = 30.0
