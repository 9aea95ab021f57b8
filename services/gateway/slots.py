"""The model server's slots, handed out by priority and fairly between robots (issues 25, 30).

One :class:`Slots` belongs to each backend's client (``Backend.slots``): every
request to that model server, a fired trigger's, a child's question's, a
reply prepared ahead or a keep-warm request, waits here for one of the
server's real slots. Who goes next when a slot frees:

1. the kind of work, in :data:`KINDS` order (a fired trigger first, keep-warm last);
2. within a kind, the robot holding the fewest slots now, then the one served
   longest ago, so one busy robot cannot starve a quiet one;
3. then arrival order.

Work is shed, and counted by kind, when its deadline passes while it waits,
when the queue is full (the lowest kind goes first), or, for keep-warm, as
soon as anything else is waiting or running: warming is only worth it idle.
"""

from __future__ import annotations

import asyncio
import collections
import itertools
import time
from collections.abc import AsyncIterator, Callable
from contextlib import asynccontextmanager
from dataclasses import dataclass
from typing import Literal

Kind = Literal["trigger", "question", "prepared", "keep_warm"]
#: Work kinds, most urgent first.
KINDS: tuple[Kind, ...] = ("trigger", "question", "prepared", "keep_warm")
_RANK = {kind: rank for rank, kind in enumerate(KINDS)}
#: The kinds a child is waiting for now; the others can wait (and run at a lower CPU priority: ``Backend.processes``).
URGENT: frozenset[Kind] = frozenset({"trigger", "question"})


def when_set(event: asyncio.Event, then: Callable[[], object]) -> asyncio.Future[object]:
    """Call ``then`` once ``event`` is set, unless the returned future is cancelled first."""
    waiting = asyncio.ensure_future(event.wait())
    waiting.add_done_callback(lambda done: done.cancelled() or then())
    return waiting


class Shed(Exception):
    """The work was dropped before it reached the model (deadline, full queue, or idle-only work)."""

    def __init__(self, kind: Kind, why: str) -> None:
        super().__init__(f"{kind} shed: {why}")
        self.kind = kind
        self.why = why


@dataclass
class _Waiter:
    order: tuple[int, int, float, int]
    kind: Kind
    robot_id: str
    granted: asyncio.Future[None]
    #: Set when the work is wanted now (a reply made ahead whose trigger fired): it then waits as a fired trigger.
    wanted: asyncio.Event | None = None

    @property
    def rank(self) -> int:
        return _RANK["trigger"] if self.wanted is not None and self.wanted.is_set() else self.order[0]


class Slots:
    """``capacity`` requests in flight at once; the rest wait in priority order."""

    def __init__(self, capacity: int, *, queue_limit: int = 64) -> None:
        if capacity < 1:
            raise ValueError("a backend has at least one slot")
        self.capacity = capacity
        #: Waiting beyond this many sheds the lowest-ranked waiter.
        self.queue_limit = queue_limit
        self.shed: collections.Counter[str] = collections.Counter()
        self.granted: collections.Counter[str] = collections.Counter()
        self._busy = 0
        self._holding: collections.Counter[str] = collections.Counter()
        self._last_served: dict[str, float] = {}
        self._waiting: list[_Waiter] = []
        self._seq = itertools.count()
        #: Called when urgent work (a fired trigger, a child's question, work made ahead once wanted) has to wait:
        #: the backend then runs what holds the slots at the urgent CPU priority (``Backend._hurry``).
        self.on_urgent_wait: Callable[[], None] | None = None

    @property
    def busy(self) -> int:
        """Slots in use now."""
        return self._busy

    @property
    def waiting(self) -> int:
        """Requests waiting for a slot."""
        return len(self._waiting)

    def idle(self) -> bool:
        """Nothing running and nothing waiting."""
        return self._busy == 0 and not self._waiting

    async def acquire(self, kind: Kind, robot_id: str, deadline: float, wanted: asyncio.Event | None = None) -> float:
        """Wait for a slot until ``deadline`` (monotonic); returns the seconds waited. Raises :class:`Shed`.

        ``wanted``, once set, ranks the work as a fired trigger's from then (it is still counted as ``kind``)."""
        started = time.monotonic()
        if kind == "keep_warm" and not self.idle():
            self._count_shed(kind)
            raise Shed(kind, "the model is busy")
        if self._busy < self.capacity and not self._waiting:
            self._take(kind, robot_id)
            return 0.0
        waiter = _Waiter(self._order(kind, robot_id), kind, robot_id, asyncio.get_running_loop().create_future(), wanted)
        self._waiting.append(waiter)
        if len(self._waiting) > self.queue_limit:
            lowest = max(self._waiting, key=lambda w: (w.rank, *w.order[1:]))
            self._waiting.remove(lowest)
            self._count_shed(lowest.kind)
            lowest.granted.set_exception(Shed(lowest.kind, "the queue is full"))
        watching = self._watch_urgency(waiter)
        try:
            await asyncio.wait_for(asyncio.shield(waiter.granted), max(0.0, deadline - time.monotonic()))
        except TimeoutError:
            if waiter.granted.done() and not waiter.granted.cancelled() and waiter.granted.exception() is None:
                return time.monotonic() - started  # granted just as the deadline came: keep it
            self._forget(waiter)
            raise Shed(kind, "its deadline passed while it waited") from None
        except asyncio.CancelledError:
            if waiter.granted.done() and not waiter.granted.cancelled() and waiter.granted.exception() is None:
                self.release(robot_id)  # granted, then cancelled before use: hand it on
            else:
                self._forget(waiter, count=False)
            raise
        finally:
            if watching is not None:
                watching.cancel()
        return time.monotonic() - started

    def _watch_urgency(self, waiter: _Waiter) -> asyncio.Future[object] | None:
        """Tell :attr:`on_urgent_wait` that urgent work waits: now, or once the waiter's work is wanted."""
        if self.on_urgent_wait is None:
            return None
        if waiter.rank <= _RANK["question"]:
            self.on_urgent_wait()
            return None
        if waiter.wanted is None:
            return None
        return when_set(waiter.wanted, self.on_urgent_wait)

    @asynccontextmanager
    async def hold(self, kind: Kind, robot_id: str, deadline: float, wanted: asyncio.Event | None = None) -> AsyncIterator[float]:
        """A slot for the ``with`` block; yields the seconds waited for it. Raises :class:`Shed`."""
        waited = await self.acquire(kind, robot_id, deadline, wanted)
        try:
            yield waited
        finally:
            self.release(robot_id)

    def release(self, robot_id: str) -> None:
        """Give a slot back; the next waiter in order gets it."""
        self._busy -= 1
        self._holding[robot_id] -= 1
        if self._holding[robot_id] <= 0:
            del self._holding[robot_id]
        while self._waiting and self._busy < self.capacity:
            # Orders are recomputed: who holds what has changed since they queued.
            self._waiting.sort(key=lambda w: (w.rank, self._holding[w.robot_id], self._last_served.get(w.robot_id, 0.0), w.order[3]))
            nxt = self._waiting.pop(0)
            self._take(nxt.kind, nxt.robot_id)
            nxt.granted.set_result(None)

    def needed_by_others(self, kind: Kind, robot_id: str) -> bool:
        """Whether work of another robot, or more urgent work of ``robot_id``'s, waits for a slot."""
        return any(w.robot_id != robot_id or w.rank < _RANK[kind] for w in self._waiting)

    def _order(self, kind: Kind, robot_id: str) -> tuple[int, int, float, int]:
        return (_RANK[kind], self._holding[robot_id], self._last_served.get(robot_id, 0.0), next(self._seq))

    def _take(self, kind: Kind, robot_id: str) -> None:
        self._busy += 1
        self._holding[robot_id] += 1
        self._last_served[robot_id] = time.monotonic()
        self.granted[kind] += 1

    def _forget(self, waiter: _Waiter, count: bool = True) -> None:
        if waiter in self._waiting:
            self._waiting.remove(waiter)
        if count:
            self._count_shed(waiter.kind)

    def _count_shed(self, kind: Kind) -> None:
        self.shed[kind] += 1
