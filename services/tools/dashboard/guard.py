"""Who may use the page, and what other sites may not make a browser do with it.

- On loopback nobody else can reach the page, so no login; beyond loopback a
  password (from a file or ``$HEEDFUL_DASHBOARD_PASSWORD``, never the repo)
  opens a session cookie (random, HttpOnly, SameSite=Strict, kept in memory).
- Every request that changes something (a control, a delete) must carry the
  ``X-Heedful`` header and a JSON body: another site's page cannot send
  either without a CORS preflight, which this server never grants.
- A strict Content-Security-Policy: the page runs only its own script.
- A request body is read only up to :data:`MAX_BODY` bytes (413 beyond,
  before the application sees it), so a huge upload costs no memory.
- Wrong passwords are slowed and then locked out (:class:`LoginLimiter`):
  per client address, and for every client once guesses come from many.
"""

from __future__ import annotations

import hmac
import ipaddress
import math
import secrets
import time
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from starlette.types import ASGIApp, Receive, Scope, Send

COOKIE = "heedful_login"
#: The header a changing request must carry.
CHANGE_HEADER = b"x-heedful"
#: Paths reachable without logging in: the login form and what it needs.
OPEN_PATHS = ("/login", "/static/style.css", "/static/login.js")
SESSION_SEC = 12 * 3600
PAGE_POLICY = "default-src 'self'; img-src 'self' data:; style-src 'self'; frame-ancestors 'none'; form-action 'self'"
#: The session report is one generated file with inline styles and images.
REPORT_POLICY = "default-src 'none'; style-src 'unsafe-inline'; img-src data:; frame-ancestors 'none'"
#: The largest request body read: every body the page sends (a password, a flag, an id) is a few dozen bytes.
MAX_BODY = 16 * 1024
#: Beyond loopback a password is at least this long.
MIN_PASSWORD = 12
#: Passwords that are a template's or everybody's first guess, never a classroom's secret.
WEAK_PASSWORDS = frozenset({
    "changeme", "change-me", "change me", "password", "passw0rd", "password1", "password123", "placeholder", "secret",
    "letmein", "qwerty", "qwertyuiop", "123456789012", "1234567890", "admin", "administrator", "heedful", "marty",
    "teacher", "classroom", "dashboard", "welcome",
})


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an address or ``localhost``) is reachable only from this machine."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


class Logins:
    """The password and the cookies it has opened."""

    def __init__(self, password: str | None) -> None:
        self.password = password
        self._tokens: dict[str, float] = {}

    @property
    def required(self) -> bool:
        """A login is asked for (the page listens beyond loopback)."""
        return self.password is not None

    def open(self, password: str, now: float | None = None) -> str | None:
        """A new cookie value for the right password, else ``None``."""
        if self.password is None or not hmac.compare_digest(password.encode(), self.password.encode()):
            return None
        now = now or time.time()
        self._tokens = {t: expires for t, expires in self._tokens.items() if expires >= now}
        token = secrets.token_urlsafe(32)
        self._tokens[token] = now + SESSION_SEC
        return token

    def valid(self, token: str | None, now: float | None = None) -> bool:
        """Whether a cookie value is a live login (always, when none is required)."""
        if not self.required:
            return True
        expires = self._tokens.get(token or "")
        if expires is None:
            return False
        if expires < (now or time.time()):
            del self._tokens[token or ""]
            return False
        return True

    def close(self, token: str | None) -> None:
        """Log out."""
        self._tokens.pop(token or "", None)


def weak_password(password: str) -> str:
    """Why ``password`` is not good enough beyond loopback, or ``""`` when it is."""
    if len(password) < MIN_PASSWORD:
        return f"is {len(password)} characters: beyond loopback it needs {MIN_PASSWORD} or more"
    lowered = password.strip().lower()
    placeholder = ("set-on-", "changeme", "change-me", "password", "placeholder", "secret", "xxx")
    if lowered in WEAK_PASSWORDS or lowered.startswith(placeholder) or len(set(lowered)) <= 2:
        return "is a placeholder or a first guess, not a secret"
    return ""


@dataclass
class _Failures:
    count: int = 0
    #: No attempt is checked before this time (monotonic).
    locked_until: float = 0.0


class LoginLimiter:
    """How many wrong passwords a client may try, and when it may try again.

    A client's attempts are checked one at a time (:meth:`admit` holds the
    client until the answer), and each wrong password is answered after
    :attr:`DELAY_SEC`. After :attr:`FREE_FAILURES` in a row the client is
    locked out for :attr:`LOCK_SEC`, doubled for each further failure (at most
    :attr:`MAX_LOCK_SEC`). Guesses spread over many addresses meet a limit for
    every client: past :attr:`ROOM_FAILURES` wrong passwords in
    :attr:`ROOM_WINDOW_SEC`, nobody's attempt is checked for :attr:`LOCK_SEC`
    (a teacher already logged in keeps the page). A right password clears its
    client's count. While locked an attempt is refused unchecked, so a lockout
    tells a guesser nothing.
    """

    DELAY_SEC = 1.0
    FREE_FAILURES = 5
    LOCK_SEC = 60.0
    MAX_LOCK_SEC = 15 * 60.0
    ROOM_FAILURES = 30
    ROOM_WINDOW_SEC = 60.0
    #: Clients remembered; the oldest is forgotten first.
    CLIENTS = 4096

    def __init__(self, *, delay_sec: float = DELAY_SEC, clock: Callable[[], float] = time.monotonic) -> None:
        self.delay_sec = delay_sec
        self._clock = clock
        self._clients: OrderedDict[str, _Failures] = OrderedDict()
        self._room: list[float] = []
        self._room_locked_until = 0.0

    def wait(self, client: str, now: float | None = None) -> float:
        """Seconds before ``client``'s next attempt may be checked (0: now)."""
        now = self._clock() if now is None else now
        failures = self._clients.get(client)
        mine = failures.locked_until - now if failures is not None else 0.0
        return max(0.0, mine, self._room_locked_until - now)

    def admit(self, client: str, now: float | None = None) -> float:
        """0 when ``client``'s attempt may be checked now (it is then held until answered), else the seconds to wait."""
        now = self._clock() if now is None else now
        wait = self.wait(client, now)
        if wait == 0:
            # Held: a second attempt sent alongside waits for this one's answer.
            self._entry(client).locked_until = now + self.delay_sec + 30.0
        return wait

    def failed(self, client: str, now: float | None = None) -> None:
        """A wrong password from ``client`` (answered now)."""
        now = self._clock() if now is None else now
        failures = self._entry(client)
        failures.count += 1
        over = failures.count - self.FREE_FAILURES
        failures.locked_until = now if over < 0 else now + min(self.MAX_LOCK_SEC, self.LOCK_SEC * 2 ** min(over, 20))
        self._room = [t for t in self._room if t > now - self.ROOM_WINDOW_SEC] + [now]
        if len(self._room) >= self.ROOM_FAILURES:
            self._room_locked_until = now + self.LOCK_SEC
            self._room.clear()

    def succeeded(self, client: str) -> None:
        """The right password from ``client``: its count starts again."""
        self._clients.pop(client, None)

    def _entry(self, client: str) -> _Failures:
        failures = self._clients.pop(client, None) or _Failures()
        self._clients[client] = failures
        while len(self._clients) > self.CLIENTS:
            self._clients.popitem(last=False)
        return failures


def retry_after(seconds: float) -> str:
    """A ``Retry-After`` header's value: whole seconds, at least one."""
    return str(max(1, math.ceil(seconds)))


def _cookie(headers: list[tuple[bytes, bytes]]) -> str | None:
    for name, value in headers:
        if name == b"cookie":
            for part in value.decode("latin-1").split(";"):
                key, _, val = part.strip().partition("=")
                if key == COOKIE:
                    return val
    return None


class Guard:
    """ASGI middleware: login, the change header, and the security headers on every answer."""

    def __init__(self, app: ASGIApp, logins: Logins, max_body: int = MAX_BODY) -> None:
        self.app = app
        self.logins = logins
        self.max_body = max_body

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        path: str = scope["path"]
        headers: list[tuple[bytes, bytes]] = scope["headers"]
        if path not in OPEN_PATHS and not self.logins.valid(_cookie(headers)):
            if path.startswith("/api/"):
                await _plain(send, 401, b"log in first")
            else:
                await _plain(send, 303, b"", location=b"/login")
            return
        if scope["method"] not in ("GET", "HEAD"):
            names = {name for name, _ in headers}
            content_type = dict(headers).get(b"content-type", b"")
            if CHANGE_HEADER not in names or not content_type.startswith(b"application/json"):
                await _plain(send, 403, b"a change needs the X-Heedful header and a JSON body")
                return
            receive = await self._bounded(dict(headers).get(b"content-length"), receive)
            if receive is None:
                await _plain(send, 413, f"a request body is at most {self.max_body} bytes".encode())
                return
        policy = (REPORT_POLICY if path.endswith("/report") else PAGE_POLICY).encode()

        async def send_with_headers(message: dict[str, Any]) -> None:
            if message["type"] == "http.response.start":
                message["headers"] = [*message.get("headers", []), (b"content-security-policy", policy),
                                      (b"x-content-type-options", b"nosniff"), (b"referrer-policy", b"no-referrer"),
                                      (b"cache-control", b"no-store")]
            await send(message)

        await self.app(scope, receive, send_with_headers)


    async def _bounded(self, length: bytes | None, receive: Receive) -> Receive | None:
        """A ``receive`` that replays the body read here, or ``None`` when it is too large.

        A stated length over the cap is refused before a byte is read; a body
        without one (chunked) is read up to the cap and refused past it.
        """
        if length is not None:
            try:
                if int(length) > self.max_body:
                    return None
            except ValueError:
                return None
        read: list[dict[str, Any]] = []
        size = 0
        while True:
            message = await receive()
            read.append(message)
            if message["type"] != "http.request":
                break
            size += len(message.get("body", b""))
            if size > self.max_body:
                return None
            if not message.get("more_body", False):
                break

        async def replay() -> dict[str, Any]:
            return read.pop(0) if read else await receive()

        return replay


async def _plain(send: Send, status: int, body: bytes, *, location: bytes = b"") -> None:
    headers = [(b"content-type", b"text/plain; charset=utf-8"), (b"content-length", str(len(body)).encode())]
    if status == 413:
        headers.append((b"connection", b"close"))  # the rest of the body is never read
    if location:
        headers.append((b"location", location))
    await send({"type": "http.response.start", "status": status, "headers": headers})
    await send({"type": "http.response.body", "body": body})
