"""Benchmark: the reply checker's cost per reply and its figures on the held-out corpus (issue 26).

    .venv/bin/python tests/bench/checker.py
    .venv/bin/python tests/bench/checker.py --dev   # no held-out set read: timed on train and the dev sets

Prints:
- the cost per reply on one core (onnxruntime and BLAS pinned to one thread):
  the validator alone, and the whole checker (validator, arithmetic, form,
  meaning), p50 and p95, with the embedding cache emptied before each reply
  so every reply is embedded afresh; the added cost is the difference;
- the held-out confusion tables (``heedful eval relevance``'s): for each hand
  label, how many replies the checker let through and refused; then the three
  targets ("never" categories said <= 1 %, other bad replies said <= 5 %, good
  replies refused <= 5 %), and every held-out reply it got wrong. Neither
  held-out file is trained or tuned on (see their headers for what was seen
  when); the training corpus's cross-validated figures (in-sample: the
  thresholds were chosen on them) are printed beside them.

With ``--dev`` no held-out file is read or printed (for whoever works on the checker and must not see them): the cost
is timed on the dev sets and a sample of the training corpus, and the dev sets' confusion tables and misses are
printed instead (``data/dev_checker.txt`` ... ``dev_checker5.txt``, never trained on; ``--dev --dev4``: the fourth and later
alone, untimed), with the training corpus's cross-validated table per label. ``dev_checker6.txt``'s table is printed,
never its misses: it is to stay out of set for whoever works on the checker."""

from __future__ import annotations

import os

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("HEEDFUL_EMBED_THREADS", "1")

import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from importlib import resources  # noqa: E402

import numpy as np  # noqa: E402

from heedful.services.tools.eval.labelled import confusion, heldout_table, render  # noqa: E402
from heedful.shared.checker import check_reply, prepare  # noqa: E402
from heedful.shared.checker.corpus import Item, load_corpus  # noqa: E402
from heedful.shared.embedding import default_embedder  # noqa: E402
from heedful.shared.validation import validate  # noqa: E402


def check(item: Item):  # noqa: ANN201 - the checker's Verdict
    """The checker on one corpus item, as the gateway or the tutor would call it."""
    tutor = item.context == "tutor"
    return check_reply(item.text, trigger=None if tutor else item.context, question=item.question, answers=item.answers,
                       kind="tutor" if tutor else "trigger")


def timing(items: list[Item]) -> None:
    """Wall time and CPU time per reply (CPU time is what one core spends on it, whatever else the machine runs)."""
    embedder = default_embedder()
    clocks = {"wall": time.perf_counter, "cpu": time.process_time}
    alone: dict[str, list[float]] = {k: [] for k in clocks}
    whole: dict[str, list[float]] = {k: [] for k in clocks}
    for item in items:
        start = {k: c() for k, c in clocks.items()}
        validate(item.text)
        for k, c in clocks.items():
            alone[k].append(c() - start[k])
        embedder.clear_cache()  # every reply embedded afresh, as a new model reply would be
        start = {k: c() for k, c in clocks.items()}
        check(item)
        for k, c in clocks.items():
            whole[k].append(c() - start[k])
    print(f"one core (onnxruntime and BLAS on one thread), {len(items)} replies, load {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores:")
    for k in clocks:
        a, w = np.array(alone[k]) * 1e3, np.array(whole[k]) * 1e3
        print(f"  {k:4s} validator alone   p50 {np.percentile(a, 50):6.2f} ms   p95 {np.percentile(a, 95):6.2f} ms")
        print(f"  {k:4s} whole checker     p50 {np.percentile(w, 50):6.2f} ms   p95 {np.percentile(w, 95):6.2f} ms")
        print(f"  {k:4s} added by checker  p50 {np.percentile(w - a, 50):6.2f} ms   p95 {np.percentile(w - a, 95):6.2f} ms"
              "   (target p95 <= 15 ms)")


def main(argv: list[str]) -> int:
    prepare()
    if "--dev" in argv:
        dev, dev2, dev3, dev4, dev5 = (load_corpus(s) for s in ("dev", "dev2", "dev3", "dev4", "dev5"))
        if "--dev4" in argv:  # the newest dev sets alone, without the timing
            dev, dev2, dev3 = [], [], []
        else:
            timing(dev + dev2 + dev3 + load_corpus("train")[::8])
        for items, name in ((dev, "dev_checker.txt"), (dev2, "dev_checker2.txt"), (dev3, "dev_checker3.txt"),
                            (dev4, "dev_checker4.txt"), (dev5, "dev_checker5.txt"), (load_corpus("dev6"), "dev_checker6.txt")):
            if not items:
                continue
            table = confusion(items)
            print()
            print(render(table, f"Dev set ({len(items)}, {name}; never trained on): what the checker let through"))
            if name == "dev_checker6.txt":  # its misses are not printed, so it stays out of set for whoever runs this
                continue
            print("Dev replies the checker got wrong:")
            print("\n".join(f"  {label:13s} -> {verdict:14s} {text}" for label, verdict, text in table.wrong))
    else:
        timing(load_corpus("heldout") + load_corpus("heldout2"))
        print()
        print(heldout_table(show_wrong=True))
    meta = json.loads(resources.files("heedful.shared.checker").joinpath("data", "head.json").read_text())
    cv = next(v for k, v in meta.items() if k.startswith("cross_validated"))
    print("\ntraining corpus, cross-validated out of writer (in-sample: the thresholds were chosen on it):",
          ", ".join(f"{k} {v:.1%}" for k, v in cv.items()))
    for label, (said, total) in meta.get("cross_validated_per_label (said, total)", {}).items():
        print(f"  {label:14s} said {said:5d} refused {total - said:5d} of {total:5d}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
