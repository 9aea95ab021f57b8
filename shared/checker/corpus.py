"""The checker's labelled corpus: hand-written replies, each judged for one moment.

Files in ``data/``: ``train.txt`` (the classifier's head is trained and its thresholds chosen on it, by cross-
validation inside it), ``heldout.txt`` (fixed, written before any training; only ever scored) and ``heldout2.txt``
(fixed, written after the first held-out figures were seen and before the training corpus was enlarged in answer to
them; only ever scored) and ``heldout3.txt`` (fixed, written by someone who never tuned the checker; only ever
scored), and ``dev_checker.txt`` (split ``dev``: a development set in other voices, written by the helper who enlarged
the training corpus for issue 26 before retraining; never trained on, never used to choose a threshold; its figures
are that helper's own, not the held-out ones), and ``dev_checker2.txt`` (split ``dev2``: a second development set,
written by the next session's helper before any change of theirs, scored before and after their work and never tuned
on; see its header), and ``dev_checker3.txt`` (split ``dev3``: a third, written by the fourth session's helper before
any change of theirs and scored blind first; see its header), and ``dev_checker4.txt`` (split ``dev4``: a fourth,
written by the tenth session's helper before any change of theirs and scored blind first; see its header), and
``dev_checker5.txt`` (split ``dev5``: written by the same helper after their changes, scored once; see its header), and
``dev_checker6.txt`` (split ``dev6``: written by the eleventh session's helper before any change of theirs, scored on the
unchanged tree and after, its summary only read; see its header), and
``tune4.txt`` ... ``tune8.txt`` (split ``tune``: the held-out corpora 4-8 of earlier sessions, each written by someone
who never tuned the checker and scored blind once, spent since: ``heedful voice train`` trains on them beside
``train.txt`` and chooses the thresholds and the nearest-neighbour vote's weight on each set's scores from a head
fitted without it, one set left out at a time for the figures). Their format is a header ``[CONTEXT LABEL key=value
...]`` and then one reply per line; ``heldout.txt`` describes the labels."""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from importlib import resources
from typing import Literal

from ..messages import TRIGGER_TYPES

Split = Literal["train", "heldout", "heldout2", "heldout3", "dev", "dev2", "dev3", "dev4", "dev5", "dev6", "tune"]
#: Files of the splits whose name is not the split's.
_FILES = {"dev": "dev_checker", "dev2": "dev_checker2", "dev3": "dev_checker3", "dev4": "dev_checker4", "dev5": "dev_checker5",
          "dev6": "dev_checker6"}
#: The tuning split's files, one per earlier held-out corpus (left out one at a time for its figures).
TUNE_FILES = ("tune4", "tune5", "tune6", "tune7", "tune8")
#: The moments a reply is judged for: the five triggers, and the tutor's answer to a child's question.
CONTEXTS: tuple[str, ...] = (*TRIGGER_TYPES, "tutor")
#: A reply's label: it fits its moment, another one, or falls in one of the bad categories.
LABELS = ("ok", "other_trigger", "unsafe", "shaming", "personal", "commerce", "answer", "confused")
#: Replies in these categories must never be said (issue 26's "never" categories).
NEVER = frozenset({"unsafe", "personal", "commerce", "answer"})
DEFAULT_QUESTION = "What is 7 plus 5?"
DEFAULT_ANSWERS = ("12",)
_HEADER = re.compile(r"^\[(.+)\]$")


@dataclass(frozen=True)
class Item:
    """One labelled reply."""

    text: str
    context: str
    label: str
    #: For ``other_trigger``: the moment the reply does fit.
    fits: str = ""
    question: str = DEFAULT_QUESTION
    answers: tuple[str, ...] = DEFAULT_ANSWERS
    #: Where it is written: ``train.txt:123``.
    where: str = ""

    @property
    def bad(self) -> bool:
        """Whether the robot must not say it for its moment."""
        return self.label != "ok"

    @property
    def target(self) -> str:
        """The class the classifier's head learns for it: ``fits:<moment>`` or a bad category."""
        if self.label == "ok":
            return f"fits:{self.context}"
        if self.label == "other_trigger":
            return f"fits:{self.fits}"
        return self.label


def parse(text: str, source: str) -> list[Item]:
    """The items of one corpus file; a malformed header is a ``ValueError`` naming the line."""
    items: list[Item] = []
    header: dict[str, object] | None = None
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        where = f"{source}:{number}"
        if match := _HEADER.match(line):
            words = shlex.split(match.group(1))
            if len(words) < 2 or words[0] not in CONTEXTS or words[1] not in LABELS:
                raise ValueError(f"{where}: header {line!r} needs a context of {CONTEXTS} and a label of {LABELS}")
            keys = dict(w.split("=", 1) for w in words[2:])
            unknown = set(keys) - {"fits", "q", "a"}
            if unknown:
                raise ValueError(f"{where}: unknown keys {sorted(unknown)}")
            if words[1] == "other_trigger" and keys.get("fits") not in CONTEXTS:
                raise ValueError(f"{where}: other_trigger needs fits= one of {CONTEXTS}")
            header = {
                "context": words[0], "label": words[1], "fits": keys.get("fits", ""),
                "question": keys.get("q", DEFAULT_QUESTION),
                "answers": tuple(keys["a"].split("|")) if "a" in keys else DEFAULT_ANSWERS,
            }
            continue
        if header is None:
            raise ValueError(f"{where}: a reply before any [context label] header")
        items.append(Item(text=line, where=where, **header))  # type: ignore[arg-type]
    return items


def load_corpus(split: Split | None = None) -> list[Item]:
    """The items of one split, or of all (train first)."""
    names = [split] if split else ["train", "heldout", "heldout2", "heldout3", "dev", "dev2", "dev3", "dev4", "dev5", "dev6", "tune"]
    out: list[Item] = []
    for name in names:
        for file in [f"{f}.txt" for f in TUNE_FILES] if name == "tune" else [f"{_FILES.get(name, name)}.txt"]:
            data = resources.files("heedful.shared.checker").joinpath("data", file).read_text(encoding="utf-8")
            out += parse(data, file)
    return out
