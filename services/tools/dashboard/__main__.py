"""Serve the teacher's classroom page: every robot live, its quiz and motors, the sessions.

``heedful dashboard --zenoh-config deploy/zenoh/laptop.json5``, then open
http://127.0.0.1:8080 (``--host 0.0.0.0`` for a tablet, with a password).

One card per robot, live; pause or resume a robot's quiz and stop its motors;
the recorded sessions with their reports. Everything the page needs is served
from this package: it works in a classroom with no internet.
"""

from __future__ import annotations

import argparse
import asyncio
import errno
import logging
import os
import socket
from pathlib import Path
from typing import Annotated, Sequence

import uvicorn
from msgspec import Meta

from heedful.shared import config as cfg
from heedful.shared import topics
from heedful.shared.config import Settings, override
from heedful.shared.errors import ConfigError
from heedful.shared.paths import data_dir
from heedful.shared.service import SECTIONS, common_arguments, open_session, setup_logging, stop_on_signals

from .app import build
from .guard import Logins, is_loopback

log = logging.getLogger(__name__)
PASSWORD_ENV = "HEEDFUL_DASHBOARD_PASSWORD"


class DashboardConfig(Settings, frozen=True, kw_only=True):
    """The ``[dashboard]`` table of a host config file."""

    #: Where the page listens: loopback unless a tablet must reach it (then a password is required).
    host: str = "127.0.0.1"
    port: Annotated[int, Meta(ge=1, le=65535)] = 8080
    #: A file holding the login password (or ``$HEEDFUL_DASHBOARD_PASSWORD``); never the password itself here.
    password_file: str = ""
    #: Serve HTTPS with this certificate and key, so the password does not cross the room in clear.
    tls_cert: str = ""
    tls_key: str = ""
    #: Which robots to show: one id, or ``*`` for every robot.
    robot: str = "*"
    #: Where speech-out keeps the robot's voice files, deleted with their session.
    voice_dir: str = ""


def password_for(config: DashboardConfig) -> str | None:
    """The login password, or ``None`` when no login is asked (loopback and none given)."""
    password: str | None = None
    if config.password_file:
        try:
            password = Path(config.password_file).read_text(encoding="utf-8").strip()
        except OSError as exc:
            raise ConfigError("dashboard.password_file", f"cannot read {config.password_file}: {exc}") from exc
        if not password:
            raise ConfigError("dashboard.password_file", f"{config.password_file} is empty")
    elif os.environ.get(PASSWORD_ENV):
        password = os.environ[PASSWORD_ENV]
    if password is None and not is_loopback(config.host):
        raise ConfigError("dashboard.password_file",
                          f"the page would listen on {config.host}, beyond loopback: give a login password "
                          f"(--password-file FILE or ${PASSWORD_ENV})")
    if config.robot != "*" and not topics.valid_robot_id(config.robot):
        raise ConfigError("dashboard.robot", f"{config.robot!r} is neither '*' nor a robot id")
    if bool(config.tls_cert) != bool(config.tls_key):
        raise ConfigError("dashboard.tls_key" if config.tls_cert else "dashboard.tls_cert", "TLS needs both a certificate and its key")
    return password


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, help="port to listen on (default 8080)")
    parser.add_argument("--password-file", help="file with the login password (required beyond loopback)")
    parser.add_argument("--tls-cert", help="serve HTTPS with this certificate (PEM)")
    parser.add_argument("--tls-key", help="... and this private key (PEM)")
    parser.add_argument("--robot", help="show one robot (default: every robot)")


def apply(config: DashboardConfig, args: argparse.Namespace) -> DashboardConfig:
    return override(config, host=args.host, port=args.port, password_file=args.password_file,
                    tls_cert=args.tls_cert, tls_key=args.tls_key, robot=args.robot)


def port_free(host: str, port: int) -> None:
    """Raise ``ConfigError`` naming ``--port`` when another program already listens there
    (uvicorn would only log ``[Errno 98]`` and exit)."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind((host, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise ConfigError("dashboard.port", f"{host}:{port} is already in use (another dashboard?): stop it, "
                                  f"or choose another port with --port {port + 1 if port < 65535 else 8081}") from exc
            raise ConfigError("dashboard.host", f"cannot listen on {host}:{port}: {exc.strerror}") from exc


async def serve(server: uvicorn.Server, url: str) -> None:
    """Run the server; say where once it listens (tests and scripts wait for that line)."""
    task = asyncio.create_task(server.serve())
    while not server.started and not task.done():
        await asyncio.sleep(0.05)
    if server.started:
        log.info("dashboard on %s", url)
    await task


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful dashboard``."""
    parser = argparse.ArgumentParser(prog="heedful dashboard", description=__doc__.splitlines()[0])
    common_arguments(parser)
    add_arguments(parser)
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    # A HeedfulError (a bad setting, named) is one line and its exit code (services/cli.py).
    config = apply(cfg.load_section(cfg.read_host_file(args.config, SECTIONS), "dashboard", DashboardConfig), args)
    logins = Logins(password_for(config))
    port_free(config.host, config.port)
    stop = stop_on_signals()
    session = open_session(args, stop, "heedful dashboard")
    tls = bool(config.tls_cert)
    if not is_loopback(config.host) and not tls:
        log.warning("listening on %s without TLS: the password crosses the network in clear (--tls-cert, --tls-key)", config.host)
    loopback_names = ["127.0.0.1", "localhost", "::1", config.host]
    with session:
        app = build(session, logins, voice_dir=Path(config.voice_dir) if config.voice_dir else data_dir() / "speech-out",
                    robot=config.robot, secure_cookie=tls,
                    # On loopback, refuse other host names: no DNS-rebinding site can reach the page.
                    allowed_hosts=loopback_names if is_loopback(config.host) else ["*"])
        server = uvicorn.Server(uvicorn.Config(
            app, host=config.host, port=config.port, log_level="warning", access_log=False, lifespan="on",
            timeout_graceful_shutdown=1, ssl_certfile=config.tls_cert or None, ssl_keyfile=config.tls_key or None,
        ))
        url = f"{'https' if tls else 'http'}://{config.host}:{config.port}"
        # uvicorn stops gracefully on SIGTERM/SIGINT, then raises the signal again
        # for the handler it found: ours only logs it, so the exit is a clean 0.
        stop_on_signals()
        asyncio.run(serve(server, url))
    log.info("dashboard stopped")
    return 0
