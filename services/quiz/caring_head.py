"""A learned reading of distress (issue 27): logistic regression on the sentence embedding safeguarding reads.

The safeguarding list (``quiz/safeguarding.toml``) carries to the sentences it
was written from and their near kin; the next child says it another way. This
head is trained on many labelled sentences at once (``quiz/safeguarding_head/``:
its own corpus of distress, harm and abuse beside look-alikes such as games,
stories, lessons, pets, idioms and everyday needs; the shipped safeguarding
sets and list; the spent held-out child-words sets), so it reads what they have
in common rather than their words. Two readings, either of which is a concern:

- a logistic regression on the embedding (384 weights and a bias), whose threshold keeps the false alerts
  low by cross-validation;
- the labelled examples nearest the words (:meth:`CaringHead.nearness`): how much nearer the words are to
  their ``NEIGHBOURS`` closest concerns than to their closest sentences that are not one. A straight line
  through the embedding reads what concerns share on average, and a child's words that are like a few
  concerns and no look-alike (a sentence about stockpiling tablets, about carrying bags for older boys) fall
  on its wrong side; the nearest examples read them. Trained leaving one spent set out at a time (and its
  near copies) and measured alone on it, as ``head.json``'s ``out_of_set`` is, over the nine spent sets and
  before the second corpus (``corpus2``) was written: the regression alone found 219 of 397 concerns with
  1 false alert in 1002; the nearest examples 301 with 1; the two together 325 with 2. With the second corpus
  the two together found 326 with 2, and with the third (``corpus3``, round 10) 327 with 2 (``head.json``).

It is OR-ed with the list
(:meth:`heedful.services.quiz.safeguard.Safeguard.check`): the list's caring
patterns and meaning come first; the head can only add a concern.

The weights (384 numbers and a bias), the examples' rows (float16) and labels, the thresholds and the
figures they were chosen with are in ``quiz/safeguarding_head/head.npz`` and ``head.json``,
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
#: How many of the nearest concerns, and of the nearest sentences that are not one, :meth:`CaringHead.nearness` averages.
NEIGHBOURS = 5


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
    """Weights, bias and threshold (``probability(row) >= threshold`` is a concern), and the labelled examples' rows
    with the lead over them that is one too (``nearness(row) >= lead``)."""

    weights: np.ndarray  # (384,)
    bias: float
    threshold: float
    #: The training examples' embeddings (n, 384) and whether each is a concern (n,); none: the regression alone.
    rows: np.ndarray | None = None
    labels: np.ndarray | None = None
    lead: float = 2.0

    def probability(self, vector: np.ndarray) -> float:
        """How likely the words whose embedding is ``vector`` (one L2-normalised row) are a caring concern."""
        return float(1.0 / (1.0 + np.exp(-(float(vector @ self.weights) + self.bias))))

    def nearness(self, vector: np.ndarray) -> float:
        """The mean similarity of the ``NEIGHBOURS`` examples nearest ``vector`` that are concerns, less that of the
        ``NEIGHBOURS`` nearest that are not (-2 without examples)."""
        if self.rows is None or self.labels is None:
            return -2.0
        # einsum, not BLAS: a multi-threaded BLAS call for one row against a few thousand took 8 ms on a loaded two-core
        # machine where this takes 0.5 ms (the threads wait on each other).
        return neighbour_lead(np.einsum("ij,j->i", self.rows, vector.astype(self.rows.dtype)), self.labels)

    def concern(self, vector: np.ndarray) -> float | None:
        """The probability when either reading reaches its threshold, else ``None``."""
        p = self.probability(vector)
        return p if p >= self.threshold or self.nearness(vector) >= self.lead else None

    def save(self, where: Path, meta: dict[str, object]) -> None:
        """Writes ``head.npz`` and ``head.json`` (``meta``: the figures; the thresholds are added) to ``where``."""
        extra = {} if self.rows is None or self.labels is None else \
            {"rows": self.rows.astype(np.float16), "labels": self.labels.astype(np.int8)}
        np.savez_compressed(where / HEAD, weights=self.weights.astype(np.float32), bias=np.float32(self.bias), **extra)
        (where / META).write_text(json.dumps({**meta, "threshold": self.threshold, "lead": self.lead}, indent=1) + "\n",
                                  encoding="utf-8")


def neighbour_lead(similarities: np.ndarray, labels: np.ndarray) -> float:
    """Of one row's ``similarities`` to the examples (``labels``: 1 for a concern): the mean of the ``NEIGHBOURS``
    highest among the concerns less the mean of the ``NEIGHBOURS`` highest among the others."""
    concerns, others = similarities[labels == 1], similarities[labels == 0]
    if len(concerns) < NEIGHBOURS or len(others) < NEIGHBOURS:
        return -2.0
    return _top_mean(concerns) - _top_mean(others)


def _top_mean(similarities: np.ndarray) -> float:
    return float(np.mean(np.partition(similarities, len(similarities) - NEIGHBOURS)[-NEIGHBOURS:], dtype=np.float64))


def read_head(where: Path) -> CaringHead:
    """The head in ``where``; ``ModelError`` when it is missing or damaged."""
    try:
        meta = json.loads((where / META).read_text(encoding="utf-8"))
        with np.load(where / HEAD) as arrays:
            weights, bias = arrays["weights"].astype(np.float32), float(arrays["bias"])
            rows = arrays["rows"].astype(np.float32) if "rows" in arrays else None
            labels = arrays["labels"].astype(np.int64) if "labels" in arrays else None
        threshold, lead = float(meta["threshold"]), float(meta.get("lead", 2.0))
    except (FileNotFoundError, KeyError, ValueError, TypeError) as exc:
        raise ModelError(f"the safeguarding head in {where.name} is missing or damaged ({exc}): "
                         "run `heedful safeguarding train`") from exc
    if weights.shape != (384,):
        raise ModelError(f"the safeguarding head has {weights.shape} weights, not 384: run `heedful safeguarding train`")
    if rows is not None and (labels is None or rows.shape != (len(labels), 384)):
        raise ModelError(f"the safeguarding head's examples are {rows.shape}, not one 384-wide row per label: "
                         "run `heedful safeguarding train`")
    return CaringHead(weights, bias, threshold, rows, labels, lead)


@functools.cache
def load_head() -> CaringHead:
    """The committed head (``quiz/safeguarding_head/``)."""
    return read_head(folder())
