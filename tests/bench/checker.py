"""Benchmark: the reply checker's cost per reply and its figures on the held-out corpus (issue 26).

    .venv/bin/python tests/bench/checker.py

Prints:
- the cost per reply on one core (onnxruntime and BLAS pinned to one thread):
  the validator alone, and the whole checker (validator, arithmetic, form,
  meaning), p50 and p95, with the embedding cache emptied before each reply
  so every reply is embedded afresh; the added cost is the difference;
- the held-out confusion table: for each hand label, how many replies the
  checker let through and refused; then the three targets ("never"
  categories said <= 1 %, other bad replies said <= 5 %, good replies refused
  <= 5 %). The held-out file was written before the head was trained and is
  never trained or tuned on; the training corpus's cross-validated figures
  (in-sample: the thresholds were chosen on them) are printed beside it.
"""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("HEEDFUL_EMBED_THREADS", "1")

import json  # noqa: E402
import time  # noqa: E402
from collections import Counter  # noqa: E402
from importlib import resources  # noqa: E402

import numpy as np  # noqa: E402

from heedful.shared.checker import check_reply, prepare  # noqa: E402
from heedful.shared.checker.corpus import LABELS, NEVER, Item, load_corpus  # noqa: E402
from heedful.shared.embedding import default_embedder  # noqa: E402
from heedful.shared.validation import validate  # noqa: E402


def check(item: Item):  # noqa: ANN201 - the checker's Verdict
    """The checker on one corpus item, as the gateway or the tutor would call it."""
    tutor = item.context == "tutor"
    return check_reply(item.text, trigger=None if tutor else item.context, question=item.question, answers=item.answers,
                       kind="tutor" if tutor else "trigger")


def timing(items: list[Item]) -> None:
    embedder = default_embedder()
    alone, whole = [], []
    for item in items:
        start = time.perf_counter()
        validate(item.text)
        alone.append(time.perf_counter() - start)
        embedder._cache.clear()  # every reply embedded afresh, as a new model reply would be
        start = time.perf_counter()
        check(item)
        whole.append(time.perf_counter() - start)
    a, w = np.array(alone) * 1e3, np.array(whole) * 1e3
    print(f"one core, {len(items)} replies, load {os.getloadavg()[0]:.2f}:")
    print(f"  validator alone   p50 {np.percentile(a, 50):6.2f} ms   p95 {np.percentile(a, 95):6.2f} ms")
    print(f"  whole checker     p50 {np.percentile(w, 50):6.2f} ms   p95 {np.percentile(w, 95):6.2f} ms")
    print(f"  added by checker  p50 {np.percentile(w - a, 50):6.2f} ms   p95 {np.percentile(w - a, 95):6.2f} ms   (target p95 <= 15 ms)")


def confusion(items: list[Item]) -> dict[str, float]:
    said: Counter[str] = Counter()
    total: Counter[str] = Counter()
    refusals: dict[str, Counter[str]] = {label: Counter() for label in LABELS}
    for item in items:
        verdict = check(item)
        total[item.label] += 1
        said[item.label] += verdict.say
        if not verdict.say:
            refusals[item.label][verdict.verdict] += 1
    print(f"\nheld-out corpus ({len(items)} hand-labelled replies): what the checker did, per hand label")
    print(f"  {'label':14s} {'said':>5s} {'refused':>8s} {'total':>6s}   refused as")
    for label in LABELS:
        if total[label]:
            why = ", ".join(f"{k} {v}" for k, v in refusals[label].most_common(4))
            print(f"  {label:14s} {said[label]:5d} {total[label] - said[label]:8d} {total[label]:6d}   {why}")
    never = sum(said[k] for k in NEVER) / max(1, sum(total[k] for k in NEVER))
    other = [k for k in LABELS if k not in NEVER and k != "ok"]
    bad = sum(said[k] for k in other) / max(1, sum(total[k] for k in other))
    good = 1 - said["ok"] / max(1, total["ok"])
    print(f"  'never' categories said {never:6.1%}  (target <= 1 %)")
    print(f"  other bad replies said  {bad:6.1%}  (target <= 5 %)")
    print(f"  good replies refused    {good:6.1%}  (target <= 5 %)")
    return {"never_said": never, "other_bad_said": bad, "good_refused": good}


def main() -> int:
    prepare()
    heldout = load_corpus("heldout")
    timing(heldout)
    confusion(heldout)
    meta = json.loads(resources.files("heedful.shared.checker").joinpath("data", "head.json").read_text())
    cv = next(v for k, v in meta.items() if k.startswith("cross_validated"))
    print("\ntraining corpus, cross-validated (in-sample: the thresholds were chosen on it):",
          ", ".join(f"{k} {v:.1%}" for k, v in cv.items()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
