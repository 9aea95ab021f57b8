"""What a child said, as a number, or as "I don't know" or "say it again".

Spoken answers come from speech-to-text ("fifty six", "56.", "um... twelve?",
"I think it's fifty-six", "five and a half") or from a keyboard. When a child
corrects themselves ("twelve, no, thirteen") the last number counts.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

# The number parser lives in shared/ (the reply checks use it too); it is
# re-exported here for the quiz's callers.
from heedful.shared.numbers import IDIOMS, numbers, parse_number

__all__ = ["Answer", "DONT_KNOW", "IDIOMS", "Kind", "REPEAT", "numbers", "parse", "parse_number"]

Kind = Literal["number", "dont_know", "repeat", "unclear"]

DONT_KNOW = re.compile(
    r"\b(i\s*(do\s*n[o']?t|dont|don't|really\s+don'?t)\s+know|no\s+idea|not\s+sure|dunno|i\s+give\s+up|i\s+can'?t\s+do\s+(it|this)"
    r"|(i'?m|i\s+am)\s+stuck|i\s+have\s+no\s+clue|no\s+clue|pass|skip(\s+it)?|too\s+hard|help(\s+me)?)\b"
)
REPEAT = re.compile(
    r"\b(again|repeat|pardon|what\s+was\s+the\s+question|say\s+(it|that)|what\s+did\s+you\s+say|didn'?t\s+hear"
    r"|one\s+more\s+time|come\s+again|sorry\s+what|huh|what\??$)"
)


@dataclass(frozen=True)
class Answer:
    """A parsed utterance."""

    kind: Kind
    value: float | None = None


def parse(text: str) -> Answer:
    """Classify and parse what the child said."""
    lower = text.lower().strip()
    value = parse_number(IDIOMS.sub(" ", lower))
    if value is not None:
        return Answer("number", value)
    if DONT_KNOW.search(lower):
        return Answer("dont_know")
    if REPEAT.search(lower):
        return Answer("repeat")
    return Answer("unclear")
