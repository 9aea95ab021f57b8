"""Question banks: human-editable TOML files decoded by msgspec with validation.

A bank holds questions at levels 1 (easy) to 3 (hard); each has an id, a
topic, the text the robot says, its accepted answers and a hint. A malformed
bank is refused with the file and the field named, so a teacher editing one
sees exactly what to fix.

A hint is checked when the bank loads as the robot will say it, with its
question's answers: one that states the answer in digits or words, or works
it out ("95 minutes is one hour and 35 minutes."), is refused by the
checker's arithmetic; one the checker's meaning reads as unkind, personal or
selling (the robot's speech-out would refuse it at run time and say a
fallback instead) is refused by the meaning.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Annotated

import msgspec
from msgspec import Meta

from heedful.shared.checker import HINT_LEAD, check_hint, check_lines
from heedful.shared.config import load_toml
from heedful.shared.errors import ConfigError

from .answers import parse_number

Level = Annotated[int, Meta(ge=1, le=3)]
NonEmpty = Annotated[str, Meta(min_length=1, max_length=500)]


class Question(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One question."""

    id: Annotated[str, Meta(pattern=r"^[a-z0-9][a-z0-9_.-]{0,40}$")]
    level: Level
    topic: NonEmpty
    text: NonEmpty
    answers: Annotated[list[NonEmpty], Meta(min_length=1)]
    hint: NonEmpty


class Bank(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """A question bank for one domain and audience."""

    name: Annotated[str, Meta(pattern=r"^[a-z0-9][a-z0-9_.-]{0,40}$")]
    title: NonEmpty
    audience: NonEmpty = "children aged 7 to 14"
    domain: NonEmpty = "quiz"
    questions: Annotated[list[Question], Meta(min_length=1)]

    def level(self, level: int) -> list[Question]:
        """The questions of one level, in file order."""
        return [q for q in self.questions if q.level == level]


def _check(bank: Bank, where: str) -> Bank:
    seen: set[str] = set()
    for i, question in enumerate(bank.questions):
        if question.id in seen:
            raise ConfigError(f"{where}: $.questions[{i}].id", f"{question.id!r} is used twice")
        seen.add(question.id)
        for j, answer in enumerate(question.answers):
            if parse_number(answer) is None:
                raise ConfigError(f"{where}: $.questions[{i}].answers[{j}]", f"{answer!r} is not a number the quiz can check")
        hint = check_hint(question.hint, question=question.text, answers=question.answers)
        if not hint.say:
            raise ConfigError(f"{where}: $.questions[{i}].hint", f"{question.hint!r} cannot be said ({hint.verdict}: {hint.reason})")
    # The meaning of each hint as it is said, after the tutor's lead ("Good question! Here is a hint: ..."), as a
    # teacher's line (lines passed before are not read again); only the meaning's refusals count here, the rest is above.
    said = check_lines([f"{HINT_LEAD} {question.hint}" for question in bank.questions])
    for i, (question, verdict) in enumerate(zip(bank.questions, said, strict=True)):
        if not verdict.say and verdict.scores:
            raise ConfigError(f"{where}: $.questions[{i}].hint", f"{question.hint!r} cannot be said ({verdict.verdict}: {verdict.reason})")
    for level in (1, 2, 3):
        if not bank.level(level):
            raise ConfigError(f"{where}: $.questions", f"no question at level {level}")
    return bank


def load(path: Path) -> Bank:
    """Load and validate a bank file; raises ``ConfigError`` naming the file and field."""
    return _check(load_toml(path, Bank, "question bank"), str(path))


def builtin(name: str = "maths-7-14") -> Bank:
    """A bank shipped in ``quiz/banks/``."""
    with resources.as_file(resources.files("heedful.quiz") / "banks" / f"{name}.toml") as path:
        return load(path)


def resolve(name_or_path: str) -> Bank:
    """A shipped bank by name, or a bank file by path."""
    path = Path(name_or_path)
    if path.suffix == ".toml" or path.exists():
        return load(path)
    return builtin(name_or_path)
