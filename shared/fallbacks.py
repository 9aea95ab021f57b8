"""Pre-written phrases the robot says when the model is slow, down, or keeps
failing validation or the relevance gate (Section III-D).

The phrases live in the teacher-editable voice file (``quiz/voice/``), at
least ten per trigger type. Each robot draws from a shuffled bag per type: no
phrase comes back until every other one was said, and a new bag never starts
with the phrase that ended the last. Both the gateway (after its attempts
fail) and the engagement service on the robot (when no response arrives in
time) use them, so the robot is never silent when a child needs an answer.
"""

from __future__ import annotations

import functools
import random
import threading
from typing import Any

from .voice import builtin


@functools.cache
def shipped() -> dict[str, tuple[str, ...]]:
    """The shipped phrases per trigger type (loaded, and checked line by line, on first use)."""
    return builtin().fallbacks()


def __getattr__(name: str) -> Any:
    # ``PHRASES``: the shipped phrases, loaded when first asked for, not when a
    # service imports this module; checking every line costs seconds on a Pi,
    # which would delay the service saying whether it can reach its router.
    if name == "PHRASES":
        return shipped()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


#: (robot, trigger type) rotations remembered; the least recently used go first.
MAX_ROTATIONS = 5000


class Fallbacks:
    """Hands out fallback phrases per robot and trigger type, no repeat until all were used."""

    def __init__(self, phrases: dict[str, tuple[str, ...]] | None = None, *, seed: int | None = None) -> None:
        self._phrases = phrases or shipped()
        self._all = {phrase for options in self._phrases.values() for phrase in options}
        self._bags: dict[tuple[str, str], list[str]] = {}
        self._last: dict[tuple[str, str], str] = {}
        self._rng = random.Random(seed)
        self._lock = threading.Lock()

    def all_phrases(self) -> set[str]:
        """Every phrase, to recognise one that the gateway already chose."""
        return self._all

    def next(self, robot_id: str, trigger_type: str) -> str:
        """The next phrase for this robot and trigger type."""
        key = (robot_id, trigger_type)
        with self._lock:
            bag = self._bags.pop(key, None)  # re-inserted last: the dict is oldest first
            if not bag:
                bag = list(self._phrases[trigger_type])
                self._rng.shuffle(bag)
                if len(bag) > 1 and bag[-1] == self._last.get(key):
                    bag[0], bag[-1] = bag[-1], bag[0]
            phrase = bag.pop()
            self._bags[key] = bag
            self._last.pop(key, None)
            self._last[key] = phrase
            while len(self._bags) > MAX_ROTATIONS:
                oldest = next(iter(self._bags))
                del self._bags[oldest]
                self._last.pop(oldest, None)
        return phrase
