"""``heedful monitor``: a live terminal dashboard, from a laptop:
``heedful monitor --mode client --connect tcp/<host>:7447``."""

from __future__ import annotations

import argparse
import logging
import time
from collections.abc import Sequence

from rich.console import Console
from rich.live import Live

from heedful.shared.bus import Inbox
from heedful.shared.service import common_arguments, open_session, setup_logging, stop_on_signals

from ..classroom import Alive, Seen, watch
from .dashboard import Dashboard

log = logging.getLogger(__name__)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful monitor``."""
    parser = argparse.ArgumentParser(prog="heedful monitor", description=__doc__.splitlines()[0])
    parser.add_argument("robot", nargs="?", default="*", help="one robot's id (default: every robot)")
    common_arguments(parser)
    args = parser.parse_args(argv)
    setup_logging("WARNING" if args.log_level.upper() == "INFO" else args.log_level)
    stop = stop_on_signals()
    session = open_session(args, stop, "heedful monitor")  # a HeedfulError is one line and its exit code (services/cli.py)
    dashboard = Dashboard()
    inbox: Inbox[Seen | Alive] = Inbox()
    with session:
        watch(session, inbox.put, args.robot)
        with Live(dashboard.render(), console=Console(), refresh_per_second=4, screen=False) as live:
            next_draw = 0.0
            while not stop.is_set():
                item = inbox.get(timeout=0.1)
                if item is not None:
                    dashboard.classroom.apply(item)
                if time.monotonic() >= next_draw:
                    live.update(dashboard.render())
                    next_draw = time.monotonic() + 0.25
    return 0
