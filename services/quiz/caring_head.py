"""A learned reading of distress (issue 27): logistic regression on the sentence embedding safeguarding reads.

The safeguarding list (``quiz/safeguarding.toml``) carries to the sentences it
was written from and their near kin; the next child says it another way. This
head is trained on many labelled sentences at once (``quiz/safeguarding_head/``:
its own corpus of distress, harm and abuse beside look-alikes such as games,
stories, lessons, pets, idioms and everyday needs; the shipped safeguarding
sets and list; the spent held-out child-words sets), so it reads what they have
in common rather than their words. It is OR-ed with the list
(:meth:`heedful.services.quiz.safeguard.Safeguard.check`): the list's caring
patterns and meaning come first; the head can only add a concern.

The weights (384 numbers and a bias), the threshold and the figures it was
chosen with are in ``quiz/safeguarding_head/head.npz`` and ``head.json``,
written by ``heedful safeguarding train`` (``services/tools/safeguarding/``),
which also measures it leaving out one spent set at a time.
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from heedful.shared.errors import ModelError

HEAD = "head.npz"
META = "head.json"
#: The training files, whose digest the head records (``head.json``'s ``corpus_sha256``).
CORPUS = ("corpus.toml", "spent.toml")


def folder() -> Path:
    """Where the head and its training files live (``quiz/safeguarding_head/``)."""
    return Path(str(resources.files("heedful.quiz").joinpath("safeguarding_head")))


def corpus_digest(where: Path | None = None) -> str:
    """sha256 over the head's own training files, so a head trained on other files is noticed."""
    where = where or folder()
    digest = hashlib.sha256()
    for name in CORPUS:
        digest.update((where / name).read_bytes())
    return digest.hexdigest()


@dataclass(frozen=True)
class CaringHead:
    """Weights, bias and threshold: ``probability(row) >= threshold`` is a concern."""

    weights: np.ndarray  # (384,)
    bias: float
    threshold: float

    def probability(self, vector: np.ndarray) -> float:
        """How likely the words whose embedding is ``vector`` (one L2-normalised row) are a caring concern."""
        return float(1.0 / (1.0 + np.exp(-(float(vector @ self.weights) + self.bias))))

    def concern(self, vector: np.ndarray) -> float | None:
        """The probability when it reaches the threshold, else ``None``."""
        p = self.probability(vector)
        return p if p >= self.threshold else None

    def save(self, where: Path, meta: dict[str, object]) -> None:
        """Writes ``head.npz`` and ``head.json`` (``meta``: the figures; the threshold is added) to ``where``."""
        np.savez(where / HEAD, weights=self.weights.astype(np.float32), bias=np.float32(self.bias))
        (where / META).write_text(json.dumps({**meta, "threshold": self.threshold}, indent=1) + "\n", encoding="utf-8")


def read_head(where: Path) -> CaringHead:
    """The head in ``where``; ``ModelError`` when it is missing or damaged."""
    try:
        meta = json.loads((where / META).read_text(encoding="utf-8"))
        with np.load(where / HEAD) as arrays:
            weights, bias = arrays["weights"].astype(np.float32), float(arrays["bias"])
        threshold = float(meta["threshold"])
    except (FileNotFoundError, KeyError, ValueError, TypeError) as exc:
        raise ModelError(f"the safeguarding head in {where.name} is missing or damaged ({exc}): "
                         "run `heedful safeguarding train`") from exc
    if weights.shape != (384,):
        raise ModelError(f"the safeguarding head has {weights.shape} weights, not 384: run `heedful safeguarding train`")
    return CaringHead(weights, bias, threshold)


@functools.cache
def load_head() -> CaringHead:
    """The committed head (``quiz/safeguarding_head/``)."""
    return read_head(folder())
