"""The embedded model server: llama.cpp's OpenAI-compatible server on a small
model (gemma-3-270m by default, or SmolLM2-135M-Instruct), so a laptop with no
GPU runs the whole system."""

from __future__ import annotations

import contextlib
import logging
import os
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import IO

import httpx

from heedful.shared.bus import free_port
from heedful.shared.errors import LLMUnavailable
from heedful.shared.models import model_path

log = logging.getLogger(__name__)

#: Model choice -> (file in the models directory, the name the server answers to).
MODELS: dict[str, tuple[str, str]] = {
    "gemma-3-270m": ("gemma-3-270m-q4_k_m.gguf", "gemma-3-270m"),
    "SmolLM2-135M": ("SmolLM2-135M-Instruct.Q4_1.gguf", "SmolLM2-135M-Instruct"),
}
DEFAULT = "gemma-3-270m"

#: The servers' CPU priority, as nice values above the gateway's own (issue 30). Every server runs a little below
#: the gateway: the gateway's own work (reading the streams, the checks, timing) is short and on every reply's
#: path. While a server writes work that can wait (a reply made ahead, keeping a prompt warm) it runs below the
#: servers writing a fired trigger's reply or a child's answer. ``tests/bench/priority.py --levels 10 17`` (two
#: cores, three servers writing ahead beside a fourth, load 8): the fourth's replies took 2.33 s (median) with all
#: at one level, 0.33 s with the three at +10, 0.39 s at +17, 0.32 s alone. +10, not lower: work made ahead must
#: still be made when other programs keep the CPU busy.
URGENT_NICE = 2
BACKGROUND_NICE = 10


def _nice(offset: int) -> int:
    return min(19, os.getpriority(os.PRIO_PROCESS, 0) + offset)


def may_lower_nice() -> bool:
    """Whether this process may lower a thread's nice value again once raised (root, CAP_SYS_NICE, or
    RLIMIT_NICE: systemd's ``LimitNICE=``), from the background level to the urgent one: tried on a thread of its
    own, which ends at once."""
    allowed: list[bool] = []

    def attempt() -> None:
        tid = threading.get_native_id()
        try:
            os.setpriority(os.PRIO_PROCESS, tid, _nice(BACKGROUND_NICE))
            os.setpriority(os.PRIO_PROCESS, tid, _nice(URGENT_NICE))
            allowed.append(True)
        except OSError:
            allowed.append(False)

    thread = threading.Thread(target=attempt, name="nice-probe")
    thread.start()
    thread.join()
    return allowed[0]


def _in_the_child() -> None:
    """In the child before it runs: it runs a little below the gateway (:data:`URGENT_NICE`), and the kernel
    stops it when the gateway dies, even by SIGKILL,
    where no ``ExitStack`` runs (a killed gateway left its servers running: the classroom bench's kill row)."""
    os.nice(URGENT_NICE)
    if sys.platform.startswith("linux"):
        import ctypes
        import signal

        PR_SET_PDEATHSIG = 1
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


class EmbeddedServer:
    """``python -m llama_cpp.server`` as a child process on loopback."""

    #: Requests it works on at once. llama-cpp-python's server holds one model
    #: behind one lock and, by default, interrupts a streaming request when
    #: another arrives, so one process is one slot; more slots are more processes.
    slots = 1

    def __init__(self, *, port: int = 0, threads: int = 1, model: str = DEFAULT, path: Path | None = None) -> None:
        file, self.alias = MODELS[model]
        self.model = path or model_path(file)
        self.port = port or free_port()
        self.threads = threads
        self.process: subprocess.Popen[bytes] | None = None
        self._log: IO[bytes] | None = None
        #: Whether its CPU priority follows the work (:meth:`working_on`): set where the gateway may lower a nice value.
        self.follows_work = False
        self._background = False

    def working_on(self, urgent: bool) -> None:
        """Set the server's CPU priority for the request it takes now: urgent work (a fired trigger, a child's
        question, a reply made ahead whose trigger fired) at :data:`URGENT_NICE`, the rest at :data:`BACKGROUND_NICE`.

        Every thread of the server is set (Linux keeps a nice value per thread; the one writing may be any
        of its pool). Does nothing unless :attr:`follows_work`, or when the level is already right."""
        if not self.follows_work or self._background == (not urgent) or self.process is None or self.process.poll() is not None:
            return
        nice = _nice(URGENT_NICE if urgent else BACKGROUND_NICE)
        try:
            for tid in os.listdir(f"/proc/{self.process.pid}/task"):
                with contextlib.suppress(ProcessLookupError):
                    os.setpriority(os.PRIO_PROCESS, int(tid), nice)
        except PermissionError as exc:
            log.warning("cannot set the embedded server's CPU priority: %s; it no longer follows the work", exc)
            self.follows_work = False
            return
        except OSError:  # the process ended (a restart follows; the new one starts at the urgent level)
            return
        self._background = not urgent

    @property
    def endpoint(self) -> str:
        return f"http://127.0.0.1:{self.port}/v1"

    def start(self, timeout: float = 120.0) -> str:
        """Start the server and wait until it answers; returns its endpoint."""
        self.launch()
        return self.wait_ready(timeout)

    def launch(self) -> None:
        """Start the server's process, not waiting for it: several load their model side by side."""
        try:
            import llama_cpp.server  # noqa: F401
        except ImportError as exc:
            raise LLMUnavailable("llama-cpp-python[server] is not installed: run ./run setup") from exc
        command = [
            sys.executable, "-m", "llama_cpp.server", "--model", str(self.model), "--model_alias", self.alias,
            "--host", "127.0.0.1", "--port", str(self.port), "--n_ctx", "1024", "--n_threads", str(self.threads),
            "--n_threads_batch", str(self.threads),
            # No logits for every prompt token: with gemma's 262k vocabulary they doubled
            # the prompt's time and held 0.9 GB (issue 15). Flash attention: 15% faster here.
            "--logits_all", "False", "--flash_attn", "True",
            "--verbose", "False",
        ]
        log.info("starting the embedded model server on %s", self.endpoint)
        # Its output goes to a file: a pipe nobody reads fills up and stalls the server.
        self._log = tempfile.TemporaryFile()
        self._background = False
        self.process = subprocess.Popen(command, stdout=self._log, stderr=subprocess.STDOUT, preexec_fn=_in_the_child)

    def wait_ready(self, timeout: float = 120.0) -> str:
        """Wait until the launched server answers; returns its endpoint (a failed one is stopped and raises)."""
        assert self.process is not None and self._log is not None, "launch() first"
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                self._log.seek(0)
                err = self._log.read().decode(errors="replace")[-800:]
                raise LLMUnavailable(f"the embedded model server exited with {self.process.returncode}: {err}")
            try:
                if httpx.get(f"{self.endpoint}/models", timeout=1.0).status_code == 200:
                    log.info("embedded model server ready (%s)", self.alias)
                    return self.endpoint
            except httpx.HTTPError:
                pass
            time.sleep(0.2)
        self.stop()
        raise LLMUnavailable(f"the embedded model server did not answer within {timeout:.0f} s")

    def restart(self, timeout: float = 120.0) -> str:
        """Stop it if it runs, then start it again on the same port."""
        self.stop()
        return self.start(timeout)

    def stop(self) -> None:
        """Stop the server."""
        if self.process and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=2)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait()
        if self._log is not None:
            self._log.close()
            self._log = None

    def __enter__(self) -> EmbeddedServer:
        self.start()
        return self

    def __exit__(self, *_exc: object) -> None:
        self.stop()
