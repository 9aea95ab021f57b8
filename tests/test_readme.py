"""The README's one list of commands and benchmarks is the code's (issue 25, item 7)."""

from __future__ import annotations

import re

from heedful.services.cli import COMMANDS

from .conftest import REPO


def section(title: str) -> str:
    """The README's text under ``## title``, up to the next ``## ``."""
    text = (REPO / "README.md").read_text()
    start = text.index(f"\n## {title}\n")
    end = text.find("\n## ", start + 1)
    return text[start:end if end > 0 else None]


def first_cells(text: str) -> set[str]:
    """Every name in backticks in the first cell of the table rows of ``text``."""
    names: set[str] = set()
    for line in text.splitlines():
        if line.startswith("| `"):
            names.update(re.findall(r"`([^`]+)`", line.split("|")[1]))
    return names


def test_every_command_and_every_benchmark_is_listed_in_one_place() -> None:
    listed = first_cells(section("Commands and benchmarks"))
    benches = {path.stem for path in (REPO / "tests" / "bench").glob("*.py") if not path.stem.startswith("_")}
    missing = sorted((set(COMMANDS) | benches) - listed)
    assert not missing, f"add to the README's tables under 'Commands and benchmarks': {missing}"
    unknown = sorted(listed - set(COMMANDS) - benches)
    assert not unknown, f"the README lists what does not exist: {unknown}"
