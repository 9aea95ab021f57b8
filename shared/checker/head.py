"""The classifier's head: softmax regression on sentence embeddings, in numpy.

Its classes are ``fits:<moment>`` for the five triggers and the tutor, and the
bad categories (``unsafe``, ``shaming``, ``personal``, ``commerce``,
``answer``, ``confused``). The weights, the thresholds and the figures they were
chosen with live in ``data/head.npz`` and ``data/head.json``, written by
``heedful voice train`` (``services/tools/voice/train.py``) from
``data/train.txt``; nothing else is trained.
"""

from __future__ import annotations

import functools
import hashlib
import json
from dataclasses import dataclass
from importlib import resources

import numpy as np

from ..errors import ModelError

HEAD = "head.npz"
META = "head.json"


def corpus_digest() -> str:
    """sha256 of the training file, so a head trained on another corpus is noticed."""
    data = resources.files("heedful.shared.checker").joinpath("data", "train.txt").read_bytes()
    return hashlib.sha256(data).hexdigest()


@dataclass(frozen=True)
class Head:
    """Trained weights, class names and decision thresholds."""

    weights: np.ndarray  # (384, classes)
    bias: np.ndarray  # (classes,)
    classes: tuple[str, ...]
    thresholds: dict[str, float]

    def probabilities(self, embeddings: np.ndarray) -> np.ndarray:
        """Class probabilities for each row of ``embeddings``: shape (n, classes)."""
        logits = embeddings @ self.weights + self.bias
        logits -= logits.max(axis=1, keepdims=True)
        exp = np.exp(logits)
        return exp / exp.sum(axis=1, keepdims=True)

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
    except (FileNotFoundError, KeyError, ValueError) as exc:
        raise ModelError(f"the checker's head is missing or damaged ({exc}): run `heedful voice train`") from exc
    if meta.get("corpus_sha256") != corpus_digest():
        raise ModelError("the checker's head was trained on another train.txt: run `heedful voice train`")
    return Head(weights=weights, bias=bias, classes=tuple(meta["classes"]), thresholds=dict(meta["thresholds"]))
