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
import stat
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Literal

import msgspec
import uvicorn
from msgspec import Meta

from heedful.shared import config as cfg
from heedful.shared import topics
from heedful.shared.config import Settings, override
from heedful.shared.errors import ConfigError
from heedful.shared.paths import data_dir
from heedful.shared.service import SECTIONS, common_arguments, open_session, setup_logging, stop_on_signals

from ..classroom import SERVICES
from .app import Options, build
from .guard import Logins, is_loopback, weak_password

log = logging.getLogger(__name__)
PASSWORD_ENV = "HEEDFUL_DASHBOARD_PASSWORD"
#: A robot's services, as its deploy profile (deploy/systemd/heedful-pi.target) starts them.
Service = Literal["sensing", "engagement", "quiz", "speech_out", "speech_in", "marty", "logger"]


class DashboardConfig(Settings, frozen=True, kw_only=True):
    """The ``[dashboard]`` table of a host config file."""

    #: Where the page listens: loopback unless a tablet must reach it (then a password is required).
    host: str = "127.0.0.1"
    port: Annotated[int, Meta(ge=1, le=65535)] = 8080
    #: A file holding the login password (mode 0600); never the password itself here.
    password_file: str = ""
    #: Serve HTTPS with this certificate and key, so the password does not cross the room in clear.
    tls_cert: str = ""
    tls_key: str = ""
    #: A TLS reverse proxy (nginx, Caddy) serves the page to the room: a login and a Secure cookie, as beyond loopback.
    behind_proxy: bool = False
    #: Which robots to show: one id, or ``*`` for every robot.
    robot: str = "*"
    #: Where speech-out keeps the robot's voice files, deleted with their session.
    voice_dir: str = ""
    #: The services every robot should run (the Pi's deploy profile starts all seven); one missing is flagged.
    expect: Annotated[list[Service], Meta(max_length=16)] = msgspec.field(default_factory=lambda: list(SERVICES))
    #: ... and for a robot that runs fewer (or other) services: ``{"marty-3" = ["sensing", "quiz"]}``.
    expect_by_robot: Annotated[dict[str, Annotated[list[Service], Meta(max_length=16)]], Meta(max_length=1000)] = {}


def beyond_loopback(config: DashboardConfig) -> bool:
    """Someone other than this machine's users can reach the page (it listens wide, or a proxy serves it)."""
    return config.behind_proxy or not is_loopback(config.host)


def read_password_file(path: str, *, strict: bool) -> str:
    """The password in ``path``; ``strict`` (beyond loopback): only its owner may read the file."""
    file = Path(path)
    try:
        mode = file.stat().st_mode
        password = file.read_text(encoding="utf-8").strip()
    except OSError as exc:
        raise ConfigError("dashboard.password_file", f"cannot read {path}: {exc}") from exc
    if not password:
        raise ConfigError("dashboard.password_file", f"{path} is empty")
    if strict and mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise ConfigError("dashboard.password_file",
                          f"{path} is mode {stat.S_IMODE(mode):04o}: others can read it; `chmod 600 {path}`")
    return password


def password_for(config: DashboardConfig) -> str | None:
    """The login password, or ``None`` when no login is asked (loopback and none given).

    Beyond loopback: a password of at least 12 characters that is no
    placeholder, from a file only its owner can read, and HTTPS (or a TLS
    proxy) so that the cookie is ``Secure``.
    """
    wide = beyond_loopback(config)
    where = f"on {config.host}, beyond loopback" if not is_loopback(config.host) else "behind a proxy, to the room"
    password: str | None = None
    if config.password_file:
        password = read_password_file(config.password_file, strict=wide)
    elif os.environ.get(PASSWORD_ENV):
        if wide:
            raise ConfigError("dashboard.password_file", f"the page would listen {where}: the password comes from a file "
                              f"only you can read (--password-file FILE, mode 0600), not ${PASSWORD_ENV}")
        password = os.environ[PASSWORD_ENV]
    if wide:
        if password is None:
            raise ConfigError("dashboard.password_file", f"the page would listen {where}: give a login password "
                              "(--password-file FILE, mode 0600)")
        problem = weak_password(password)
        if problem:
            raise ConfigError("dashboard.password_file", f"the password in {config.password_file} {problem}")
    if config.robot != "*" and not topics.valid_robot_id(config.robot):
        raise ConfigError("dashboard.robot", f"{config.robot!r} is neither '*' nor a robot id")
    if bool(config.tls_cert) != bool(config.tls_key):
        raise ConfigError("dashboard.tls_key" if config.tls_cert else "dashboard.tls_cert", "TLS needs both a certificate and its key")
    if wide and not config.tls_cert and not config.behind_proxy:
        raise ConfigError("dashboard.tls_cert", f"the page would listen {where} without TLS: the password and the login cookie "
                          "would cross the room in clear; give --tls-cert and --tls-key, or --behind-proxy when a TLS "
                          "reverse proxy serves the page (deploy/README.md)")
    for robot in config.expect_by_robot:
        if not topics.valid_robot_id(robot):
            raise ConfigError(f"dashboard.expect_by_robot.{robot}", "is not a robot id")
    return password


def _services(text: str) -> list[str]:
    names = [name.strip().replace("-", "_") for name in text.split(",") if name.strip()]
    unknown = [name for name in names if name not in SERVICES]
    if unknown:
        raise argparse.ArgumentTypeError(f"{', '.join(unknown)}: not a robot's service ({', '.join(SERVICES)})")
    return names


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--host", help="address to listen on (default 127.0.0.1)")
    parser.add_argument("--port", type=int, help="port to listen on (default 8080)")
    parser.add_argument("--password-file", help="file with the login password, mode 0600 (required beyond loopback)")
    parser.add_argument("--tls-cert", help="serve HTTPS with this certificate (PEM)")
    parser.add_argument("--tls-key", help="... and this private key (PEM)")
    parser.add_argument("--behind-proxy", action="store_true", default=None,
                        help="a TLS reverse proxy serves the page: ask a login and send Secure cookies")
    parser.add_argument("--robot", help="show one robot (default: every robot)")
    parser.add_argument("--expect", type=_services, metavar="SERVICE,...",
                        help=f"the services every robot should run (default: {','.join(SERVICES)})")


def apply(config: DashboardConfig, args: argparse.Namespace) -> DashboardConfig:
    return override(config, host=args.host, port=args.port, password_file=args.password_file, tls_cert=args.tls_cert,
                    tls_key=args.tls_key, behind_proxy=args.behind_proxy, robot=args.robot, expect=args.expect)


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
    loopback_names = ["127.0.0.1", "localhost", "::1", config.host]
    options = Options(
        robot=config.robot, secure_cookie=tls or config.behind_proxy,
        voice_dir=Path(config.voice_dir) if config.voice_dir else data_dir() / "speech-out",
        # On loopback, refuse other host names: no DNS-rebinding site can reach the page.
        allowed_hosts=tuple(loopback_names) if not beyond_loopback(config) else ("*",),
        expected=tuple(config.expect), expected_by_robot={robot: list(services) for robot, services in config.expect_by_robot.items()},
    )
    with session:
        app = build(session, logins, options=options)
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
