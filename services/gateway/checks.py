"""Where the gateway's checks of model outputs run (issue 30): apart by urgency, as the work is at the model.

A check (validator, meaning checker, no repeat) is about 12 ms of one core, in a worker thread so the
gateway's loop goes on. In a full classroom most checks are of replies made ahead, and they used to share
one pool of threads, at the gateway's own CPU priority, with the checks of replies a child is waiting for:
a fired trigger's check then waited for a free thread, or shared the cores with checks that could wait.

Now the checks a child is waiting for (a fired trigger, a child's question, a reply made ahead whose
trigger fired) have threads of their own; the others run one at a time, on a thread at the level the
model servers take for work that can wait (:data:`~heedful.services.gateway.embedded.BACKGROUND_NICE`
above the gateway's), so on a busy host they take what the urgent work leaves.
"""

from __future__ import annotations

import asyncio
import functools
import logging
import os
import sys
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import TypeVar

from .embedded import BACKGROUND_NICE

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


class CheckThreads:
    """Two pools of worker threads for checks: urgent ones, and one for work that can wait."""

    def __init__(self, urgent: int = URGENT_THREADS, background: int = BACKGROUND_THREADS, background_nice: int = BACKGROUND_NICE) -> None:
        self._urgent = ThreadPoolExecutor(urgent, thread_name_prefix="check-urgent")
        self._background = ThreadPoolExecutor(background, thread_name_prefix="check-background",
                                              initializer=_lower_priority, initargs=(background_nice,))

    def run(self, urgent: bool, fn: Callable[..., T], /, *args: object, **kwargs: object) -> asyncio.Future[T]:
        """``fn(*args, **kwargs)`` on a thread of the urgent pool or the background one. Cancelling the future
        before the call starts means it never runs."""
        pool = self._urgent if urgent else self._background
        return asyncio.get_running_loop().run_in_executor(pool, functools.partial(fn, *args, **kwargs))

    def shutdown(self) -> None:
        """Stop both pools once their running checks end; waiting ones are dropped."""
        for pool in (self._urgent, self._background):
            pool.shutdown(wait=False, cancel_futures=True)


#: The gateway process's checks (each pool starts its threads on first use).
THREADS = CheckThreads()
