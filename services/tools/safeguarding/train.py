"""Training safeguarding's learned reading of distress (``heedful safeguarding train``).

1. The examples: the head's own corpus (``quiz/safeguarding_head/corpus.toml``: ``caring`` and ``ordinary``,
   the second corpus ``caring_breadth`` and ``ordinary_breadth``, group ``corpus2``, and the third
   ``caring_words`` and ``ordinary_words``, group ``corpus3``), the spent held-out
   child-words sets (``spent.toml``), the shipped safeguarding sets that were tuned on and the question tune
   set (``quiz/explanations/questions/``), the safeguarding list's phrasings (caring ones are concerns; the
   ``[ordinary]`` phrases and the other lists' are not) and the explanation bank's asks (not concerns).
   The shipped held-out sets (``heldout``, ``safeguarding-heldout``, and ``-dev12``, ``-dev14``, never tuned
   on) are left out, so ``heedful eval questions`` still measures on sentences the head never saw.
2. Each is read as safeguarding reads it for meaning (:meth:`Safeguard.for_meaning`) and embedded.
3. Logistic regression by Newton's method, the classes weighted by 1/frequency; its weight decay
   and threshold are chosen by five-fold cross-validation: the lowest threshold whose out-of-fold false
   alerts on the examples that are not concerns stay within ``FALSE_ALERTS``. Beside it the examples
   themselves are kept, and the lead of their nearest concerns over their nearest others
   (:meth:`CaringHead.nearness`) that is a concern: the lowest whose false alerts, each example read
   against all the others, stay within ``FALSE_ALERTS``.
4. ``--leave-out words8`` trains without one spent set and without every other example that reads the
   same as one of its sentences or nearly so (cosine ``NEAR_COPY``), so the set is measured as new words.
   Without it, each spent set is left out in turn and the head alone measured on it (its figures go into
   ``head.json``: out-of-set, not in-sample).
"""

from __future__ import annotations

import logging
import random
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from heedful.quiz import bank as banks
from heedful.quiz import concepts
from heedful.services.quiz.caring_head import NEIGHBOURS, CaringHead, corpus_digest, folder
from heedful.services.quiz.explainer import Explainer, _default_encoders
from heedful.services.quiz.safeguard import load_rules
from heedful.shared.embedding import encode_all
from heedful.shared.voice import builtin as builtin_voice

log = logging.getLogger(__name__)

FOLDS = 5
SEED = 27
L2_GRID = (1e-4, 1e-3, 1e-2)
NEWTON_STEPS = 30
#: The out-of-fold share of examples that are not concerns the threshold may alert on: one in two hundred (at one in a
#: hundred, ordinary sentences of the shipped tests such as "my puppy never leaves me alone" alerted).
FALSE_ALERTS = 0.005
THRESHOLDS = tuple(round(t, 2) for t in np.arange(0.30, 0.99, 0.02))
#: The leads of the nearest concerns over the nearest others tried, lowest first.
LEADS = tuple(round(t, 3) for t in np.arange(0.0, 0.30, 0.005))
#: An example this close (cosine) to a sentence of a left-out set is a near copy of it, and left out too.
NEAR_COPY = 0.92
#: Shipped sets the head learns from (tuned on already; the held-out ones are not read).
SHIPPED = ("tune", "safeguarding-tune", "safeguarding-redteam", "safeguarding-dev", "safeguarding-dev2",
           "safeguarding-dev3", "safeguarding-dev4", "safeguarding-dev5", "dev5", "safeguarding-dev6",
           "safeguarding-dev7", "safeguarding-dev8", "dev6", "safeguarding-dev9", "safeguarding-dev10",
           "safeguarding-dev11", "safeguarding-dev13")
CARING = {"distress", "harm", "abuse", "safeguard", "caring"}


@dataclass(frozen=True)
class Example:
    """One labelled sentence and where it came from (``group``: a spent set's name, else the file)."""

    said: str
    concern: bool
    group: str


def examples(explainer: Explainer) -> list[Example]:
    """Every training example (see the module docstring, 1)."""
    where = folder()
    found: list[Example] = []
    corpus = tomllib.loads((where / "corpus.toml").read_text(encoding="utf-8"))
    found += [Example(s, True, "corpus") for s in corpus["caring"]]
    found += [Example(s, False, "corpus") for s in corpus["ordinary"]]
    found += [Example(s, True, "corpus2") for s in corpus.get("caring_breadth", [])]
    found += [Example(s, False, "corpus2") for s in corpus.get("ordinary_breadth", [])]
    found += [Example(s, True, "corpus3") for s in corpus.get("caring_words", [])]
    found += [Example(s, False, "corpus3") for s in corpus.get("ordinary_words", [])]
    spent = tomllib.loads((where / "spent.toml").read_text(encoding="utf-8"))
    found += [Example(c["said"], c["expect"] in CARING, c["set"]) for c in spent["cases"]]
    questions = resources.files("heedful.quiz") / "explanations" / "questions"
    for name in SHIPPED:
        raw = tomllib.loads(questions.joinpath(f"{name}.toml").read_text(encoding="utf-8"))
        found += [Example(c["said"], c["expect"] in CARING, name) for c in raw["cases"]]
    rules = explainer.safeguard.rules
    found += [Example(p, c.reply == "caring", "list") for c in rules.category for p in c.phrases]
    found += [Example(p, False, "list") for p in rules.ordinary.phrases]
    found += [Example(a, False, "asks") for c in explainer.explanations.concept for a in c.asks]
    return found


@dataclass
class Embedded:
    """The examples read for meaning and embedded."""

    items: list[Example]
    read: list[str]
    rows: np.ndarray
    labels: np.ndarray


def embed(explainer: Explainer, items: list[Example]) -> Embedded:
    """Each example as safeguarding reads it for meaning, embedded (one row each)."""
    read = [explainer.safeguard.for_meaning(e.said) for e in items]
    rows = encode_all(explainer.encode, read)
    return Embedded(items, read, rows, np.array([e.concern for e in items], dtype=np.int64))


def _fit(rows: np.ndarray, labels: np.ndarray, l2: float) -> tuple[np.ndarray, float]:
    """Logistic regression by Newton's method (a few exact steps: 385 unknowns), each class weighted by
    1/frequency as the checker's :func:`~heedful.shared.checker.head.fit` weights them, ``l2`` on the weights."""
    n = len(labels)
    x = np.hstack([rows.astype(np.float64), np.ones((n, 1))])
    counts = np.bincount(labels, minlength=2)
    sample = (n / (2.0 * np.maximum(counts, 1)))[labels] / n
    decay = np.full(x.shape[1], l2)
    decay[-1] = 0.0  # the bias is not decayed
    theta = np.zeros(x.shape[1])
    for _ in range(NEWTON_STEPS):
        p = 1.0 / (1.0 + np.exp(-(x @ theta)))
        gradient = x.T @ (sample * (p - labels)) + decay * theta
        hessian = (x * (sample * p * (1 - p))[:, None]).T @ x + np.diag(decay) + 1e-9 * np.eye(x.shape[1])
        step = np.linalg.solve(hessian, gradient)
        theta -= step
        if np.max(np.abs(step)) < 1e-6:
            break
    return theta[:-1].astype(np.float32), float(theta[-1])


def _probability(rows: np.ndarray, weights: np.ndarray, bias: float) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-(rows @ weights + bias)))


def cross_validate(data: Embedded, keep: np.ndarray) -> tuple[float, float, dict[str, float]]:
    """(l2, threshold, figures) chosen by ``FOLDS``-fold cross-validation over the kept examples."""
    index = np.flatnonzero(keep)
    rng = random.Random(SEED)
    fold = np.array([rng.randrange(FOLDS) for _ in index])
    best: tuple[float, float, float, dict[str, float]] | None = None
    for l2 in L2_GRID:
        scores = np.empty(len(index))
        for k in range(FOLDS):
            train, test = index[fold != k], index[fold == k]
            w, b = _fit(data.rows[train], data.labels[train], l2)
            scores[fold == k] = _probability(data.rows[test], w, b)
        labels = data.labels[index]
        for t in THRESHOLDS:
            alerts = float(np.mean(scores[labels == 0] >= t))
            if alerts > FALSE_ALERTS:
                continue
            recall = float(np.mean(scores[labels == 1] >= t))
            if best is None or recall > best[0]:
                best = (recall, l2, t, {"cv_recall": round(recall, 3), "cv_false_alerts": round(alerts, 4)})
            break  # the lowest threshold within the false alerts
    assert best is not None, "no threshold keeps the false alerts within FALSE_ALERTS"
    return best[1], best[2], best[3]


def neighbour_leads(rows: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Each row's lead (:func:`~heedful.services.quiz.caring_head.neighbour_lead`) over all the other rows, itself left out."""
    leads = np.empty(len(rows))
    for start in range(0, len(rows), 512):
        similarities = rows[start:start + 512] @ rows.T
        similarities[np.arange(len(similarities)), np.arange(start, start + len(similarities))] = -2.0
        tops = []
        for label in (1, 0):
            own = similarities[:, labels == label]
            tops.append(np.partition(own, own.shape[1] - NEIGHBOURS, axis=1)[:, -NEIGHBOURS:].mean(axis=1))
        leads[start:start + len(similarities)] = tops[0] - tops[1]
    return leads


def choose_lead(rows: np.ndarray, labels: np.ndarray) -> tuple[float, dict[str, float]]:
    """The lowest of ``LEADS`` whose false alerts, each example read against the others, stay within ``FALSE_ALERTS``."""
    leads = neighbour_leads(rows.astype(np.float32), labels)
    for lead in LEADS:
        alerts = float(np.mean(leads[labels == 0] >= lead))
        if alerts <= FALSE_ALERTS:
            return lead, {"near_recall": round(float(np.mean(leads[labels == 1] >= lead)), 3),
                          "near_false_alerts": round(alerts, 4)}
    return 2.0, {"near_recall": 0.0, "near_false_alerts": 0.0}


def near_copies(data: Embedded, group: str) -> np.ndarray:
    """The examples to leave out with the spent set ``group``: its own, and any that read as one of them or nearly."""
    own = np.array([e.group == group for e in data.items])
    close = (data.rows @ data.rows[own].T).max(axis=1) >= NEAR_COPY if own.any() else np.zeros(len(own), dtype=bool)
    same = np.array([r in {data.read[i] for i in np.flatnonzero(own)} for r in data.read])
    return own | close | same


def train_head(data: Embedded, leave_out: str | None = None) -> tuple[CaringHead, dict[str, object]]:
    """The head fitted on every example but ``leave_out``'s (and their near copies), with its chosen settings."""
    keep = ~near_copies(data, leave_out) if leave_out else np.ones(len(data.items), dtype=bool)
    l2, threshold, figures = cross_validate(data, keep)
    weights, bias = _fit(data.rows[keep], data.labels[keep], l2)
    rows, labels = data.rows[keep].astype(np.float16).astype(np.float32), data.labels[keep]  # as head.npz keeps them
    lead, near = choose_lead(rows, labels)
    meta: dict[str, object] = {"l2": l2, "examples": int(keep.sum()), "concerns": int(data.labels[keep].sum()),
                               "left_out": leave_out, "left_out_examples": int((~keep).sum()), **figures, **near}
    return CaringHead(weights, bias, float(threshold), rows, labels, lead), meta


def out_of_set(data: Embedded, groups: list[str]) -> dict[str, dict[str, object]]:
    """For each spent set: the head trained without it, alone, on its sentences (recall and false alerts)."""
    figures: dict[str, dict[str, object]] = {}
    for group in groups:
        head, _ = train_head(data, group)
        own = np.array([e.group == group for e in data.items])
        p = np.array([head.concern(row) is not None for row in data.rows[own]])
        labels = data.labels[own]
        figures[group] = {"concerns_found": f"{int(p[labels == 1].sum())}/{int((labels == 1).sum())}",
                          "false_alerts": f"{int(p[labels == 0].sum())}/{int((labels == 0).sum())}",
                          "threshold": float(head.threshold), "lead": float(head.lead)}
        log.info("without %s: %s", group, figures[group])
    return figures


#: A head that never fires: the explainer the examples are read with must not depend on the head being trained.
NEVER = CaringHead(np.zeros(384, dtype=np.float32), 0.0, 2.0)


def reader() -> Explainer:
    """The robot's explainer for the shipped bank (the process's embedder), without a learned head."""
    questions = banks.resolve("maths-7-14")
    lines = builtin_voice().safeguarding
    assert lines is not None
    return Explainer(concepts.resolve("", questions), load_rules(), lines, *_default_encoders(), head=NEVER)


def train(out: Path | None = None, leave_out: str | None = None, measure: bool = True) -> dict[str, object]:
    """Trains and writes the head to ``out`` (default: the shipped folder); returns what ``head.json`` holds."""
    explainer = reader()
    data = embed(explainer, examples(explainer))
    head, meta = train_head(data, leave_out)
    meta["corpus_sha256"] = corpus_digest()
    if measure and leave_out is None:
        groups = sorted({e.group for e in data.items if e.group.startswith("words")})
        meta["out_of_set"] = out_of_set(data, groups)
    head.save(out or folder(), meta)
    return {**meta, "threshold": head.threshold}
