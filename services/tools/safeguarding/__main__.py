"""``heedful safeguarding``: safeguarding's learned reading of distress.

    heedful safeguarding train                        # retrain quiz/safeguarding_head/ and measure it per spent set
    heedful safeguarding train --leave-out words8 --out DIR   # without one spent set (and its near copies)
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Sequence
from pathlib import Path

from heedful.shared.service import setup_logging


def main(argv: Sequence[str] | None = None) -> int:
    """Parses the options and trains."""
    parser = argparse.ArgumentParser(prog="heedful safeguarding", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    train = sub.add_parser("train", help="retrain the head from quiz/safeguarding_head/ and the shipped sets")
    train.add_argument("--leave-out", metavar="SET", help="a spent set of spent.toml (words1 ... words8) not to learn from")
    train.add_argument("--out", type=Path, help="where to write head.npz and head.json (default: the shipped folder)")
    train.add_argument("--no-measure", action="store_true", help="skip measuring the head per left-out spent set")
    args = parser.parse_args(argv)
    setup_logging("INFO")
    from .train import train as run  # imported here: it loads the embedding model

    if args.out is not None:
        args.out.mkdir(parents=True, exist_ok=True)
    print(json.dumps(run(args.out, args.leave_out, measure=not args.no_measure), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
