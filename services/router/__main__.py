"""``heedful router``: a Zenoh router session that the robots and laptops connect to.

On the GPU host: ``heedful router --listen tcp/0.0.0.0:7447`` (or the host
profile in ``deploy/zenoh/``). Without options it listens on this machine
only, which is what the demo needs.
"""

from __future__ import annotations

import argparse
import logging
from collections.abc import Sequence

import zenoh

from heedful.shared import systemd
from heedful.shared.bus import zenoh_config
from heedful.shared.errors import HeedfulError
from heedful.shared.service import setup_logging, stop_on_signals

log = logging.getLogger(__name__)
DEFAULT_LISTEN = "tcp/127.0.0.1:7447"


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful router``."""
    parser = argparse.ArgumentParser(prog="heedful router", description=__doc__.splitlines()[0])
    parser.add_argument("--zenoh-config", help="a router json5 profile; --listen overrides its endpoints")
    parser.add_argument("--listen", action="append", default=[], metavar="ENDPOINT")
    parser.add_argument("--log-level", default="INFO")
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    listen = args.listen or ([] if args.zenoh_config else [DEFAULT_LISTEN])
    stop = stop_on_signals()
    try:
        conf = zenoh_config(args.zenoh_config, mode="router", listen=listen)
        if not args.zenoh_config:
            conf.insert_json5("connect/endpoints", "[]")
        session = zenoh.open(conf)
    except (HeedfulError, zenoh.ZError) as exc:
        log.error("cannot start the router: %s", exc)
        return 2
    with session:
        log.info("router listening on %s", ", ".join(listen) or "its profile's endpoints")
        systemd.notify("READY=1")
        systemd.watchdog(lambda: not session.is_closed(), stop)
        stop.wait()
    log.info("router stopped")
    return 0
