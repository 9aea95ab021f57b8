"""The Foxglove bridge's front door beyond loopback: a password, over TLS.

The Foxglove WebSocket protocol has no login, and what the bridge carries
includes what the children say. So beyond loopback the SDK's server listens
on loopback only, and this gate listens on the wide address: it serves
``wss://`` (the password never crosses the room in clear), takes the
password from the connection URL (``wss://host:8765/?password=...``, which
is what the Foxglove app can send) or an ``Authorization: Bearer`` header,
compares it in constant time, slows and then locks out a client that keeps
guessing, and relays an accepted connection to the SDK's server frame by frame.
"""

from __future__ import annotations

import asyncio
import logging
import ssl
import threading
import time
from dataclasses import dataclass
from http import HTTPStatus
from urllib.parse import parse_qs, urlsplit

from heedful.shared.passwords import same_password

log = logging.getLogger(__name__)

#: The Foxglove SDK's subprotocols (the newer first).
SUBPROTOCOLS = ("foxglove.sdk.v1", "foxglove.websocket.v1")
#: Wrong passwords a client may give before it is locked out for ``LOCKOUT_SEC``.
MAX_FAILURES = 5
LOCKOUT_SEC = 60.0
#: Each wrong password costs its sender this long before the answer.
FAILURE_DELAY_SEC = 1.0


@dataclass
class _Failures:
    count: int = 0
    locked_until: float = 0.0


class PasswordGate:
    """Listens on ``host:port`` with TLS; relays connections that give ``password`` to ``ws://127.0.0.1:<inner_port>``."""

    def __init__(self, host: str, port: int, inner_port: int, password: str, tls: ssl.SSLContext) -> None:
        self.host, self.port, self.inner_port = host, port, inner_port
        self._password = password
        self._tls = tls
        self._failures: dict[str, _Failures] = {}
        self.refused = 0
        self.accepted = 0
        self._loop = asyncio.new_event_loop()
        self._started = threading.Event()
        self._stop: asyncio.Event | None = None
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="foxglove-gate", daemon=True)

    def start(self, timeout: float = 10.0) -> int:
        """Start listening; returns the port (``port`` 0 picks a free one). Raises ``OSError`` if it cannot listen."""
        self._thread.start()
        if not self._started.wait(timeout):
            raise OSError(f"the gate did not start listening on {self.host}:{self.port} in {timeout:g} s")
        if self._error is not None:
            raise OSError(str(self._error)) from self._error
        return self.port

    def stop(self) -> None:
        """Close the listener and every relayed connection."""
        if self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        self._thread.join(timeout=5)

    def _run(self) -> None:
        asyncio.set_event_loop(self._loop)
        try:
            self._loop.run_until_complete(self._serve())
        except BaseException as exc:  # noqa: BLE001 - handed to start(), which raises it in the caller
            self._error = exc
            self._started.set()
        finally:
            self._loop.close()

    async def _serve(self) -> None:
        from websockets.asyncio.server import serve

        self._stop = asyncio.Event()
        async with serve(self._relay, self.host, self.port, ssl=self._tls, process_request=self._check,
                         subprotocols=list(SUBPROTOCOLS), max_size=2**20) as server:  # type: ignore[arg-type]
            self.port = next(iter(server.sockets)).getsockname()[1]
            self._started.set()
            await self._stop.wait()

    async def _check(self, connection, request):  # noqa: ANN001, ANN202 - websockets' process_request signature
        """Refuse the upgrade unless the password is right (and the client not locked out)."""
        client = str(connection.remote_address[0]) if connection.remote_address else "?"
        failures = self._failures.setdefault(client, _Failures())
        now = time.monotonic()
        if failures.locked_until > now:
            self.refused += 1
            return connection.respond(
                HTTPStatus.TOO_MANY_REQUESTS, f"locked out for {failures.locked_until - now:.0f} s after wrong passwords\n"
            )
        given = parse_qs(urlsplit(request.path).query).get("password", [""])[0]
        header = request.headers.get("Authorization", "")
        if not given and header.startswith("Bearer "):
            given = header.removeprefix("Bearer ")
        if given and same_password(given, self._password):
            failures.count = 0
            return None
        self.refused += 1
        failures.count += 1
        if failures.count >= MAX_FAILURES:
            failures.count, failures.locked_until = 0, now + LOCKOUT_SEC
            log.warning("foxglove: %s gave %d wrong passwords; locked out for %g s", client, MAX_FAILURES, LOCKOUT_SEC)
        await asyncio.sleep(FAILURE_DELAY_SEC)
        return connection.respond(HTTPStatus.UNAUTHORIZED, "a password is needed: wss://HOST:PORT/?password=...\n")

    async def _relay(self, outer) -> None:  # noqa: ANN001 - a websockets ServerConnection
        from websockets.asyncio.client import connect
        from websockets.exceptions import ConnectionClosed

        self.accepted += 1
        subprotocols = [outer.subprotocol] if outer.subprotocol else list(SUBPROTOCOLS)
        async with connect(f"ws://127.0.0.1:{self.inner_port}", subprotocols=subprotocols, max_size=None) as inner:

            async def pump(source, sink) -> None:  # noqa: ANN001
                try:
                    async for frame in source:
                        await sink.send(frame)
                except ConnectionClosed:
                    pass
                finally:
                    await sink.close()

            await asyncio.gather(pump(outer, inner), pump(inner, outer))


def tls_context(cert: str, key: str) -> ssl.SSLContext:
    """A server TLS context from PEM files (raises ``OSError`` or ``ssl.SSLError`` naming the problem)."""
    context = ssl.SSLContext(ssl.PROTOCOL_TLS_SERVER)
    context.minimum_version = ssl.TLSVersion.TLSv1_2
    context.load_cert_chain(cert, key)
    return context
