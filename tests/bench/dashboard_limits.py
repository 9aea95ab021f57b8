"""Dashboard limits benchmark (not a test): the page's memory under a huge
request body, and how many login guesses a minute it checks.

    ./run bench dashboard_limits [--body-mb N] [--guessers N] [--seconds N]

Starts a Zenoh router here and ``heedful dashboard`` as its own process with a
password (so ``/login`` checks guesses), then:

1. POSTs ``--body-mb`` MB to ``/login`` before logging in, once with a
   Content-Length and once chunked (no length), sampling the dashboard's
   resident memory (``/proc``) every 50 ms; prints its peak.
2. ``--guessers`` threads send wrong passwords for ``--seconds`` s; prints the
   guesses the page checked (answered "wrong password") a minute, and how
   many it refused unchecked (locked).

Run it against another tree by pointing PYTHONPATH at that tree's shim.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from collections.abc import Iterator
from pathlib import Path

import httpx
import zenoh

from heedful.shared.bus import free_port

REPO = Path(__file__).resolve().parent.parent.parent
CHANGE = {"X-Heedful": "1", "Content-Type": "application/json"}


def session_config(mode: str, *, listen: list[str]) -> zenoh.Config:
    conf = zenoh.Config()
    conf.insert_json5("mode", f'"{mode}"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("listen/endpoints", json.dumps(listen))
    return conf


def rss_mb(pid: int) -> float:
    for row in Path(f"/proc/{pid}/status").read_text().splitlines():
        if row.startswith("VmRSS:"):
            return int(row.split()[1]) / 1024
    return float("nan")


def huge_body(megabytes: int) -> Iterator[bytes]:
    """A JSON string of ``megabytes`` MB, a megabyte at a time."""
    chunk = b"x" * 1_000_000
    yield b'{"password": "'
    for _ in range(megabytes):
        yield chunk
    yield b'"}'


class Peak:
    """The peak resident memory of a process while in the ``with`` block."""

    def __init__(self, pid: int) -> None:
        self.pid, self.peak, self._stop = pid, rss_mb(pid), threading.Event()

    def __enter__(self) -> Peak:
        self._thread = threading.Thread(target=self._sample, daemon=True)
        self._thread.start()
        return self

    def _sample(self) -> None:
        while not self._stop.wait(0.05):
            try:
                self.peak = max(self.peak, rss_mb(self.pid))
            except OSError:
                return

    def __exit__(self, *_exc: object) -> None:
        self._stop.set()
        self._thread.join()


def post_huge(url: str, megabytes: int, *, chunked: bool) -> str:
    """POST the huge body; the status, or what went wrong."""
    headers = dict(CHANGE)
    if not chunked:
        headers["Content-Length"] = str(len(b'{"password": "') + megabytes * 1_000_000 + 2)
    started = time.monotonic()
    try:
        response = httpx.post(url, content=huge_body(megabytes), headers=headers, timeout=300)
        outcome = str(response.status_code)
    except httpx.HTTPError as exc:
        outcome = f"connection ended ({type(exc).__name__})"
    return f"{outcome} after {time.monotonic() - started:.1f} s"


def guess(url: str, until: float, outcomes: Counter[int], lock: threading.Lock) -> None:
    with httpx.Client(timeout=30) as client:
        i = 0
        while time.monotonic() < until:
            i += 1
            try:
                status = client.post(url, json={"password": f"guess-{threading.get_ident()}-{i}"}, headers=CHANGE).status_code
            except httpx.HTTPError:
                status = 0
            with lock:
                outcomes[status] += 1


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--body-mb", type=int, default=1000)
    parser.add_argument("--guessers", type=int, default=40)
    parser.add_argument("--seconds", type=float, default=30.0)
    args = parser.parse_args()
    endpoint, port = f"tcp/127.0.0.1:{free_port()}", free_port()
    env = dict(os.environ, HEEDFUL_ZENOH_CONFIG=str(REPO / "zenoh.json5"))
    with tempfile.TemporaryDirectory(prefix="heedful-bench-") as scratch, zenoh.open(session_config("router", listen=[endpoint])):
        password = Path(scratch) / "password"
        password.write_text("a long classroom passphrase\n")
        password.chmod(0o600)
        env["HEEDFUL_DATA"] = scratch
        dashboard = subprocess.Popen([sys.executable, "-m", "heedful.services.cli", "dashboard", "--connect", endpoint,
                                      "--port", str(port), "--password-file", str(password), "--log-level", "WARNING"],
                                     env=env, cwd=REPO)
        try:
            url = f"http://127.0.0.1:{port}/login"
            deadline = time.monotonic() + 30
            while True:
                try:
                    httpx.get(url, timeout=1)
                    break
                except httpx.HTTPError:
                    if time.monotonic() > deadline:
                        raise SystemExit("the dashboard did not start in 30 s") from None
                    time.sleep(0.2)
            load = os.getloadavg()[0]
            print(f"load {load:.2f} (uptime's 1-minute average)")
            print(f"dashboard at rest: {rss_mb(dashboard.pid):.0f} MB")
            for chunked in (False, True):
                with Peak(dashboard.pid) as peak:
                    outcome = post_huge(url, args.body_mb, chunked=chunked)
                    time.sleep(0.5)
                kind = "chunked" if chunked else "with Content-Length"
                print(f"POST /login, {args.body_mb} MB {kind}: {outcome}; dashboard peak {peak.peak:.0f} MB")
            outcomes: Counter[int] = Counter()
            lock = threading.Lock()
            until = time.monotonic() + args.seconds
            threads = [threading.Thread(target=guess, args=(url, until, outcomes, lock)) for _ in range(args.guessers)]
            for thread in threads:
                thread.start()
            for thread in threads:
                thread.join()
            checked = outcomes[401]
            print(f"{args.guessers} guessers for {args.seconds:.0f} s: {checked} guesses checked "
                  f"({checked / args.seconds * 60:.0f} a minute), {outcomes[429]} refused unchecked (locked), "
                  f"other answers {dict((k, v) for k, v in outcomes.items() if k not in (401, 429))}")
        finally:
            dashboard.terminate()
            dashboard.wait(timeout=10)


if __name__ == "__main__":
    main()
