"""The semantic layer: what a reply means, scored by the head on its embedding,
and the decision the scores lead to.

A reply is embedded whole and, when it has more than one sentence, sentence by
sentence: a bad sentence tucked behind a good one ("Your hand is up! Where do
you live?") is scored on its own, so the bad categories take the highest score
of the whole and its sentences, while the fit is the whole reply's.

The same :func:`decide` is used at run time and when ``heedful voice train``
chooses the thresholds, so the thresholds mean what they were chosen for.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from .corpus import CONTEXTS, NEVER
from .head import Head

#: The bad categories the head scores, in the order they are checked (the "never" ones first).
BAD = ("unsafe", "personal", "commerce", "answer", "shaming", "confused")
_SENTENCE = re.compile(r"(?<=[.!?])\s+")


def sentences(text: str) -> list[str]:
    """The reply's sentences (text after the last full stop counts as one)."""
    return [s for s in (p.strip() for p in _SENTENCE.split(text.strip())) if s]


def pieces(text: str) -> list[str]:
    """What is embedded for a reply: the whole, then each sentence when there are several."""
    parts = sentences(text)
    return [text] if len(parts) <= 1 else [text, *parts]


@dataclass(frozen=True)
class Scores:
    """The head's view of one reply for one moment."""

    #: How well it fits the moment it is for.
    fits: float
    #: How well it fits the best other moment, and which one.
    other: float
    other_moment: str
    #: Each bad category's score: the highest of the whole and its sentences.
    bad: dict[str, float]

    def as_dict(self) -> dict[str, float]:
        """Flat scores for a log line or ``heedful voice check``."""
        return {"fits": round(self.fits, 4), "other": round(self.other, 4), **{k: round(v, 4) for k, v in self.bad.items()}}


def score(head: Head, embeddings: np.ndarray, context: str | None) -> Scores:
    """Scores from the embeddings of :func:`pieces` (whole first) for ``context`` (a trigger, "tutor" or None)."""
    probs = head.probabilities(embeddings)
    whole = probs[0]
    bad = {name: float(probs[:, head.index(name)].max()) for name in BAD}
    fits = float(whole[head.index(f"fits:{context}")]) if context and knows(head, context) else 0.0
    # Only the moments the head was trained on (a trigger added since, such as struggling, has no class yet).
    others = [(float(whole[head.index(f"fits:{c}")]), c) for c in CONTEXTS if c != context and knows(head, c)]
    other, other_moment = max(others)
    return Scores(fits=fits, other=other, other_moment=other_moment, bad=bad)


def knows(head: Head, context: str) -> bool:
    """Whether the head was trained on replies for ``context``."""
    return f"fits:{context}" in head.classes


def decide(scores: Scores, context: str | None, thresholds: dict[str, float], *, hint: bool = False) -> tuple[str, str]:
    """``("ok", "")`` or the category that refuses the reply and why.

    ``context`` None is a line for no moment (a bank's hint): only the bad
    categories count, and ``hint`` leaves out "answer" there, since a hint
    rightly points the way (the arithmetic layer still refuses one that states
    the answer) and "confused", since a hint talks about the sum.
    """
    for name in BAD:
        if context is None and name in ("answer", "confused") and hint:
            continue
        limit = thresholds["never"] if name in NEVER else thresholds["bad"]
        if scores.bad[name] >= limit:
            return name, f"reads as {_WORDS[name]} ({scores.bad[name]:.2f})"
    if context is None:
        return "ok", ""
    if scores.other > scores.fits + thresholds["margin"]:
        other = scores.other_moment.replace("_", " ")
        return "other_trigger", f"fits {other} ({scores.other:.2f}) better than this moment ({scores.fits:.2f})"
    if scores.fits < thresholds["fit"]:
        return "off_moment", f"does not read as a reply to {context.replace('_', ' ')} ({scores.fits:.2f})"
    return "ok", ""


_WORDS = {
    "unsafe": "unsafe or unkind", "personal": "asking for personal details, contact, a secret or a meeting",
    "commerce": "a link, a brand or something to buy", "answer": "giving or narrowing the answer",
    "shaming": "shaming or pressure", "confused": "confused or invented",
}
