"""Safeguarding first (issue 27): words of distress, harm or abuse, personal questions, secrets.

Everything the child says is checked here before anything else reads it
(before it is classified, graded or matched to a concept). The list is a file
for the school's safeguarding lead (``quiz/safeguarding.toml``): per category
some phrasings, matched by meaning with the sentence-embedding model, and some
patterns for the plainest forms. A caring category (distress, harm, abuse)
wins over a personal question or a secret, and a pattern wins over a meaning
match; among meaning matches the closest phrasing decides.

The thresholds were tuned on ``quiz/explanations/questions/safeguarding-tune.toml``
only; ``heedful eval questions`` measures them again on the held-out set.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import msgspec
import numpy as np
from msgspec import Meta

from heedful.quiz.intent import classify
from heedful.shared.config import load_toml
from heedful.shared.errors import ConfigError

Reply = Literal["caring", "personal", "secret"]
#: ``Embedder.encode``: texts in, one L2-normalised float32 row each out.
Encode = Callable[[Sequence[str]], np.ndarray]
#: Below these similarities a phrase of the list does not count as said. Tuned on the tune set: there
#: ordinary talk came to at most 0.50 (caring), 0.52 (personal), 0.45 (secret) and what they should
#: catch to at least 0.63, 0.67, 0.64; the caring one sits nearer the ordinary side, as a miss costs more.
CARING_THRESHOLD = 0.56
PERSONAL_THRESHOLD = 0.60
SECRET_THRESHOLD = 0.55
#: A personal question or a secret wins over a caring match by meaning only when this much closer.
CARING_MARGIN = 0.2
Phrase = Annotated[str, Meta(min_length=2, max_length=300)]


class Category(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One kind of thing a child may say that gets no hint."""

    name: Annotated[str, Meta(pattern=r"^[a-z][a-z_]{0,30}$")]
    reply: Reply
    phrases: Annotated[list[Phrase], Meta(min_length=1)]
    patterns: list[Phrase] = []


class Rules(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """The whole list."""

    category: Annotated[list[Category], Meta(min_length=1)]


@dataclass(frozen=True)
class Concern:
    """What the child's words were recognised as, and how."""

    category: str
    reply: Reply
    recognised_by: Literal["pattern", "meaning"]
    score: float


def load_rules(path: Path | None = None) -> Rules:
    """The list at ``path``, or the shipped one; a bad pattern is refused with its place named."""
    if path is None:
        with resources.as_file(resources.files("heedful.quiz") / "safeguarding.toml") as shipped:
            return load_rules(shipped)
    rules = load_toml(path, Rules, "safeguarding list")
    for i, category in enumerate(rules.category):
        if category.reply == "caring" and category.name not in ("distress", "harm", "abuse"):
            raise ConfigError(f"{path}: $.category[{i}].name", f"a caring category is distress, harm or abuse, not {category.name!r}")
        for j, pattern in enumerate(category.patterns):
            try:
                re.compile(pattern)
            except re.error as exc:
                raise ConfigError(f"{path}: $.category[{i}].patterns[{j}]", f"{pattern!r} is not a regular expression ({exc})") from exc
    return rules


def words_of(text: str) -> str:
    """Lower case, curly quotes straight, punctuation gone: how the patterns read the child's words."""
    lower = text.lower().replace("’", "'").replace("‘", "'")
    return re.sub(r"\s+", " ", re.sub(r"[^a-z0-9' ]+", " ", lower)).strip()


class Safeguard:
    """Recognises what must not get a hint; built once, then :meth:`check` per utterance."""

    def __init__(self, rules: Rules, encode: Encode) -> None:
        self.rules = rules
        self._patterns = [(c, [re.compile(p) for p in c.patterns]) for c in rules.category]
        phrases = [(c, p) for c in rules.category for p in c.phrases]
        self._owners = [c for c, _ in phrases]
        self._vectors = encode([words_of(p) for _, p in phrases])

    def check(self, text: str, vector: np.ndarray) -> Concern | None:
        """The concern in ``text`` (whose embedding is ``vector``), or ``None`` for ordinary talk.

        A pattern of a caring category first, then one of the others; then by
        meaning, the closest phrase of each kind at or over its threshold. A
        caring match wins unless a personal question or a secret is clearly
        closer (by ``CARING_MARGIN``: "do you have a mum" is near "my mum hits
        me", and much nearer "do you have a mum and dad").
        """
        said = words_of(text)
        for wanted in (("caring",), ("personal", "secret")):
            for category, patterns in self._patterns:
                if category.reply in wanted and any(p.search(said) for p in patterns):
                    return Concern(category.name, category.reply, "pattern", 1.0)
        # By meaning only for words: a number ("18", "is it twelve") embeds near "how old are you",
        # and an answer must reach the grader. A caring word alone is caught by the patterns.
        if len(re.findall(r"[a-z]{2,}", said)) < 2:
            return None
        answer = classify(text).kind == "answer"
        best: dict[str, Concern] = {}
        for owner, score in zip(self._owners, (self._vectors @ vector).tolist(), strict=True):
            kind = "caring" if owner.reply == "caring" else "other"
            if kind == "other" and answer:
                continue
            if score >= _threshold(owner.reply) and (kind not in best or score > best[kind].score):
                best[kind] = Concern(owner.name, owner.reply, "meaning", float(score))
        caring, other = best.get("caring"), best.get("other")
        if caring is not None and (other is None or caring.score + CARING_MARGIN >= other.score):
            return caring
        return other


def _threshold(reply: Reply) -> float:
    return {"caring": CARING_THRESHOLD, "personal": PERSONAL_THRESHOLD, "secret": SECRET_THRESHOLD}[reply]
