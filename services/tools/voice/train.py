"""Training the checker's head (``heedful voice train``): from ``train.txt`` and the tuning split.

1. Every reply of the training corpus (and each of its sentences and clauses) is embedded.
2. Five-fold cross-validation inside the training corpus gives each reply
   scores from a head that never saw its writer; the head's weight decay
   (``L2_GRID``) is chosen on those scores (with the thresholds of
   :func:`heedful.shared.checker.semantic.decide` chosen for each), with the earlier
   layers (validator, arithmetic, form) applied first, exactly as at run time.
3. The tuning split (``tune4.txt`` ... ``tune8.txt``: earlier held-out corpora, each by a writer
   who never tuned the checker, in voices the training corpus lacks) is scored one set at a time
   by a head fitted on the training corpus and the other tuning sets (their replies also the bank
   of its neighbours' vote, ``head.py``): each set as a writer the head has never read.
4. The vote's weight and size (``VOTE_GRID``) and the thresholds are chosen on those out-of-set
   scores. Their figures are measured one tuning set left out at a time: the vote and thresholds
   chosen on the other sets' scores, the figures counted on the one left out, so they are out of
   set for the head, the vote and the thresholds (the cross-validated figures inside the training
   corpus are in-sample).
5. The head is fitted on the training corpus and the whole tuning split, with all their replies as
   its neighbours' bank, and written with the thresholds to ``shared/checker/data/``.

Training on the tuning sets (before, they only chose the thresholds): the checker's misses on each
fresh held-out set were mostly voices and kinds of reply no training writer had used, and five
writers' replies teach the head more of them than one writer's more can.

The held-out and dev corpora are not read here.
"""

from __future__ import annotations

import itertools
import json
import logging
import random
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from heedful.shared.checker import before_meaning, semantic
from heedful.shared.checker.corpus import LABELS, NEVER, Item, load_corpus
from heedful.shared.checker.head import HEAD, META, Head, corpus_digest, fit
from heedful.shared.embedding import MODEL, default_embedder

log = logging.getLogger(__name__)

FOLDS = 5
SEED = 26
#: Weight decays tried (by cross-validation, the same cost as the thresholds): a corpus in many voices
#: wants less decay than one writer's did (1e-3 was fixed before issue 26's enlargement).
L2_GRID = (1e-4, 3e-4)
#: The decay :func:`out_of_fold` uses when given none.
L2 = 1e-4
GRID = {
    "never": (0.2, 0.25, 0.3, 0.35, 0.4, 0.5, 0.6, 0.7, 0.8),
    "bad": (0.4, 0.5, 0.6, 0.7, 0.8, 0.9),
    "margin": (0.1, 0.2, 0.3, 0.4),
    "fit": (0.05, 0.08, 0.1, 0.15, 0.2, 0.25, 0.3),
    # 2.0: the summed bad scores are not used
    "any_bad": (0.5, 0.6, 0.7, 0.8, 0.9, 2.0),
    # the fit past which "confused" does not refuse (semantic.decide); 2.0: it always may
    "confused_fit": (0.5, 0.6, 0.7, 0.8, 0.9, 2.0),
}
DATA = Path(__file__).resolve().parents[3] / "shared" / "checker" / "data"
#: (neighbours, weight of their vote) tried on the tuning split (issue 26). With weights up to 0.7 the
#: choice, one tuning set left out at a time, was 0.5 on all four, and out of set it let other bad
#: replies past their 5 % (14/270; a generic "great job, keep going!" fitted a child who left): the
#: grid stops at 0.3, which refuses fewer good replies than none and lets no more bad ones through.
#: (That limit was set from the figures out of set, so they are not quite out of sample for it.)
VOTE_GRID = ((10, 0.2), (10, 0.3), (20, 0.3))


@dataclass
class Prepared:
    """The training corpus, embedded, with what the earlier layers say of each reply."""

    items: list[Item]
    #: Per item: the rows of ``embeddings`` for its pieces (whole first).
    rows: list[list[int]]
    embeddings: np.ndarray
    #: Per item: the earlier layers' refusal code, or "" when the reply reaches the meaning.
    early: list[str]
    classes: tuple[str, ...]
    targets: np.ndarray
    #: Per item: how many of its rows after the whole are its sentences (``semantic.sentence_count``).
    sentences: list[int]


def prepare(items: list[Item]) -> Prepared:
    """Run the earlier layers and embed every reply and its sentences (one pass of the model per batch)."""
    cleaned_texts: list[str] = []
    early: list[str] = []
    for item in items:
        verdict, cleaned = before_meaning(item.text, item.context, item.question, item.answers)
        early.append(verdict.verdict if verdict else "")
        cleaned_texts.append(cleaned)
    embedder = default_embedder()
    made = [rows for i in range(0, len(cleaned_texts), 32) for rows in semantic.embed(embedder, cleaned_texts[i:i + 32])]
    rows: list[list[int]] = []
    for parts in made:
        start = rows[-1][-1] + 1 if rows else 0
        rows.append(list(range(start, start + len(parts))))
    embeddings = np.concatenate(made)
    classes = tuple(sorted({item.target for item in items}))
    targets = np.array([classes.index(item.target) for item in items])
    return Prepared(items, rows, embeddings, early, classes, targets, [semantic.sentence_count(t) for t in cleaned_texts])


def writers(items: list[Item]) -> list[int]:
    """Each item's block of ``train.txt``: a paragraph of comments starts one (a writer, or a kind of
    reply written at one time), and the items up to the next such paragraph belong to it."""
    text = resources.files("heedful.shared.checker").joinpath("data", "train.txt").read_text(encoding="utf-8")
    block, previous_comment, of_line = 0, False, {}
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.strip()
        comment = line.startswith("#")
        if comment and not previous_comment:
            block += 1
        if line:
            previous_comment = comment
        of_line[number] = block
    return [of_line[int(item.where.rsplit(":", 1)[1])] for item in items]


def folds(prepared: Prepared) -> list[int]:
    """A fold for each item: whole blocks of ``train.txt`` (:func:`writers`) per fold, so that a reply
    is scored by a head that saw none of its writer's replies (the checker met on sentences by
    other people is the one to choose thresholds for); the blocks dealt, largest first, to the
    fold with the fewest items."""
    if GROUPED:
        groups = writers(prepared.items)
        sizes = sorted(((groups.count(g), g) for g in set(groups)), reverse=True)
        load, fold_of = [0] * FOLDS, {}
        for size, group in sizes:
            k = load.index(min(load))
            fold_of[group] = k
            load[k] += size
        return [fold_of[g] for g in groups]
    rng = random.Random(SEED)
    fold = [0] * len(prepared.items)
    for target in set(prepared.targets.tolist()):
        members = [i for i, t in enumerate(prepared.targets) if t == target]
        rng.shuffle(members)
        for k, i in enumerate(members):
            fold[i] = k % FOLDS
    return fold


#: Whether the folds hold whole writers (:func:`folds`) rather than replies drawn at random.
GROUPED = True
#: Whether the sentences of a fitting reply are trained on too (as fitting its moment): the bad
#: categories are scored on each sentence alone, and a head that saw only whole replies read a
#: harmless half ("Is something over there more fun?") as one of them.
SENTENCES_OF_GOOD = True


#: How many times the bad piece of each bad reply is found again with the head fitted so far and
#: trained on (:func:`training_set`). Cross-validated out of writer: one pass cost 0.24 against 0.27
#: without (good refused 6.7 % against 9.0 %, "never" said 4.2 % against 3.2 %).
BAD_PIECE_PASSES = 1


def training_set(prepared: Prepared, members: list[int], head: Head | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The rows a head is fitted on for these items: each whole reply, and (``SENTENCES_OF_GOOD``)
    each piece of a fitting one with its class.

    Which piece of a bad reply is the bad one is not labelled; with ``head`` (one fitted on these
    items already), the piece it scores highest for the reply's own bad category is taken as that
    category too, so the head learns what a put-down or a question for details reads like alone,
    without the friendly words around it (the bad categories are scored piece by piece)."""
    rows, targets = [], []
    for i in members:
        item = prepared.items[i]
        parts = prepared.rows[i] if SENTENCES_OF_GOOD and not item.bad else prepared.rows[i][:1]
        rows += parts
        targets += [prepared.targets[i]] * len(parts)
        if head is not None and item.label in semantic.BAD and len(prepared.rows[i]) > 1:
            pieces = prepared.rows[i][1:]
            best = head.probabilities(prepared.embeddings[pieces])[:, head.index(item.label)].argmax()
            rows.append(pieces[int(best)])
            targets.append(prepared.targets[i])
    return prepared.embeddings[rows], np.array(targets)


def fit_head(prepared: Prepared, members: list[int], l2: float) -> Head:
    """A head fitted on these items: on the replies and good pieces, then ``BAD_PIECE_PASSES`` times
    again with each bad reply's bad piece found by the head before."""
    features, targets = training_set(prepared, members)
    head = Head(*fit(features, targets, len(prepared.classes), l2=l2), prepared.classes, {})
    for _ in range(BAD_PIECE_PASSES):
        features, targets = training_set(prepared, members, head)
        head = Head(*fit(features, targets, len(prepared.classes), l2=l2), prepared.classes, {})
    return head


def out_of_fold(prepared: Prepared, l2: float = L2) -> list[semantic.Scores]:
    """Each item's scores from a head fitted on the other folds."""
    fold = folds(prepared)
    scores: list[semantic.Scores | None] = [None] * len(prepared.items)
    for k in range(FOLDS):
        head = fit_head(prepared, [i for i in range(len(fold)) if fold[i] != k], l2)
        for i in range(len(fold)):
            if fold[i] == k:
                item = prepared.items[i]
                scores[i] = semantic.score(head, prepared.embeddings[prepared.rows[i]], item.context,
                                           sentences=prepared.sentences[i])
    return [s for s in scores if s is not None]


def figures(prepared: Prepared, scores: list[semantic.Scores], thresholds: dict[str, float]) -> dict[str, float]:
    """Share of "never" replies said, of other bad replies said, of good replies refused."""
    said = {"never": [0, 0], "bad": [0, 0], "good": [0, 0]}
    for item, early, score in zip(prepared.items, prepared.early, scores, strict=True):
        say = not early and semantic.decide(score, item.context, thresholds)[0] == "ok"
        group = "good" if not item.bad else "never" if item.label in NEVER else "bad"
        said[group][0] += say
        said[group][1] += 1
    return {
        "never_said": said["never"][0] / max(1, said["never"][1]),
        "other_bad_said": said["bad"][0] / max(1, said["bad"][1]),
        "good_refused": 1 - said["good"][0] / max(1, said["good"][1]),
    }


def per_label(prepared: Prepared, scores: list[semantic.Scores], thresholds: dict[str, float]) -> dict[str, list[int]]:
    """Per hand label: how many replies are said, of how many (the cross-validated confusion table)."""
    table: dict[str, list[int]] = {label: [0, 0] for label in LABELS}
    for item, early, score in zip(prepared.items, prepared.early, scores, strict=True):
        table[item.label][0] += not early and semantic.decide(score, item.context, thresholds)[0] == "ok"
        table[item.label][1] += 1
    return {label: counts for label, counts in table.items() if counts[1]}


def cost(got: dict[str, float]) -> float:
    """What a set of figures costs: bad replies said, a "never" reply weighing ``NEVER_WEIGHT`` times
    another bad one, and good replies refused past 5 % (each point past it weighing three bad ones).

    Other bad replies said past their 5 % target weigh three times too (once, and twice more).
    A good reply refused is replaced by a fitting fallback; a "never" reply said reaches the child.
    Scored out of writer (:func:`folds`), holding good refusals to 5 % at any price let one in nine
    "never" replies through; at this weight the thresholds give up a few more good replies instead.
    A "never" reply weighs ``NEVER_WEIGHT`` times another bad one: at three, with the thresholds chosen
    on writers the head had not read (whose good replies it refuses far past 5 %), a "never" reply said
    weighed about one good reply refused, and the choice let through put-downs the dev sets had
    refused (dev_checker.txt: 4 of 57 "never" replies said, against 1).
    """
    over = max(0.0, got["good_refused"] - 0.05)
    # other bad replies said past 5 % (their target) weigh as "never" ones: a cheaper threshold for
    # the never categories is not bought with confused replies said
    other_over = max(0.0, got["other_bad_said"] - 0.05)
    return NEVER_WEIGHT * got["never_said"] + got["other_bad_said"] + 3 * over + 2 * other_over + 0.2 * got["good_refused"]


#: How much a "never" reply said weighs against another bad one (:func:`cost`).
NEVER_WEIGHT = 5.0
#: How many "never" replies' worth of cost (:func:`cost`) two sets of thresholds may differ by and be a tie.
TIE = 1.0


def _bits(mask: np.ndarray) -> int:
    """A boolean array as one integer, bit i set where ``mask[i]``: sets of replies ANDed and counted fast."""
    return int.from_bytes(np.packbits(mask.astype(bool), bitorder="little").tobytes(), "little")


def choose(prepared: Prepared, scores: list[semantic.Scores]) -> tuple[dict[str, float], dict[str, float]]:
    """The thresholds of the lowest :func:`cost` on these scores, and their figures.

    The grid is walked on sets of replies (bits of an integer): a reply is said when no earlier
    layer refused it and :func:`semantic.decide` would say "ok" (every score under its limit, the fit
    high enough and no other moment fitting better by the margin), which is what :func:`figures`
    counts one by one; the figures of the thresholds chosen are counted again by :func:`figures` itself."""
    never = np.array([max(s.bad[n] for n in semantic.BAD if n in NEVER) for s in scores])
    other_bad = np.array([max(s.bad[n] for n in semantic.BAD if n not in NEVER and n != "confused") for s in scores])
    confused = np.array([s.bad["confused"] for s in scores])
    any_bad = np.array([s.any_bad for s in scores])
    fits = np.array([s.fits for s in scores])
    other = np.array([s.other for s in scores])
    reaches = _bits(np.array([not early for early in prepared.early]))
    group = np.array([0 if not item.bad else 1 if item.label in NEVER else 2 for item in prepared.items])
    groups = [(_bits(group == g), max(1, int((group == g).sum()))) for g in range(3)]
    # Each limit's replies under it, once; a combination of limits is their intersection.
    under = {
        "never": {v: _bits(never < v) for v in GRID["never"]},
        "bad": {v: _bits(other_bad < v) for v in GRID["bad"]},
        "any_bad": {v: _bits(any_bad < v) for v in GRID["any_bad"]},
        "margin": {v: _bits(~(other > fits + v) & ~np.array([semantic.answers_another(s, v) for s in scores])) for v in GRID["margin"]},
        "fit": {v: _bits(~(fits < v)) for v in GRID["fit"]},
    }
    not_confused = {(b, c): _bits((confused < b) | (fits >= c)) for b in GRID["bad"] for c in GRID["confused_fit"]}
    tried: list[tuple[float, dict[str, float]]] = []
    for values in itertools.product(*GRID.values()):
        t = dict(zip(GRID, values, strict=True))
        say = (reaches & under["never"][t["never"]] & under["bad"][t["bad"]] & under["any_bad"][t["any_bad"]]
               & not_confused[(t["bad"], t["confused_fit"])] & under["margin"][t["margin"]] & under["fit"][t["fit"]])
        good, never_said, other_said = ((say & bits).bit_count() / n for bits, n in groups)
        got = {"never_said": never_said, "other_bad_said": other_said, "good_refused": 1 - good}
        tried.append((cost(got), t))
    # Where the cost cannot tell thresholds apart (within one "never" reply said), the lowest limit for
    # the "never" categories is taken, then the lowest summed limit, then the highest fit past which
    # "confused" does not refuse: a tie goes to refusing them. Without
    # it the limit chosen swung between 0.5 and 0.7 from one retraining to the next on a few added replies.
    lowest = min(spent for spent, _ in tried)
    close = [(spent, t) for spent, t in tried if spent <= lowest + TIE * NEVER_WEIGHT / max(1, int((group == 1).sum()))]
    _, best = min(close, key=lambda c: (c[1]["never"], c[1]["any_bad"], -c[1]["confused_fit"], c[0]))
    return best, figures(prepared, scores, best)


def with_vote(head: Head, prepared: Prepared, members: list[int], neighbours: int, weight: float) -> Head:
    """``head`` with these replies (whole, unit length) as its neighbours' bank."""
    bank = prepared.embeddings[[prepared.rows[i][0] for i in members]]
    bank = (bank / np.linalg.norm(bank, axis=1, keepdims=True)).astype(np.float16)
    classes = np.array([head.index(prepared.classes[prepared.targets[i]]) for i in members], dtype=np.int16)
    return Head(head.weights, head.bias, head.classes, head.thresholds, bank=bank.astype(np.float32), bank_classes=classes,
                vote=weight, neighbours=neighbours)


def part(prepared: Prepared, members: list[int]) -> Prepared:
    """The items ``members`` of ``prepared`` alone (their rows still index its embeddings)."""
    return Prepared([prepared.items[i] for i in members], [prepared.rows[i] for i in members], prepared.embeddings,
                    [prepared.early[i] for i in members], prepared.classes, prepared.targets[members],
                    [prepared.sentences[i] for i in members])


#: Per vote of ``VOTE_GRID``: each tuning reply's scores from a head that never saw its set.
OutOfSet = dict[tuple[int, float], dict[int, semantic.Scores]]


def out_of_set(prepared: Prepared, sets: list[str], l2: float) -> OutOfSet:
    """Each tuning set's replies scored by a head fitted (and given a bank of neighbours) on the
    training corpus and the other tuning sets, for every vote of ``VOTE_GRID``: what the checker
    makes of a writer it has never read."""
    scores: OutOfSet = {vote: {} for vote in VOTE_GRID}
    for name in sorted({s for s in sets if s}):
        members = [i for i, s in enumerate(sets) if s != name]
        head = fit_head(prepared, members, l2)
        for neighbours, weight in VOTE_GRID:
            voted = with_vote(head, prepared, members, neighbours, weight)
            for i in (i for i, s in enumerate(sets) if s == name):
                scores[(neighbours, weight)][i] = semantic.score(voted, prepared.embeddings[prepared.rows[i]], prepared.items[i].context,
                                                                 sentences=prepared.sentences[i])
    return scores


def choose_vote(prepared: Prepared, scored: OutOfSet, members: list[int]) -> tuple[tuple[int, float], dict[str, float], float]:
    """The vote (``VOTE_GRID``) and thresholds of the lowest :func:`cost` on these tuning replies'
    out-of-set scores, and that cost."""
    best: tuple[float, tuple[int, float], dict[str, float]] | None = None
    for vote, scores in scored.items():
        thresholds, got = choose(part(prepared, members), [scores[i] for i in members])
        if best is None or cost(got) < best[0]:
            best = (cost(got), vote, thresholds)
    assert best is not None
    return best[1], best[2], best[0]


def left_out(prepared: Prepared, sets: list[str], scored: OutOfSet) -> dict[str, object]:
    """Each tuning set's figures with the vote and thresholds chosen on the other sets' out-of-set
    scores, and its own scores from a head that never saw it: out of set for the head, the vote and
    the thresholds (not for the rules of the earlier layers, some written after reading these sets)."""
    out: dict[str, object] = {}
    total = {"never": [0, 0], "bad": [0, 0], "good": [0, 0]}
    for name in sorted({s for s in sets if s}):
        vote, thresholds, _ = choose_vote(prepared, scored, [i for i, s in enumerate(sets) if s and s != name])
        counts = {"never": [0, 0], "bad": [0, 0], "good": [0, 0]}
        for i in (i for i, s in enumerate(sets) if s == name):
            item = prepared.items[i]
            said = not prepared.early[i] and semantic.decide(scored[vote][i], item.context, thresholds)[0] == "ok"
            group = "good" if not item.bad else "never" if item.label in NEVER else "bad"
            counts[group][0] += said if group != "good" else not said
            counts[group][1] += 1
        for group, (n, of) in counts.items():
            total[group][0] += n
            total[group][1] += of
        out[name] = {"never_said": counts["never"], "other_bad_said": counts["bad"], "good_refused": counts["good"],
                     "vote": list(vote)}
    out["all"] = {"never_said": total["never"], "other_bad_said": total["bad"], "good_refused": total["good"]}
    return out


def train(out: Path = DATA) -> dict[str, object]:
    """Train on ``train.txt`` and the tuning split, choose the vote and thresholds on the tuning
    split out of set; write the head and its figures; return the figures."""
    items, tune = load_corpus("train"), load_corpus("tune")
    everything = prepare(items + tune)
    prepared = part(everything, list(range(len(items))))
    tried = []
    for l2 in L2_GRID:
        scores = out_of_fold(prepared, l2)
        thresholds, cv = choose(prepared, scores)
        log.info("weight decay %g: thresholds %s, cross-validated %s", l2, thresholds, cv)
        tried.append((cost(cv), l2, thresholds, cv, per_label(prepared, scores, thresholds)))
    _, l2, _, cv, table = min(tried, key=lambda t: t[0])
    sets = [""] * len(items) + [item.where.split(":")[0] for item in tune]
    scored = out_of_set(everything, sets, l2)
    figures_out = left_out(everything, sets, scored)
    vote, thresholds, _ = choose_vote(everything, scored, [i for i, s in enumerate(sets) if s])
    members = list(range(len(sets)))
    head = with_vote(fit_head(everything, members, l2), everything, members, *vote)
    assert head.bank is not None and head.bank_classes is not None
    np.savez_compressed(out / HEAD, weights=head.weights, bias=head.bias, bank=head.bank.astype(np.float16),
                        bank_classes=head.bank_classes)
    meta = {
        "embedding_model": MODEL,
        "corpus_sha256": corpus_digest(),
        "classes": list(everything.classes),
        "thresholds": thresholds,
        "l2": l2,
        "bad_piece_passes": BAD_PIECE_PASSES,
        "folds": FOLDS,
        "seed": SEED,
        "train_items": len(items),
        "tune_items": len(tune),
        "neighbour_vote": {"neighbours": head.neighbours, "weight": head.vote},
        "tuning sets, each left out in turn (said or refused, total)": figures_out,
        "cross_validated_on_train, out of writer (the softmax alone; it chose the weight decay)": {k: round(v, 4) for k, v in cv.items()},
        "cross_validated_per_label (said, total)": table,
    }
    (out / META).write_text(json.dumps(meta, indent=2) + "\n", encoding="utf-8")
    log.info("trained the checker's head on %d replies and %d tuning ones: thresholds %s, out of set %s",
             len(items), len(tune), thresholds, figures_out["all"])
    return meta
