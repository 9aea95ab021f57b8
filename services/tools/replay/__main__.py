"""``heedful replay SESSION...``: what the engagement triggers would have done with other settings.

Runs recorded sessions (their observations, quiz and speech events) through
the same engagement code. With no changes it uses each session's own
settings, from its log, and must fire what fired. ``--set NAME=VALUE``
changes settings and shows the triggers side by side with what fired;
``--grid NAME=V1,V2 ...`` tries every combination and prints the triggers
per minute by type and how many came earlier or later than the sessions'
own settings; ``--plot FILE`` draws the grid.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from pathlib import Path

from heedful.services.engagement.config import EngagementConfig
from heedful.shared.config import load_section, read_host_file
from heedful.shared.errors import ConfigError
from heedful.shared.service import SECTIONS
from heedful.shared.sessions import SessionStore

from .engine import load, replay
from .grid import changed, parse_changes, parse_grid, plot, run_grid, side_by_side, table


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful replay``."""
    parser = argparse.ArgumentParser(prog="heedful replay", description=__doc__.splitlines()[0])
    parser.add_argument("sessions", nargs="+", metavar="SESSION", help="session ids (see `heedful sessions list`)")
    parser.add_argument("--config", type=Path, help="a host config file whose [engagement] table replaces the sessions' own")
    parser.add_argument("--set", nargs="+", default=[], metavar="NAME=VALUE", help="change settings, e.g. face_absent=2 gaze=0.25")
    parser.add_argument(
        "--grid", nargs="+", default=[], metavar="NAME=V1,V2", help="every combination, e.g. face_absent=2,3,5 gaze=0.2,0.3"
    )
    parser.add_argument("--plot", type=Path, metavar="FILE", help="write the grid as a figure (PNG, SVG or PDF)")
    args = parser.parse_args(argv)
    if args.plot and not args.grid:
        parser.error("--plot draws a grid's figure: give the grid too, e.g. --grid face_absent=2,3,5 --plot grid.png")
    # The state machine logs what the live service would (fallbacks said); a replay says nothing aloud.
    logging.getLogger("heedful.services.engagement").setLevel(logging.ERROR)
    store = SessionStore()
    try:
        override = load_section(read_host_file(args.config, SECTIONS), "engagement", EngagementConfig) if args.config else None
        changes = parse_changes(args.set)
        grid = parse_grid(args.grid)
        sessions = []
        for session_id in args.sessions:
            session = load(store, store.require(session_id))
            own = override or session.config
            if own is None:
                print(f"{session_id}: the log holds no engagement settings; replaying with the defaults", file=sys.stderr)
                own = EngagementConfig()
            sessions.append((session, own))
        if grid:
            rows = run_grid(sessions, grid)
            print(table(rows))
            if args.plot:
                print(f"figure: {plot(rows, args.plot)}")
            return 0
        label = " ".join(args.set) or ("the settings of " + str(args.config) if args.config else "the session's own settings")
        for session, own in sessions:
            text, _same = side_by_side(session, replay(session, changed(own, changes)), label)
            print(text + "\n")
        return 0
    except ConfigError as exc:
        print(f"heedful replay: {exc}", file=sys.stderr)
        return 2
    except (FileNotFoundError, ValueError) as exc:
        print(f"heedful replay: {exc}", file=sys.stderr)
        return 2
