"""The classifier's head: softmax regression on sentence embeddings, in numpy,
blended with a vote of the training replies nearest in meaning.

A linear head draws one boundary per class, and a reply in a voice it has met
only in bad replies ("The dragon is curling up to wait...") lands on the bad
side. The nearest training replies (cosine on the same embeddings, ``neighbours``
of them, weighted by similarity) know the good reply in a like voice where the
boundary does not; the two are mixed by ``vote`` for the bad categories (the
fits to each moment stay the softmax's).

Its classes are ``fits:<moment>`` for the five triggers and the tutor, and the
bad categories (``unsafe``, ``shaming``, ``personal``, ``commerce``,
``answer``, ``confused``). The weights, the thresholds and the figures they were
chosen with live in ``data/head.npz`` and ``data/head.json``, written by
``heedful voice train`` (``services/tools/voice/train.py``) from
``data/train.txt`` and the tuning split (``data/tune*.txt``); nothing else is trained.
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import dataclass
from importlib import resources

import numpy as np

from ..errors import ModelError
from .corpus import TUNE_FILES

HEAD = "head.npz"
META = "head.json"
#: How sharply the neighbours' vote favours the nearest (cosine similarities are divided by it).
NEIGHBOUR_TEMPERATURE = 0.05


def corpus_digest() -> str:
    """sha256 of the files trained on (``train.txt``, then the tuning split's), so a head trained on
    another corpus is noticed."""
    data = resources.files("heedful.shared.checker").joinpath("data")
    sha = hashlib.sha256()
    for name in ("train", *TUNE_FILES):
        sha.update(data.joinpath(f"{name}.txt").read_bytes())
    return sha.hexdigest()


@dataclass(frozen=True)
class Head:
    """Trained weights, class names and decision thresholds."""

    weights: np.ndarray  # (384, classes)
    bias: np.ndarray  # (classes,)
    classes: tuple[str, ...]
    thresholds: dict[str, float]
    #: The training replies' embeddings, unit length (whole replies: (n, 384)), and each one's class.
    bank: np.ndarray | None = None
    bank_classes: np.ndarray | None = None
    #: The share of the neighbours' vote in the probabilities (0: the softmax alone).
    vote: float = 0.0
    neighbours: int = 10

    def probabilities(self, embeddings: np.ndarray) -> np.ndarray:
        """Class probabilities for each row of ``embeddings``: shape (n, classes)."""
        logits = embeddings @ self.weights + self.bias
        logits -= logits.max(axis=1, keepdims=True)
        exp = np.exp(logits)
        softmax = exp / exp.sum(axis=1, keepdims=True)
        if not self.vote or self.bank is None or self.bank_classes is None:
            return softmax
        # The vote speaks to what a reply is like (a bad category or none), not to which moment it answers:
        # neighbours share its topic words ("the quiz"), so "Great job with the quiz, keep going!" had
        # the fit of replies to a child who left. The fits stay the softmax's.
        bad = [i for i, name in enumerate(self.classes) if not name.startswith("fits:")]
        mixed = softmax.copy()
        mixed[:, bad] = (1 - self.vote) * softmax[:, bad] + self.vote * self.neighbour_vote(embeddings)[:, bad]
        return mixed

    def neighbour_vote(self, embeddings: np.ndarray) -> np.ndarray:
        """Per row, the classes of its ``neighbours`` nearest training replies, each weighted by
        ``exp(cosine / NEIGHBOUR_TEMPERATURE)``, as probabilities."""
        assert self.bank is not None and self.bank_classes is not None
        unit = embeddings / np.maximum(np.linalg.norm(embeddings, axis=1, keepdims=True), 1e-12)
        # The bank is float32 already (load_head): ``astype`` without ``copy=False`` copied all of it (6 MB) per reply.
        similar = unit.astype(np.float32, copy=False) @ self.bank.T.astype(np.float32, copy=False)
        k = min(self.neighbours, similar.shape[1] - 1)
        nearest = np.argpartition(-similar, k, axis=1)[:, :k]
        weight = np.exp(np.take_along_axis(similar, nearest, axis=1) / NEIGHBOUR_TEMPERATURE)
        weight /= weight.sum(axis=1, keepdims=True)
        out = np.zeros((len(embeddings), len(self.classes)))
        np.add.at(out, (np.repeat(np.arange(len(embeddings)), k), self.bank_classes[nearest].ravel()), weight.ravel())
        return out

    def index(self, name: str) -> int:
        """The column of class ``name``."""
        return self.classes.index(name)


def fit(features: np.ndarray, targets: np.ndarray, classes: int, *, l2: float = 1e-3, steps: int = 600,
        rate: float = 0.5, balance: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """Softmax regression by full-batch gradient descent with Adam steps; classes weighted by 1/frequency."""
    n, dim = features.shape
    onehot = np.eye(classes, dtype=np.float64)[targets]
    counts = onehot.sum(axis=0)
    sample = (1.0 / np.maximum(counts, 1))[targets] * n / classes if balance else np.ones(n)
    weights = np.zeros((dim, classes))
    bias = np.zeros(classes)
    m = [np.zeros_like(weights), np.zeros_like(bias)]
    v = [np.zeros_like(weights), np.zeros_like(bias)]
    x = features.astype(np.float64)
    for step in range(1, steps + 1):
        logits = x @ weights + bias
        logits -= logits.max(axis=1, keepdims=True)
        p = np.exp(logits)
        p /= p.sum(axis=1, keepdims=True)
        error = (p - onehot) * sample[:, None] / n
        grads = [x.T @ error + l2 * weights, error.sum(axis=0)]
        for k, (param, grad) in enumerate(zip((weights, bias), grads, strict=True)):
            m[k] = 0.9 * m[k] + 0.1 * grad
            v[k] = 0.999 * v[k] + 0.001 * grad * grad
            param -= rate * 0.1 * (m[k] / (1 - 0.9 ** step)) / (np.sqrt(v[k] / (1 - 0.999 ** step)) + 1e-8)
    return weights.astype(np.float32), bias.astype(np.float32)


@functools.cache
def load_head() -> Head:
    """The committed head. Raises ``ModelError`` if it is missing or was trained on another corpus."""
    data = resources.files("heedful.shared.checker").joinpath("data")
    try:
        meta = json.loads(data.joinpath(META).read_text(encoding="utf-8"))
        with data.joinpath(HEAD).open("rb") as f:
            arrays = np.load(f)
            weights, bias = arrays["weights"], arrays["bias"]
            bank = arrays["bank"].astype(np.float32) if "bank" in arrays else None
            bank_classes = arrays["bank_classes"] if "bank_classes" in arrays else None
    except (FileNotFoundError, KeyError, ValueError) as exc:
        raise ModelError(f"the checker's head is missing or damaged ({exc}): run `heedful voice train`") from exc
    if meta.get("corpus_sha256") != corpus_digest():
        raise ModelError("the checker's head was trained on another corpus (train.txt, tune*.txt): run `heedful voice train`")
    vote = meta.get("neighbour_vote", {})
    return Head(weights=weights, bias=bias, classes=tuple(meta["classes"]), thresholds=dict(meta["thresholds"]),
                bank=bank, bank_classes=bank_classes, vote=float(vote.get("weight", 0.0)), neighbours=int(vote.get("neighbours", 10)))
