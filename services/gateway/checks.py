"""Where the gateway's checks of model outputs run (issue 30): apart by urgency, as the work is at the model.

A check (validator, meaning checker, no repeat) is about 12 ms of one core, in a worker thread so the
gateway's loop goes on. In a full classroom most checks are of replies made ahead, and they used to share
one pool of threads, at the gateway's own CPU priority, with the checks of replies a child is waiting for:
a fired trigger's check then waited for a free thread, or shared the cores with checks that could wait.

Now the checks a child is waiting for (a fired trigger, a child's question, a reply made ahead whose
trigger fired) have threads of their own; the others run one at a time, on a thread of their own, so they
never hold more than one core or make an urgent check queue.

That thread runs at the gateway's own CPU priority, not below it as the model servers' work made ahead
does: ``tests/bench/check_threads.py`` (load 6.9, back to back) gave a fired reply's check p50/p99 31.5/85.7
ms with it at +0, 35.2/96.1 at +3, 25.8/100.0 at +10 (one pool: 142.0/297.5), while the checks made ahead
fell from 43 to 20 and 8 a second: a reply made ahead that is not checked in time is made again when its
trigger fires, which costs the child far more. And a niced thread that holds the GIL when it loses the CPU
holds up the gateway's loop (the reviewer's measurement: the loop's wake-up p99 25 ms with it at +0,
38-62 ms at +10). ``CheckThreads(background_nice=N)`` keeps the choice for the bench.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import functools
import logging
import os
import sys
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Generic, TypeVar

from .slots import when_set

log = logging.getLogger(__name__)

T = TypeVar("T")

#: Threads for the checks a child is waiting for: two replies checked at once (a fired trigger and a question).
URGENT_THREADS = 2
#: Threads for the checks of work that can wait: one, so they never hold more than one core between them.
BACKGROUND_THREADS = 1


def _lower_priority(offset: int) -> None:
    """Run the calling thread ``offset`` nice levels below the process (Linux keeps a nice value per thread;
    raising one's own needs no privilege). Elsewhere the pool runs at the process's own level."""
    if not sys.platform.startswith("linux") or offset <= 0:
        return
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), min(19, os.getpriority(os.PRIO_PROCESS, 0) + offset))
    except OSError as exc:
        log.warning("cannot lower the background checks' CPU priority: %s", exc)


class _Job(Generic[T]):
    """One check, run by the first thread that takes it: it may be queued in both pools (one made ahead whose
    trigger fired), and runs once. Cancelling ``result`` before it starts means it never runs."""

    def __init__(self, call: Callable[[], T]) -> None:
        self._call = call
        self._taken = threading.Lock()
        self.result: concurrent.futures.Future[T] = concurrent.futures.Future()

    def __call__(self) -> None:
        if not self._taken.acquire(blocking=False) or not self.result.set_running_or_notify_cancel():
            return  # taken by the other pool's thread, or cancelled
        try:
            value = self._call()
        except BaseException as exc:  # noqa: BLE001 (the awaiting side gets it, as from run_in_executor)
            self.result.set_exception(exc)
        else:
            self.result.set_result(value)


class CheckThreads:
    """Two pools of worker threads for checks: urgent ones, and one for work that can wait."""

    def __init__(self, urgent: int = URGENT_THREADS, background: int = BACKGROUND_THREADS, background_nice: int = 0) -> None:
        self._urgent = ThreadPoolExecutor(urgent, thread_name_prefix="check-urgent")
        self._background = ThreadPoolExecutor(background, thread_name_prefix="check-background",
                                              initializer=_lower_priority, initargs=(background_nice,))

    def run(self, urgent: bool, fn: Callable[..., T], /, *args: object, wanted: asyncio.Event | None = None,
            **kwargs: object) -> asyncio.Future[T]:
        """``fn(*args, **kwargs)`` on a thread of the urgent pool or the background one. Cancelling the future
        before the call starts means it never runs.

        ``wanted`` (set when the trigger of a reply made ahead fires): work that can wait until then, and not
        after. Set already, it runs on the urgent pool; set while it waits for the background thread, an urgent
        thread takes it (one running already ends where it is: a check's few milliseconds).
        """
        job = _Job(functools.partial(fn, *args, **kwargs))
        future = asyncio.wrap_future(job.result)
        if urgent or (wanted is not None and wanted.is_set()):
            self._urgent.submit(job)
        else:
            self._background.submit(job)
            if wanted is not None:
                moving = when_set(wanted, lambda: self._urgent.submit(job))
                future.add_done_callback(lambda _: moving.cancel())
        return future

    def shutdown(self) -> None:
        """Stop both pools once their running checks end; waiting ones are dropped."""
        for pool in (self._urgent, self._background):
            pool.shutdown(wait=False, cancel_futures=True)


#: The gateway process's checks (each pool starts its threads on first use).
THREADS = CheckThreads()
