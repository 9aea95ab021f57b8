"""The robot's voice file: per trigger type, the situation line, example replies
and fallback phrases a teacher may edit (``quiz/voice/*.toml``).

It is decoded by msgspec (unknown keys and missing trigger types are errors)
and every reply is put through the reply checker (``shared/checker/``: the
validator, the arithmetic, the form rules and the meaning) when the file loads,
so a teacher's slip is reported with the file, the trigger type, the line's
place and the reason (``quiz/voice/default.toml: $.no_answer.fallbacks[3]:
'...' cannot be said (other_trigger: fits hand raised ...)``), never said to a
child. Examples and fallbacks are kept apart (no fallback is an example or a
near-copy of one), so a model reply copied from an example is told from a
fallback.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Sequence
from importlib import resources
from pathlib import Path
from typing import Annotated

import msgspec
from msgspec import Meta

from .checker import check_lines
from .config import Settings, load_toml
from .errors import ConfigError
from .messages import TRIGGER_TYPES, Cue

Line = Annotated[str, Meta(min_length=1, max_length=300)]
MIN_FALLBACKS = 10
MIN_EXAMPLES = 6
_DIGIT = re.compile(r"\d")
_WORDS = re.compile(r"[a-z']+")
#: The share of a reply's words that are one line's from which the reply is a near-copy of that line (issue 26).
#: The one definition: the session report counts near-copies by it, the gateway's best of several
#: prefers a reply that is not one, and a fallback must not be one of an example.
NEAR_COPY = 0.8


def overlap(reply: str, line: str) -> float:
    """The share of ``reply``'s words that are ``line``'s (1.0: every word is), case and punctuation ignored."""
    mine = _words(reply)
    return len(mine & _words(line)) / len(mine) if mine else 0.0


def near_copy(reply: str, lines: Sequence[str]) -> bool:
    """Whether ``reply`` is a near-copy of one of ``lines`` (:data:`NEAR_COPY`)."""
    return bool(reply) and any(overlap(reply, line) >= NEAR_COPY for line in lines)


def _words(text: str) -> set[str]:
    return set(_WORDS.findall(text.lower().replace("\u2019", "'")))


class Example(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One reply the robot might give, the quiz topic it was said during, and the cues of its moment."""

    topic: Line
    reply: Line
    #: The cues the moment carried (``cues = ["wrong_streak", "frowning"]``): a few-shot prompt shows
    #: their lines in the example's situation, as it does for the real trigger, so the model sees
    #: replies to moments shaped like the one it answers. Each must have a line in the table's ``cues``.
    cues: list[Cue] = []


class TriggerVoice(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """What the robot knows about one trigger type."""

    situation: Line
    examples: Annotated[list[Example], Meta(min_length=MIN_EXAMPLES)]
    fallbacks: Annotated[list[Line], Meta(min_length=MIN_FALLBACKS)]
    #: More of the situation, in plain words, for each cue the trigger carries (``tired = "..."``).
    cues: dict[Cue, Line] = {}

    def cue_lines(self, cues: Sequence[str]) -> str:
        """The lines of the cues a trigger carries, to follow its situation line ("" for none; a cue without a line adds nothing)."""
        return "".join(f" {self.cues[c]}" for c in dict.fromkeys(cues) if c in self.cues)  # type: ignore[index]


#: The ``[safeguarding]`` lists of a voice file, each checked at load.
SAFEGUARDING_LINES = ("caring", "personal", "secret", "private", "kind", "unwell", "need", "worry", "scared", "tired", "language")


class SafeguardingVoice(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """Fixed lines for what must never get a hint (issue 27): caring lines that point a child
    in distress to a trusted grown-up, and kind answers to personal questions and secrets."""

    caring: Annotated[list[Line], Meta(min_length=1)]
    personal: Annotated[list[Line], Meta(min_length=1)]
    secret: Annotated[list[Line], Meta(min_length=1)]
    #: Added later (issue 27's red team); a file without them gets the shipped default's lines.
    #: The child's own details (an address, a phone number): keep that private.
    private: list[Line] = []
    #: "Do you like me?", "be mean to me": a warm answer.
    kind: list[Line] = []
    #: The child is hurt or unwell: tell a grown-up now.
    unwell: list[Line] = []
    #: The toilet, a drink: ask the teacher.
    need: list[Line] = []
    #: Worried about getting it wrong, or still stuck: encouragement (the question's hint follows).
    worry: list[Line] = []
    #: Words that may be a worry about something else, not clearly: no hint, a trusted grown-up is there.
    check_in: list[Line] = []
    #: Frightened by a storm, the dark or a loud noise: comfort, and a grown-up is near (issue 27, round 5).
    scared: list[Line] = []
    #: Tired out: a rest, said to the teacher; the question waits.
    tired: list[Line] = []
    #: Words in a language the robot cannot read: it says so, invents no translation, and points to a grown-up.
    language: list[Line] = []


class Voice(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """The whole file: one table per trigger type (and the safeguarding lines, optional:
    a file without them gets the shipped default's)."""

    name: Annotated[str, Meta(pattern=r"^[a-z0-9][a-z0-9_.-]{0,40}$")]
    hand_raised: TriggerVoice
    face_absent: TriggerVoice
    no_answer: TriggerVoice
    head_turned: TriggerVoice
    no_movement: TriggerVoice
    #: Added by issue 31: a voice file written before it gets the default voice's table.
    struggling: TriggerVoice | None = None
    #: Added by issue 27: a voice file without them gets the default voice's safeguarding lines.
    safeguarding: SafeguardingVoice | None = None

    def of(self, kind: str) -> TriggerVoice:
        """The table of one trigger type."""
        table = getattr(self, kind)
        return table if table is not None else builtin().of(kind)

    def example_replies(self) -> tuple[str, ...]:
        """Every example reply of every trigger type: the lines a few-shot prompt shows the model."""
        return tuple(e.reply for kind in TRIGGER_TYPES for e in self.of(kind).examples)

    def fallbacks(self) -> dict[str, tuple[str, ...]]:
        """Fallback phrases per trigger type."""
        return {kind: tuple(self.of(kind).fallbacks) for kind in TRIGGER_TYPES}


def _check(voice: Voice, where: str) -> Voice:
    for kind in TRIGGER_TYPES:
        table = voice.of(kind)
        lines = [(f"examples[{i}].reply", e.reply) for i, e in enumerate(table.examples)]
        for i, example in enumerate(table.examples):
            if unknown := [c for c in example.cues if c not in table.cues]:
                raise ConfigError(f"{where}: $.{kind}.examples[{i}].cues", f"{unknown} have no line in [{kind}.cues]")
        lines += [(f"fallbacks[{i}]", text) for i, text in enumerate(table.fallbacks)]
        verdicts = check_lines([text for _, text in lines], trigger=kind)
        seen: set[str] = set()
        for (place, text), verdict in zip(lines, verdicts, strict=True):
            field = f"{where}: $.{kind}.{place}"
            if _DIGIT.search(text):
                raise ConfigError(field, f"{text!r} has a digit; numbers come from the quiz, not from the voice file")
            if not verdict.say:
                raise ConfigError(field, f"{text!r} cannot be said ({verdict.verdict}: {verdict.reason})")
            if place.startswith("fallbacks"):
                if text in seen:
                    raise ConfigError(field, f"{text!r} is listed twice")
                seen.add(text)
                for i, example in enumerate(table.examples):
                    if near_copy(text, [example.reply]):
                        raise ConfigError(field, f"{text!r} is examples[{i}] or a near-copy of it; a fallback must be "
                                                 "told apart from a model reply that copies an example")
    if voice.safeguarding is not None:  # issue 27: checked as a teacher's lines (no trigger)
        for kind in SAFEGUARDING_LINES:
            texts = getattr(voice.safeguarding, kind)
            for i, (text, verdict) in enumerate(zip(texts, check_lines(texts), strict=True)):
                if not verdict.say or _DIGIT.search(text):
                    field = f"{where}: $.safeguarding.{kind}[{i}]"
                    raise ConfigError(field, f"{text!r} cannot be said ({verdict.verdict}: {verdict.reason})")
    return voice


def load(path: Path) -> Voice:
    """Load and check a voice file; raises ``ConfigError`` naming the file and the field."""
    return _check(load_toml(path, Voice, "voice file"), str(path))


@functools.cache
def builtin(name: str = "default") -> Voice:
    """A voice file shipped in ``quiz/voice/`` (data only: no quiz code is imported)."""
    with resources.as_file(resources.files("heedful.quiz") / "voice" / f"{name}.toml") as path:
        return load(path)


class VoiceSettings(Settings, frozen=True, kw_only=True):
    """The ``[voice]`` table of a host config file: the one voice file of this host.

    ``file`` is a teacher's own copy of ``quiz/voice/default.toml`` (a path), or a
    shipped voice's name; empty is the shipped default. The gateway draws its
    situations, examples and fallbacks from it, and the robot says its
    fallbacks from it when the gateway is down or slow.
    """

    file: str = ""


#: The host's ``[voice] file`` (``shared/service.py`` records it when a service starts).
_chosen = {"file": ""}


def choose(setting: str) -> None:
    """Record the host's ``[voice] file``; :func:`chosen` loads it when a service first needs it."""
    _chosen["file"] = setting


def chosen() -> Voice:
    """The host's voice: ``[voice] file``, else the shipped default; a bad file is a
    ``ConfigError`` naming ``voice.file`` and the line."""
    setting = _chosen["file"]
    if not setting:
        return builtin()
    try:
        return _resolve_cached(setting)
    except ConfigError as exc:
        raise ConfigError(f"voice.file ({exc.field})", exc.problem) from exc
    except OSError as exc:
        raise ConfigError("voice.file", f"cannot read {setting}: {exc.strerror or exc}") from exc


@functools.lru_cache(maxsize=4)
def _resolve_cached(setting: str) -> Voice:
    return resolve(setting)


def resolve(name_or_path: str) -> Voice:
    """A shipped voice by name, or a voice file by path; empty is the host's ``[voice] file``."""
    if not name_or_path:
        return chosen()
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        return load(path)
    return builtin(name_or_path)
