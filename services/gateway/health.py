"""Whether the gateway's model servers answer, told on the bus (issue 29).

A gateway whose model server is dead answers every trigger with a fallback.
It must say so where a teacher looks: :class:`Health` publishes a
``GatewayStatus`` on ``heedful/<gateway id>/gateway/status`` whenever a
backend goes down or comes back, and every few seconds besides (a dashboard
that joins late sees it), and it keeps trying: a down backend is probed every
second, and an embedded server whose process died is started again.

The gateway says "ready" (its liveliness token) only once every backend has
answered; until then, and while one is down, it still answers triggers, with
fallbacks, so no robot waits on it.
"""

from __future__ import annotations

import asyncio
import logging
import threading
import time
from collections.abc import Awaitable, Callable

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus
from heedful.shared.errors import LLMUnavailable

from .backend import Backend
from .embedded import EmbeddedServer
from .slots import Shed

log = logging.getLogger(__name__)

#: How often the status goes out when nothing changes.
EVERY_SEC = 5.0
#: An external backend with no request for this long is probed (when no work waits for it).
IDLE_PROBE_SEC = 5.0


class Health:
    """Watches the backends, publishes the gateway's status, restarts dead embedded servers."""

    def __init__(self, bus: Bus, gateway_id: str, backends: dict[str, Backend], *,
                 servers: dict[str, list[EmbeddedServer]] | None = None, robots: Callable[[], list[str]] = list) -> None:
        self.bus = bus
        self.gateway_id = gateway_id
        #: By backend id.
        self.backends = backends
        #: Embedded servers by the id of the backend they serve: restarted when their process dies.
        self.servers = dict(servers or {})
        self.robots = robots
        self.state: m.GatewayState = "starting"
        self._up: dict[str, bool] = {}
        self._since: dict[str, float] = {}
        self._publisher = bus.publisher(topics.GATEWAY_STATUS, gateway_id)
        self._sent = 0.0

    def status(self) -> m.GatewayStatus:
        """The status as it stands."""
        shed: dict[str, int] = {}
        for backend in {id(b): b for b in self.backends.values()}.values():
            for kind, n in backend.slots.shed.items():
                shed[kind] = shed.get(kind, 0) + n
        return m.GatewayStatus(
            gateway_id=self.gateway_id, state=self.state, robots=sorted(self.robots())[:1000], shed=shed, t=time.time(),
            backends=[m.BackendHealth(backend_id=name, model=b.model, up=self._up.get(name, False),
                                      detail="" if self._up.get(name) else b.last_error or "not answered yet",
                                      since=self._since.get(name, time.time()), slots=b.slots.capacity, busy=b.slots.busy,
                                      waiting=b.slots.waiting) for name, b in self.backends.items()],
        )

    def publish(self) -> None:
        """Send the status now."""
        self._publisher.put(self.status())
        self._sent = time.monotonic()

    def set_state(self, state: m.GatewayState) -> None:
        """Move to ``state`` and say so."""
        if state != self.state:
            self.state = state
            self.publish()

    def all_up(self) -> bool:
        """Every backend answered at its last check."""
        return bool(self._up) and all(self._up.values())

    async def check(self) -> None:
        """Probe what needs probing, restart what died, publish on any change."""
        changed = False
        for name, backend in self.backends.items():
            for server in self.servers.get(name, []):
                if server.process is None or server.process.poll() is not None:
                    code = server.process.returncode if server.process is not None else "never started"
                    log.warning("an embedded model server for %s is not running (%s); starting it again", name, code)
                    backend.last_error, backend.last_failed = f"the embedded model server is not running ({code})", time.monotonic()
                    if self._up.get(name, True):
                        self._up[name], self._since[name] = False, time.time()
                        self.publish()
                    try:
                        await asyncio.to_thread(server.restart)
                    except LLMUnavailable as exc:
                        backend.last_error, backend.last_failed = str(exc)[:300], time.monotonic()
            was = self._up.get(name)
            up = await self._probe_if_needed(name, backend, was)
            if up != was:
                changed = True
                self._up[name], self._since[name] = up, time.time()
                if up:
                    log.info("model server %s (%s) answers", name, backend.endpoint)
                else:
                    log.warning("model server %s (%s) does not answer: %s; every reply is a fallback until it does; retrying",
                                name, backend.endpoint, backend.last_error)
        if self.state in ("serving", "degraded"):
            state: m.GatewayState = "serving" if self.all_up() else "degraded"
            changed |= state != self.state
            self.state = state
        if changed or time.monotonic() - self._sent >= EVERY_SEC:
            self.publish()

    async def _probe_if_needed(self, name: str, backend: Backend, was: bool | None) -> bool:
        """Up or down: from the last request's outcome, probing only when that says
        nothing (never answered, failed since, or an external server idle for a while)."""
        embedded = name in self.servers
        idle_for = time.monotonic() - max(backend.last_ok, backend.last_failed)
        if was and backend.seems_up() and (embedded or idle_for < IDLE_PROBE_SEC):
            return True  # answering; an embedded server's death shows in its process
        try:
            async with backend.slots.hold("keep_warm", "health", time.monotonic() + 0.1):
                answered = await backend.probe()
        except Shed:
            return bool(was)  # busy with real work: no news
        if answered is None:
            return bool(was)  # too slow to tell: busy, not dead
        return answered

    async def watch(self, stop: threading.Event, when_up: Callable[[], Awaitable[None]], every: float = 1.0) -> None:
        """Until ``stop``: check every ``every`` seconds; the first time all are up, run ``when_up`` (once)."""
        started = False
        while not stop.is_set():
            await self.check()
            if not started and self.all_up():
                started = True
                await when_up()
            await asyncio.sleep(every)
