"""Where the gateway's checks run (issue 30): a reply a child is waiting for is checked on threads of its own,
never behind the checks of replies made ahead, which run one at a time below the gateway's CPU priority;
and the record says how long a reply waited for its check once the model was done."""

from __future__ import annotations

import asyncio
import os
import sys
import threading
import time

import pytest

from heedful.services.gateway.backend import Backend
from heedful.services.gateway.checks import CheckThreads
from heedful.services.gateway.config import GatewayConfig
from heedful.services.gateway.embedded import BACKGROUND_NICE
from heedful.services.gateway.responder import Responder
from heedful.shared import messages as m

from .fault_server import FaultServer
from .samples import trigger


def test_a_check_a_child_waits_for_never_waits_behind_checks_of_work_that_can_wait() -> None:
    threads = CheckThreads(urgent=2, background=1)
    release = threading.Event()

    async def go() -> tuple[float, list[bool]]:
        waiting = [threads.run(False, release.wait, 30) for _ in range(3)]  # the background thread is taken, two queue
        started = time.monotonic()
        await threads.run(True, time.sleep, 0.01)
        took = time.monotonic() - started
        done_before = [w.done() for w in waiting]
        release.set()
        await asyncio.gather(*waiting)
        return took, done_before

    try:
        took, done_before = asyncio.run(go())
    finally:
        release.set()
        threads.shutdown()
    assert done_before == [False, False, False]  # the urgent check ran while all three waited
    assert took < 10


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="a nice value per thread is Linux's")
def test_the_background_thread_runs_at_the_level_it_is_given_and_urgent_ones_at_the_gateway_s() -> None:
    """The gateway runs it at its own level (``checks``: measured); the bench compares it lower."""
    threads = CheckThreads(background_nice=BACKGROUND_NICE)

    def nice() -> int:
        return os.getpriority(os.PRIO_PROCESS, threading.get_native_id())

    async def go() -> tuple[int, int]:
        return await threads.run(True, nice), await threads.run(False, nice)

    try:
        urgent, background = asyncio.run(go())
        threads.shutdown()
        threads = CheckThreads()
        default = asyncio.run(go())
    finally:
        threads.shutdown()
    own = os.getpriority(os.PRIO_PROCESS, 0)
    assert urgent == own
    assert background == min(19, own + BACKGROUND_NICE)
    assert default == (own, own)


class _Watched(Responder):
    """The gateway's responder, noting which thread each check runs on, each check taking ``slow_sec`` longer."""

    slow_sec = 0.0

    def __init__(self, *args, **kwargs) -> None:  # noqa: ANN002, ANN003
        super().__init__(*args, **kwargs)
        self.threads: list[str] = []

    def check(self, *args, **kwargs):  # noqa: ANN002, ANN003, ANN201
        self.threads.append(threading.current_thread().name)
        time.sleep(self.slow_sec)
        return super().check(*args, **kwargs)


def _respond(slow_sec: float, **kwargs) -> tuple[m.LLMResponse, list[str]]:  # noqa: ANN003
    server = FaultServer()

    async def go() -> tuple[m.LLMResponse, list[str]]:
        backend = Backend(server.endpoint)
        await backend.discover_model()
        try:
            responder = _Watched(GatewayConfig(strategy="fewshot_chat", deadline_sec=20), backend)
            responder.slow_sec = slow_sec
            return await responder.respond(trigger("no_answer"), "marty-1", **kwargs), responder.threads
        finally:
            await backend.aclose()

    try:
        return asyncio.run(go())
    finally:
        server.close()


def test_a_fired_reply_is_checked_on_the_urgent_threads_and_one_made_ahead_on_the_background_one() -> None:
    fired, fired_threads = _respond(0.0)
    ahead, ahead_threads = _respond(0.0, kind="prepared", record=False, ready_by_sec=20)
    assert not fired.fallback_used and not ahead.fallback_used
    assert fired_threads and all(name.startswith("check-urgent") for name in fired_threads), fired_threads
    assert ahead_threads and all(name.startswith("check-background") for name in ahead_threads), ahead_threads


def test_the_record_says_how_long_the_reply_waited_for_its_check_after_the_model() -> None:
    quick, _ = _respond(0.0)
    slow, _ = _respond(0.5)  # every check takes half a second more
    assert not quick.fallback_used and not slow.fallback_used
    waited = [sum(a.check_sec for a in r.attempts) for r in (quick, slow)]
    # The fault server's stream is over in milliseconds: the reply waits for most of the slow check.
    assert waited[1] - waited[0] >= 0.3, waited


def test_a_run_of_sentences_checked_already_for_this_reply_is_not_checked_again() -> None:
    """While an output streams, each run of sentences is checked as it ends; when the whole fails, the longest
    run that passes is the reply, and the runs checked already are taken as they were, not checked again."""
    responder = _Watched(GatewayConfig(), Backend("http://127.0.0.1:9/v1"))  # no model is asked here
    quiet = trigger("no_answer")
    first = "Take your time, there is no rush."
    whole = f"{first} Your gaze_on_robot value is low."  # a sensor field's name: never said
    known: dict = {}
    streamed = responder.best(quiet, first, [], complete=True, robot_id="marty-1", known=known)
    assert streamed.ok and len(responder.threads) == 1
    finished = responder.best(quiet, whole, [], complete=True, robot_id="marty-1", known=known)
    assert finished.ok and finished.text == first
    assert len(responder.threads) == 2  # the whole, once; its first sentence was known
    again = responder.best(quiet, whole, [], complete=True, robot_id="marty-1")
    assert again.text == first and len(responder.threads) == 4  # without what is known, both are checked


_BLAS_THREADS = """
import ctypes, glob, os, sys
import heedful.services.gateway.serve  # what the gateway's process loads first, then numpy
import numpy
here = os.path.dirname(numpy.__file__)  # numpy's own OpenBLAS: numpy.libs (Linux wheels), .dylibs (macOS ones)
found = glob.glob(os.path.join(here, "..", "numpy.libs", "*openblas*")) + glob.glob(os.path.join(here, ".dylibs", "*openblas*"))
if not found:
    sys.exit(3)
blas = ctypes.CDLL(found[0])
# numpy 2's scipy-openblas names it so; numpy 1.26's (pyproject allows it) without the prefix
for name in ("scipy_openblas_get_num_threads64_", "openblas_get_num_threads64_", "openblas_get_num_threads"):
    if hasattr(blas, name):
        print(getattr(blas, name)())
        sys.exit(0)
sys.exit(3)
"""


@pytest.mark.parametrize(("given", "threads"), [(None, 1), ("2", 2)])
def test_a_gateway_process_runs_numpy_on_one_blas_thread_unless_told_otherwise(given: str | None, threads: int) -> None:
    """Issue 30: OpenBLAS's own threads made a reply's check four times slower on a busy host."""
    import subprocess

    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if given is not None:
        env["OPENBLAS_NUM_THREADS"] = given
    done = subprocess.run([sys.executable, "-c", _BLAS_THREADS], env=env, capture_output=True, text=True, timeout=120)
    if done.returncode == 3:
        pytest.skip("this numpy carries no OpenBLAS of its own")
    assert done.returncode == 0, done.stderr
    assert int(done.stdout.strip()) == threads


def test_speech_in_keeps_openblas_s_own_threads() -> None:
    """Speech-in's recogniser on a Pi carries an OpenBLAS of its own that reads the same setting: only the gateway
    and the quiz take one thread."""
    import subprocess

    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    code = "import os, heedful.services.speech_in.__main__; print(os.environ.get('OPENBLAS_NUM_THREADS', '-'))"
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "-"


def test_a_reply_made_ahead_whose_trigger_fires_while_its_check_waits_is_checked_on_an_urgent_thread(monkeypatch) -> None:  # noqa: ANN001
    """Its check was queued on the background thread while the reply could wait; once its trigger fires (``wanted``)
    the child waits for it, so it must not stay behind the checks of other robots' replies made ahead."""
    from heedful.services.gateway import responder as responder_module

    submitted = threading.Event()

    class _Seen(CheckThreads):
        def run(self, urgent, fn, /, *args, **kwargs):  # noqa: ANN001, ANN002, ANN003, ANN202
            submitted.set()
            return super().run(urgent, fn, *args, **kwargs)

    threads = _Seen()
    monkeypatch.setattr(responder_module, "THREADS", threads)
    release = threading.Event()
    server = FaultServer()

    async def go() -> tuple[bool, m.LLMResponse, list[str]]:
        blocked = threads.run(False, release.wait, 60)  # another robot's check holds the background thread
        submitted.clear()
        backend = Backend(server.endpoint)
        await backend.discover_model()
        try:
            responder = _Watched(GatewayConfig(strategy="fewshot_chat", deadline_sec=30), backend)
            wanted = asyncio.Event()
            made = asyncio.ensure_future(responder.respond(trigger("no_answer"), "marty-1", kind="prepared", record=False,
                                                           ready_by_sec=30, wanted=wanted))
            while not submitted.is_set():  # its check is queued behind the one holding the background thread
                await asyncio.sleep(0.01)
            wanted.set()  # its trigger fired
            done = await asyncio.wait_for(made, 20)
            return blocked.done(), done, responder.threads
        finally:
            release.set()
            await backend.aclose()

    try:
        other_done, made, checked_on = asyncio.run(go())
    finally:
        release.set()
        server.close()
        threads.shutdown()
    assert not other_done and not made.fallback_used  # made while the other robot's check still held the thread
    assert checked_on and all(name.startswith("check-urgent") for name in checked_on), checked_on
