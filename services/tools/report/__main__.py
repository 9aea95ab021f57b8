"""``heedful report SESSION``: write a session's HTML report and print its path."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from heedful.shared.sessions import SessionStore

from .render import render


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful report``."""
    parser = argparse.ArgumentParser(prog="heedful report", description=__doc__.splitlines()[0])
    parser.add_argument("session_id", nargs="?", help="a session id (default: the newest)")
    args = parser.parse_args(argv)
    store = SessionStore()
    try:
        session_id = store.require(args.session_id) if args.session_id else store.latest()
        if not session_id:
            print(f"heedful report: no sessions recorded yet in {store.root} (`heedful demo` records one)", file=sys.stderr)
            return 1
        print(render(session_id, store))
    except (FileNotFoundError, ValueError) as exc:  # UnknownSession names the nearest ids
        print(f"heedful report: {exc}", file=sys.stderr)
        return 1
    return 0
