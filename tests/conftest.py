"""Shared fixtures: a real Zenoh router on loopback and sessions connected to it.

Every test network is explicit ``tcp/127.0.0.1:<free port>`` endpoints with
multicast scouting off, so tests never see each other or the classroom.
"""

from __future__ import annotations

import ctypes.util
import json
import os
import queue
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import msgspec

# numpy's OpenBLAS reads its thread count once, when numpy first loads. The gateway's and the quiz's packages ask
# for one thread (shared/blas.py) for their own processes; a test module importing one of them first would give
# every test in this process one thread, speech-in's recogniser too, which runs with the default in its own
# process. Whisper base on a short window of faint noise decodes otherwise on one thread (a word where nothing
# was said): tests/test_speech.py failed after tests/test_attempts_pick.py. Load numpy here, before any test module.
import numpy  # noqa: F401
import pytest
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import free_port

if TYPE_CHECKING:
    from heedful.services.gateway.embedded import EmbeddedServer

REPO = Path(__file__).resolve().parent.parent


def loopback_config(mode: str, *, listen: list[str] | None = None, connect: list[str] | None = None) -> zenoh.Config:
    conf = zenoh.Config()
    conf.insert_json5("mode", f'"{mode}"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("listen/endpoints", str(listen or []).replace("'", '"'))
    conf.insert_json5("connect/endpoints", str(connect or []).replace("'", '"'))
    return conf


def wait_for(predicate: Callable[[], object], timeout: float = 5.0, what: str = "condition") -> object:
    """Poll ``predicate`` until it is truthy; fail the test after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while True:
        value = predicate()
        if value:
            return value
        if time.monotonic() > deadline:
            pytest.fail(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.01)


def need_tool(*names: str, library: str | None = None, install: str = "./run setup installs it as root") -> str:
    """The path of the first of ``names`` on PATH (or ``library`` when only the shared library is found).

    When none is there the test skips on a developer's machine, but under
    ``CI=true`` it fails: CI installs every tool, and a green run must not
    hide a test that never ran.
    """
    for name in names:
        path = shutil.which(name)
        if path is not None:
            return path
    if library is not None and ctypes.util.find_library(library) is not None:
        return library
    problem = f"{names[0]} is not installed ({install})"
    if os.environ.get("CI") == "true":
        pytest.fail(f"{problem}: under CI=true a missing tool fails the test", pytrace=False)
    pytest.skip(problem)


def login(endpoint: str, user: str, password: str) -> zenoh.Session:
    """A client session on a secured router, logged in as ``user``."""
    conf = zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("transport/auth/usrpwd", json.dumps({"user": user, "password": password}))
    return zenoh.open(conf)


def service_counters(session: zenoh.Session, robot_id: str, service: str) -> dict[str, int]:
    """A running service's counters, from its info queryable (empty if it does not answer)."""
    for reply in session.get(topics.info_key(robot_id, service), timeout=1.0):
        if reply.ok is not None:
            return msgspec.msgpack.decode(reply.ok.payload.to_bytes(), type=m.ServiceInfo).counters
    return {}


@pytest.fixture
def router() -> Iterator[str]:
    """A Zenoh router on a free loopback port; yields its endpoint."""
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    with zenoh.open(loopback_config("router", listen=[endpoint])):
        yield endpoint


@pytest.fixture
def open_peer(router: str) -> Iterator[Callable[[], zenoh.Session]]:
    """Opens peer sessions connected to the router, closed after the test."""
    sessions: list[zenoh.Session] = []

    def factory() -> zenoh.Session:
        session = zenoh.open(loopback_config("peer", connect=[router], listen=["tcp/127.0.0.1:0"]))
        sessions.append(session)
        return session

    yield factory
    for session in sessions:
        session.close()


@pytest.fixture
def heedful_env(tmp_path: Path) -> dict[str, str]:
    """The environment a heedful subprocess runs in during tests."""
    env = dict(os.environ)
    env["HEEDFUL_ZENOH_CONFIG"] = str(REPO / "zenoh.json5")
    env["HEEDFUL_DATA"] = str(tmp_path / "data")
    env.pop("HEEDFUL_CONFIG", None)
    return env


class Process:
    """A heedful subprocess whose output lines can be awaited."""

    def __init__(self, args: list[str], env: dict[str, str]) -> None:
        self.args = args
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "heedful.services.cli", *args],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True, cwd=REPO,
        )
        self.lines: queue.Queue[str] = queue.Queue()
        self.stderr: list[str] = []
        threading.Thread(target=self._pump, args=(self.proc.stdout, self.lines.put), daemon=True).start()
        threading.Thread(target=self._pump, args=(self.proc.stderr, self.stderr.append), daemon=True).start()

    @staticmethod
    def _pump(stream, put: Callable[[str], None]) -> None:
        for line in stream:
            put(line.rstrip("\n"))

    def readline(self, timeout: float = 10.0) -> str:
        """The next stdout line; fails the test after ``timeout`` seconds."""
        try:
            return self.lines.get(timeout=timeout)
        except queue.Empty:
            pytest.fail(f"heedful {' '.join(self.args)} printed nothing in {timeout} s; stderr:\n" + "\n".join(self.stderr[-30:]))

    def wait_stderr(self, text: str, timeout: float = 10.0) -> str:
        """Wait until a stderr line contains ``text``."""
        found = wait_for(lambda: next((line for line in self.stderr if text in line), None), timeout,
                         f"{text!r} in stderr of heedful {' '.join(self.args)}")
        return str(found)

    def stop(self, timeout: float = 5.0) -> int:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        return self.proc.returncode


@pytest.fixture
def spawn(heedful_env: dict[str, str]) -> Iterator[Callable[..., Process]]:
    """Starts ``heedful <args>`` subprocesses, stopped after the test."""
    procs: list[Process] = []

    def start(*args: str, env: dict[str, str] | None = None) -> Process:
        proc = Process(list(args), env or heedful_env)
        procs.append(proc)
        return proc

    yield start
    for proc in procs:
        proc.stop()


@pytest.fixture(scope="session")
def embedded_server() -> Iterator[EmbeddedServer]:
    """The real embedded llama.cpp server on the real default model (gemma-3-270m), shared by the session."""
    from heedful.services.gateway.embedded import EmbeddedServer

    with EmbeddedServer() as server:
        yield server


@pytest.fixture(scope="session")
def llm_server(embedded_server: EmbeddedServer) -> str:
    """The shared embedded server's endpoint."""
    return embedded_server.endpoint
