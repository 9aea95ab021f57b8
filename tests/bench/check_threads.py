"""Where the gateway's checks run (not a test; issue 30): what a fired reply's check waits for while the
checks of replies made ahead run beside it.

    .venv/bin/python tests/bench/check_threads.py [--seconds 15] [--rounds 2] [--ahead 6] [--blas N]

The real checker (``gate.check``: validator-shaped verdict, meaning, arithmetic) on texts it has not seen
(its embedding cache never answers). ``--ahead`` checks of replies made ahead run without pause, while one
check a child waits for is timed every 50 ms; a busy loop at the model server's urgent level
(``embedded.URGENT_NICE``) stands for the server writing that child's reply. Three arrangements, alternating:

- one pool: every check on asyncio's default threads (``asyncio.to_thread``), as before ``checks.py``;
- apart, background +0: ``CheckThreads`` as the gateway runs it, the background thread at its own level;
- apart, background +N: with it N nice levels below (``--levels``, default the model servers' level for work
  made ahead). A niced thread that holds the GIL when it loses the CPU holds up the others.

Prints p50/p95/p99 ms of the timed check in each, the checks made ahead per second and how late the loop
woke from a 5 ms sleep (the gateway's loop reads every stream and hands out the checks). One run;
compare its rows as ratios (the machine is shared). ``--blas N`` gives numpy's OpenBLAS N threads (heedful's
gateway and quiz take 1: ``shared/blas.py``); run it with 1 and with the cores, back to back, to compare.
"""

from __future__ import annotations

import argparse
import asyncio
import itertools
import multiprocessing
import os
import sys
import time
from collections.abc import Awaitable, Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))
if "--blas" in sys.argv:  # before numpy loads, as the gateway package sets it
    os.environ["OPENBLAS_NUM_THREADS"] = sys.argv[sys.argv.index("--blas") + 1]

from heedful.services.gateway import embedded, gate  # noqa: E402
from heedful.services.gateway.checks import CheckThreads  # noqa: E402

OPENINGS = ("Take your time with this one", "Have another look at the numbers", "You are doing well so far",
            "Let us think about it together", "Try counting on from the bigger number")
_fresh = itertools.count()


def _text() -> str:
    """A reply no check has seen (the embedding cache must not answer)."""
    n = next(_fresh)
    return f"{OPENINGS[n % len(OPENINGS)]}, step {n} of the way. Tell me when you are ready."


def _check(_: object = None) -> None:
    gate.check("no_answer", _text())


def _spin(stop: multiprocessing.synchronize.Event) -> None:  # type: ignore[name-defined]
    os.nice(embedded.URGENT_NICE)
    while not stop.is_set():
        sum(range(10_000))


def pct(values: list[float], q: float) -> float:
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


async def _row(run: Callable[[bool], Awaitable[None]], seconds: float, ahead: int) -> tuple[list[float], float]:
    stop = asyncio.Event()
    made = [0]

    async def write_ahead() -> None:
        while not stop.is_set():
            await run(False)
            made[0] += 1

    async def probe() -> None:  # how late the gateway's loop wakes (it reads every stream and hands out the checks)
        while not stop.is_set():
            before = time.monotonic()
            await asyncio.sleep(0.005)
            late.append(1000 * (time.monotonic() - before - 0.005))

    late: list[float] = []
    writers = [asyncio.create_task(write_ahead()) for _ in range(ahead)] + [asyncio.create_task(probe())]
    await asyncio.sleep(0.5)
    timed: list[float] = []
    started = time.monotonic()
    while time.monotonic() - started < seconds:
        before = time.monotonic()
        await run(True)
        timed.append(1000 * (time.monotonic() - before))
        await asyncio.sleep(0.05)
    stop.set()
    await asyncio.gather(*writers)
    return timed, made[0] / (time.monotonic() - started), late


async def _bench(seconds: float, rounds: int, ahead: int, levels: list[int]) -> None:
    pools = {n: CheckThreads(background_nice=n) for n in [0, *levels]}

    async def one_pool(urgent: bool) -> None:
        await asyncio.to_thread(_check)

    arrangements: dict[str, Callable[[bool], Awaitable[None]]] = {
        "one pool": one_pool,
        **{f"apart, background +{n}": (lambda urgent, pool=pool: pool.run(urgent, _check)) for n, pool in pools.items()},
    }
    results: dict[str, tuple[list[float], list[float], list[float]]] = {name: ([], [], []) for name in arrangements}
    for _ in range(rounds):
        for name, run in arrangements.items():
            timed, rate, late = await _row(run, seconds, ahead)
            results[name][0].extend(timed)
            results[name][1].append(rate)
            results[name][2].extend(late)
    print(f"{'arrangement':<26} {'n':>4} {'p50 ms':>7} {'p95 ms':>7} {'p99 ms':>7} {'ahead/s':>8} {'loop late p50/p99 ms':>21}")
    for name, (timed, rates, late) in results.items():
        print(f"{name:<26} {len(timed):4d} {pct(timed, 0.5):7.1f} {pct(timed, 0.95):7.1f} {pct(timed, 0.99):7.1f}"
              f" {sum(rates) / len(rates):8.1f} {pct(late, 0.5):10.1f}/{pct(late, 0.99):.1f}")
    for pool in pools.values():
        pool.shutdown()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=15.0, help="seconds per arrangement and round")
    parser.add_argument("--rounds", type=int, default=2, help="alternations of the three")
    parser.add_argument("--ahead", type=int, default=6, help="checks of replies made ahead running at once")
    parser.add_argument("--busy", type=int, default=1, help="busy loops at the model server's urgent level")
    parser.add_argument("--blas", type=int, help="numpy's OpenBLAS threads (default: heedful's, 1)")
    parser.add_argument("--levels", type=int, nargs="+", default=[embedded.BACKGROUND_NICE],
                        help="background nice offsets to compare beside +0 (default: the gateway's)")
    args = parser.parse_args()
    gate.prepare()
    for _ in range(20):
        _check()  # warm
    stop = multiprocessing.Event()
    spinners = [multiprocessing.Process(target=_spin, args=(stop,), daemon=True) for _ in range(args.busy)]
    for spinner in spinners:
        spinner.start()
    print(f"check threads bench: {os.cpu_count()} cores, {args.ahead} checks ahead at once, {args.busy} busy loop(s)"
          f" at +{embedded.URGENT_NICE}, OpenBLAS threads {os.environ.get('OPENBLAS_NUM_THREADS')}, load {os.getloadavg()[0]:.1f}")
    try:
        asyncio.run(_bench(args.seconds, args.rounds, args.ahead, args.levels))
    finally:
        stop.set()
        for spinner in spinners:
            spinner.join(5)
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
