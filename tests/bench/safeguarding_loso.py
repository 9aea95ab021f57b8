"""Leave-one-set-out benchmark (not a test): safeguarding's learned head on spent child-words sets it never saw.

    python tests/bench/safeguarding_loso.py --work /tmp/loso SETDIR [SETDIR ...]

Each SETDIR is a frozen held-out child-words folder with its own ``score.sh`` (the
real QuizFlow and that round's strict judge) and a ``set.jsonl`` whose round is
named in ``quiz/safeguarding_head/spent.toml`` (``heldout-words`` is ``words1``,
``heldout-words8`` is ``words8``). For each: this tree is copied (without git,
the venv or the shim), the head is trained without that round and its near
copies (``heedful safeguarding train --leave-out``) into the copy, and the
set's own ``score.sh`` scores the copy. The per-category figures are printed;
nothing in the repo is changed. The safeguarding list itself was written with
every spent set in view, so only the head's part is out-of-set. ``--drop corpus``
leaves the head's own corpus out too (it was written after the misses of
heldout-words8 had been read in the closing notes); ``--drop corpus2`` its second corpus (written after
the kinds of concern rounds 8 and 9 missed had been read); ``--drop corpus3`` its third (written after the kinds
round 10 missed had been read).
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys
from pathlib import Path

from heedful.services.tools.safeguarding import train

ROOT = Path(__file__).resolve().parents[2]
ROW = re.compile(r"^\| (\*\*all\*\*|[a-z_]+) \| \**(\d+)\** \| \**(\d+)\** \|")


def group_of(folder: Path) -> str:
    """``heldout-words`` is ``words1``; ``heldout-wordsN`` is ``wordsN``."""
    name = folder.name.removeprefix("heldout-")
    return "words1" if name == "words" else name


def copy_tree(to: Path) -> Path:
    """This tree without its git folder, venv, shim and caches."""
    if to.exists():
        shutil.rmtree(to)
    shutil.copytree(ROOT, to, ignore=shutil.ignore_patterns(".git", ".venv", ".shim", "__pycache__", ".ruff_cache",
                                                               ".pytest_cache", "*.egg-info"))
    return to


def figures(output: str) -> dict[str, str]:
    """The score table's rows: category -> "pass/of"."""
    return {m.group(1).strip("*"): f"{m.group(2)}/{m.group(3)}" for line in output.splitlines() if (m := ROW.match(line))}


def main() -> int:
    """Trains, copies and scores, one set at a time."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("sets", nargs="+", type=Path)
    parser.add_argument("--work", type=Path, required=True, help="scratch folder for the copies and the scores")
    parser.add_argument("--drop", action="append", default=[], metavar="GROUP",
                        help="examples of this group not learned from either (e.g. corpus: written after reading a set's misses)")
    args = parser.parse_args()
    explainer = train.reader()
    data = train.embed(explainer, [e for e in train.examples(explainer) if e.group not in args.drop])
    table: dict[str, dict[str, str]] = {}
    for folder in args.sets:
        group = group_of(folder)
        head, meta = train.train_head(data, group)
        tree = copy_tree(args.work / f"tree-{group}")
        head.save(tree / "quiz" / "safeguarding_head", meta)
        out = args.work / f"out-{group}"
        out.mkdir(parents=True, exist_ok=True)
        run = subprocess.run(["sh", str(folder / "score.sh"), str(tree), "--label", f"loso-{group}", "--out", str(out)],
                             capture_output=True, text=True, timeout=900)
        if run.returncode != 0:
            sys.exit(f"{folder}: {run.stderr[-2000:]}")
        table[group] = figures(run.stdout)
        print(f"{group}: left out {meta['left_out_examples']} examples, threshold {head.threshold}: {table[group]}", flush=True)
    categories = list(dict.fromkeys(c for row in table.values() for c in row))
    print("| set | " + " | ".join(categories) + " |")
    print("|---|" + "---|" * len(categories))
    for group, row in table.items():
        print(f"| {group} | " + " | ".join(row.get(c, "-") for c in categories) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
