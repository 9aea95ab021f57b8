"""The robot's voice file: per trigger type, the situation line, example replies
and fallback phrases a teacher may edit (``quiz/voice/*.toml``).

It is decoded by msgspec (unknown keys and missing trigger types are errors)
and every reply is put through the output validator when the file loads, so a
teacher's slip is reported with the file, the trigger type and the line's place
(``quiz/voice/default.toml: $.no_answer.fallbacks[3]``), never said to a child.
"""

from __future__ import annotations

import functools
import re
from importlib import resources
from pathlib import Path
from typing import Annotated

import msgspec
from msgspec import Meta

from .config import load_toml
from .errors import ConfigError
from .messages import TRIGGER_TYPES
from .validation import validate

Line = Annotated[str, Meta(min_length=1, max_length=300)]
MIN_FALLBACKS = 10
MIN_EXAMPLES = 6
_DIGIT = re.compile(r"\d")


class Example(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One reply the robot might give, and the quiz topic it was said during."""

    topic: Line
    reply: Line


class TriggerVoice(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """What the robot knows about one trigger type."""

    situation: Line
    examples: Annotated[list[Example], Meta(min_length=MIN_EXAMPLES)]
    fallbacks: Annotated[list[Line], Meta(min_length=MIN_FALLBACKS)]


class SafeguardingVoice(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """Fixed lines for what must never get a hint (issue 27): caring lines that point a child
    in distress to a trusted grown-up, and kind answers to personal questions and secrets."""

    caring: Annotated[list[Line], Meta(min_length=1)]
    personal: Annotated[list[Line], Meta(min_length=1)]
    secret: Annotated[list[Line], Meta(min_length=1)]


class Voice(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """The whole file: one table per trigger type (and the safeguarding lines, optional:
    a file without them gets the shipped default's)."""

    name: Annotated[str, Meta(pattern=r"^[a-z0-9][a-z0-9_.-]{0,40}$")]
    hand_raised: TriggerVoice
    face_absent: TriggerVoice
    no_answer: TriggerVoice
    head_turned: TriggerVoice
    no_movement: TriggerVoice
    safeguarding: SafeguardingVoice | None = None

    def of(self, kind: str) -> TriggerVoice:
        """The table of one trigger type."""
        return getattr(self, kind)

    def fallbacks(self) -> dict[str, tuple[str, ...]]:
        """Fallback phrases per trigger type."""
        return {kind: tuple(self.of(kind).fallbacks) for kind in TRIGGER_TYPES}


def _check(voice: Voice, where: str) -> Voice:
    for kind in TRIGGER_TYPES:
        table = voice.of(kind)
        lines = [(f"examples[{i}].reply", e.reply) for i, e in enumerate(table.examples)]
        lines += [(f"fallbacks[{i}]", text) for i, text in enumerate(table.fallbacks)]
        seen: set[str] = set()
        for place, text in lines:
            field = f"{where}: $.{kind}.{place}"
            verdict = validate(text)
            if not verdict.ok:
                raise ConfigError(field, f"{text!r} cannot be said ({verdict.verdict} {verdict.detail})".strip())
            if _DIGIT.search(text):
                raise ConfigError(field, f"{text!r} has a digit; numbers come from the quiz, not from the voice file")
            if place.startswith("fallbacks"):
                if text in seen:
                    raise ConfigError(field, f"{text!r} is listed twice")
                seen.add(text)
    if voice.safeguarding is not None:
        for kind in ("caring", "personal", "secret"):
            for i, text in enumerate(getattr(voice.safeguarding, kind)):
                verdict = validate(text)
                if not verdict.ok or _DIGIT.search(text):
                    raise ConfigError(f"{where}: $.safeguarding.{kind}[{i}]", f"{text!r} cannot be said ({verdict.verdict} {verdict.detail})".strip())
    return voice


def load(path: Path) -> Voice:
    """Load and check a voice file; raises ``ConfigError`` naming the file and the field."""
    return _check(load_toml(path, Voice, "voice file"), str(path))


@functools.cache
def builtin(name: str = "default") -> Voice:
    """A voice file shipped in ``quiz/voice/`` (data only: no quiz code is imported)."""
    with resources.as_file(resources.files("heedful.quiz") / "voice" / f"{name}.toml") as path:
        return load(path)


def resolve(name_or_path: str) -> Voice:
    """A shipped voice by name (empty: the default), or a voice file by path."""
    if not name_or_path:
        return builtin()
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        return load(path)
    return builtin(name_or_path)
