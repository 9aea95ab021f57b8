"""Reaching the router: endpoints checked before use, a session opened however
long the router takes to come, and a log line whenever it goes or comes back.

Every process that joins the bus opens its session here
(:func:`heedful.shared.service.open_session`). A robot booting before the GPU
host, or a laptop whose router is not up yet, is not an error: the process
says within seconds that it cannot reach the router, names the endpoint and
what to check, and keeps trying. Only once connected does a service say
"ready". A router that goes away later is logged as lost, and as reached again
when it returns; Zenoh reconnects by itself.
"""

from __future__ import annotations

import logging
import re
import threading
import time
from collections.abc import Sequence

import msgspec
import zenoh

from . import systemd
from .errors import ConfigError, HeedfulError

log = logging.getLogger(__name__)

#: Say that the router cannot be reached this soon after the first try (the bound from a start is 5 s,
#: and a loaded Pi takes a second or two to import), then this often.
FIRST_WARNING_SEC = 2.0
REPEAT_WARNING_SEC = 30.0
RETRY_SEC = 1.0

#: Link protocols whose address is ``host:port``.
_HOST_PORT = ("tcp", "udp", "tls", "quic", "ws")
_ADDRESS = re.compile(r"^(?P<host>\[[0-9A-Fa-f:.]+\]|[^\[\]:/\s]+):(?P<port>\d{1,5})$")


class SessionOpenError(HeedfulError):
    """The session could not be opened for a reason other than a router that is not there yet
    (a listening port taken, a certificate that cannot be read)."""

    exit_code = 2


class EndpointError(ConfigError):
    """An endpoint that is not ``PROTOCOL/HOST:PORT``; the message starts with the flag or field."""

    def __init__(self, field: str, problem: str) -> None:
        super().__init__(field, problem)
        self.args = (f"{field} {problem}",)


class StoppedWaiting(HeedfulError):
    """SIGTERM or SIGINT came before the router was reached: a clean stop, not a failure."""

    exit_code = 0


def check_endpoint(endpoint: str, field: str, *, listening: bool = False) -> None:
    """Raise :class:`EndpointError` (a ``ConfigError``) naming ``field`` when ``endpoint`` is not ``proto/host:port``.

    Zenoh itself only says "Unable to connect to any of [...]" for a missing
    port, which reads like a network problem rather than a typo.
    """
    proto, slash, rest = endpoint.partition("/")
    address = re.split(r"[?#]", rest, maxsplit=1)[0]
    if not slash or not proto or not address:
        raise EndpointError(field, f"{endpoint!r} is not an endpoint: write PROTOCOL/HOST:PORT, e.g. tcp/192.0.2.10:7447")
    if proto not in _HOST_PORT:
        return  # unixsock-stream/PATH, serial/..., vsock/...: Zenoh checks those
    match = _ADDRESS.match(address)
    if match is None:
        example = f"{proto}/{address.rstrip(':')}:7447"
        raise EndpointError(field, f"{endpoint!r} has no port: write {example} (7447 is the router's usual port)")
    port = int(match["port"])
    if port > 65535 or (port == 0 and not listening):
        raise EndpointError(field, f"{endpoint!r}: port {port} is not a port to connect to (1 to 65535; the router's is usually 7447)")


def check_endpoints(conf: zenoh.Config) -> None:
    """Check every connect and listen endpoint of a Zenoh config (the flags' and the file's)."""
    for section, listening in (("connect", False), ("listen", True)):
        for endpoint in endpoints_of(conf, section):
            check_endpoint(endpoint, f"zenoh.{section}.endpoints", listening=listening)


def endpoints_of(conf: zenoh.Config, section: str = "connect") -> list[str]:
    """The config's ``connect`` (or ``listen``) endpoints as a flat list.

    Zenoh accepts a list, or a table by mode (``{router: [...], peer: [...]}``)."""
    value = msgspec.json.decode(conf.get_json(f"{section}/endpoints"))
    if isinstance(value, dict):
        mode = msgspec.json.decode(conf.get_json("mode")) or "peer"
        value = value.get(mode, [])
    return [str(v) for v in value or []]


def connected(session: zenoh.Session) -> bool:
    """Whether the session has reached a router or another peer."""
    info = session.info
    return bool(list(info.routers_zid()) or list(info.peers_zid()))


def _unreachable(who: str, endpoints: Sequence[str], why: str, user: str) -> None:
    where = ", ".join(endpoints) or "(none configured)"
    login = f" If it is, the router may refuse this profile's login (user {user})." if user else ""
    log.warning("%s cannot reach the router at %s%s; still trying. Is `heedful router` running there? "
                "Point at it with --connect tcp/HOST:7447 or --zenoh-config FILE (deploy/zenoh/).%s",
                who, where, f" ({why})" if why else "", login)
    systemd.notify(f"STATUS=waiting for the router at {where}")


def open_connected(conf: zenoh.Config, who: str, stop: threading.Event | None = None) -> zenoh.Session | None:
    """Open a session and wait until it reaches the router; ``None`` if ``stop`` is set first.

    A client cannot open a session without its router, so the open is retried
    every second; a peer opens at once and Zenoh connects in the background,
    so the wait is for the first router or peer. Either way the process says
    so at ``FIRST_WARNING_SEC`` and every ``REPEAT_WARNING_SEC`` after.
    A config or listening problem (a port taken, a bad certificate) is not
    waited on: it raises :class:`SessionOpenError` with Zenoh's words.
    """
    stop = stop or threading.Event()
    check_endpoints(conf)
    endpoints = endpoints_of(conf)
    user = msgspec.json.decode(conf.get_json("transport/auth/usrpwd/user")) or ""
    started = time.monotonic()
    warn_at = started + FIRST_WARNING_SEC
    warned = False
    session: zenoh.Session | None = None
    why = ""
    while not stop.is_set():
        if session is None:
            try:
                session = zenoh.open(conf)
            except zenoh.ZError as exc:
                text = str(exc)
                if "Unable to connect" not in text:
                    raise SessionOpenError(f"{who} cannot open its Zenoh session: {text.split(' at /')[0]}") from exc
                why = "nothing answered"
        if session is not None and (not endpoints or connected(session)):
            if warned:
                log.info("%s reached the router at %s after %.0f s", who, ", ".join(endpoints), time.monotonic() - started)
                systemd.notify("STATUS=connected")
            return session
        now = time.monotonic()
        if now >= warn_at:
            _unreachable(who, endpoints, why, str(user))
            warned, warn_at = True, now + REPEAT_WARNING_SEC
        # Waiting extends systemd's start timeout, so a robot that boots before its host is not restarted in a loop.
        systemd.notify(f"EXTEND_TIMEOUT_USEC={int((RETRY_SEC + 5) * 1e6)}")
        stop.wait(RETRY_SEC if session is None else 0.1)
    if session is not None:
        session.close()
    return None


def watch_connection(session: zenoh.Session, who: str, endpoints: Sequence[str], stop: threading.Event,
                     period: float = 1.0) -> threading.Thread:
    """Log when the router goes away and when it is reached again (a thread until ``stop``)."""
    where = f"the router at {', '.join(endpoints)}" if endpoints else "its router"

    def watch() -> None:
        up = True
        while not stop.wait(period):
            try:
                now_up = not session.is_closed() and connected(session)
            except zenoh.ZError:
                return
            if now_up != up:
                up = now_up
                if up:
                    log.info("%s reached %s again", who, where)
                else:
                    log.warning("%s lost %s; still trying to reconnect", who, where)

    thread = threading.Thread(target=watch, name=f"{who}-connection", daemon=True)
    thread.start()
    return thread
