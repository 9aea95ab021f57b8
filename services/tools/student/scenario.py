"""The simulated child's scenario: what it does when, and how it answers and talks.

A scenario is a TOML file (``scenarios/default.toml`` is the demo's), checked
when it loads; a bad value names the field.
"""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import msgspec
from msgspec import Meta

from heedful.shared.config import convert
from heedful.shared.errors import ConfigError

State = Literal["attentive", "looking_away", "absent", "still", "hand_up"]


class Stretch(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True, rename={"start": "from"}):
    start: Annotated[float, Meta(ge=0)]
    state: State
    side: Literal["left", "right", "both"] = "right"
    #: "sleepy": eyes closing for a couple of seconds at a time, and a yawn now and then.
    face: Literal["neutral", "sleepy"] = "neutral"


class Answers(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    delay_sec: Annotated[float, Meta(ge=0, le=60)] = 3.0
    wrong: list[int] = []
    silent: list[int] = []
    silent_answer_after_sec: Annotated[float, Meta(gt=0, le=120)] = 22.0
    #: Questions during which the child frowns (finding it hard).
    frown: list[int] = []


class Talk(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """Something the child says about a question instead of answering it at once."""

    question: Annotated[int, Meta(ge=1, le=100)]
    text: Annotated[str, Meta(min_length=1, max_length=300)]
    #: Raise a hand as the question starts (cutting it off), and speak once the robot has invited it.
    hand: bool = False


class Scenario(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    questions: Annotated[int, Meta(ge=1, le=100)] = 7
    seed: int = 7
    stretch: Annotated[list[Stretch], Meta(min_length=1)]
    answers: Answers = Answers()
    talk: list[Talk] = []

    def state_at(self, t: float) -> Stretch:
        current = self.stretch[0]
        for stretch in self.stretch:
            if stretch.start <= t:
                current = stretch
        return current


def load_scenario(path: str) -> Scenario:
    """A scenario file, or a shipped scenario by name."""
    file = Path(path)
    try:
        text = (
            file.read_text()
            if file.exists()
            else (resources.files("heedful.services.tools.student") / "scenarios" / f"{path}.toml").read_text()
        )
    except FileNotFoundError as exc:
        shipped = ", ".join(
            sorted(
                p.name.removesuffix(".toml")
                for p in (resources.files("heedful.services.tools.student") / "scenarios").iterdir()
                if p.name.endswith(".toml")
            )
        )
        raise ConfigError("student.scenario", f"no scenario {path!r}: give a TOML file, or one of {shipped}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError("student.scenario", f"cannot read {path}: {exc}") from exc
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        # tomllib says where ("at line 2, column 10"); say what file, and where a good one is.
        raise ConfigError("student.scenario", f"{path} is not valid TOML: {exc}; "
                          "services/tools/student/scenarios/default.toml shows the shape") from exc
    return convert(raw, Scenario, f"scenario {path}")
