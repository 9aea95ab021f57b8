"""The embedded servers' CPU priority (not a test; issue 30): what it buys a reply a child is waiting for.

    .venv/bin/python tests/bench/priority.py [--rounds 2] [--replies 6]

Four embedded servers on the real model, one thread each (as the gateway runs its own). One writes
replies a child waits for while the other three write replies ahead without pause: all four at the
urgent level (as without ``EmbeddedServer.follows_work``), and the three at the background level
(``working_on(False)``), alternating; then the one alone. Prints the median seconds per reply of each.

One run; compare its rows as ratios (the machine is shared). Needs root, CAP_SYS_NICE or RLIMIT_NICE to
lower a nice value again (else it says so and stops).
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import httpx  # noqa: E402

from heedful.services.gateway import embedded  # noqa: E402
from heedful.services.gateway.embedded import EmbeddedServer, may_lower_nice  # noqa: E402

PROMPT = "A kind robot tutor talks with a child during a maths quiz.\nThe child looked away.\nRobot:"


async def _reply(client: httpx.AsyncClient, endpoint: str, tokens: int) -> float:
    started = time.monotonic()
    response = await client.post(f"{endpoint}/completions", timeout=120,
                                 json={"prompt": PROMPT, "max_tokens": tokens, "temperature": 0.8, "stop": ["\n"]})
    response.raise_for_status()
    return time.monotonic() - started


async def _servers(rounds: int, replies: int, levels: list[int]) -> None:
    if not may_lower_nice():
        print("this process may not lower a nice value again (root, CAP_SYS_NICE or RLIMIT_NICE): part 1 not run")
        return
    servers = [EmbeddedServer(threads=1) for _ in range(4)]
    for server in servers:
        server.launch()
    try:
        for server in servers:
            server.wait_ready()
            server.follows_work = True
        urgent, ahead = servers[0], servers[1:]
        times: dict[str, list[float]] = {}
        async with httpx.AsyncClient() as client:
            for server in servers:
                await _reply(client, server.endpoint, 4)  # each reads the prompt once
            modes = (["three ahead, all at one level"] + [f"three ahead, in the background +{n}" for n in levels]) * rounds + ["alone"]
            for mode in modes:
                stop = asyncio.Event()

                async def write_ahead(server: EmbeddedServer, stop: asyncio.Event = stop) -> None:
                    while not stop.is_set():
                        await _reply(client, server.endpoint, 60)

                writers = []
                if mode != "alone":
                    if "+" in mode:
                        embedded.BACKGROUND_NICE = int(mode.rsplit("+", 1)[1])
                    for server in ahead:
                        server.working_on(True)  # the level set afresh each row
                        server.working_on(mode.endswith("one level"))
                        writers.append(asyncio.create_task(write_ahead(server)))
                    await asyncio.sleep(0.5)
                urgent.working_on(True)
                times.setdefault(mode, []).extend([await _reply(client, urgent.endpoint, 30) for _ in range(replies)])
                stop.set()
                await asyncio.gather(*writers)
        print(f"a reply a child waits for, urgent at +{embedded.URGENT_NICE}, seconds "
              f"(median of {replies * rounds} each; alone: {replies})")
        for mode, seconds in times.items():
            print(f"   {mode:<32} {statistics.median(seconds):.2f} s")
    finally:
        for server in servers:
            server.stop()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2, help="alternations of each comparison")
    parser.add_argument("--replies", type=int, default=6, help="replies timed per row and round")
    parser.add_argument("--levels", type=int, nargs="+", default=[embedded.BACKGROUND_NICE],
                        help="background nice values to compare (above the gateway's; default: the gateway's own)")
    args = parser.parse_args()
    print(f"priority bench: {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    asyncio.run(_servers(args.rounds, args.replies, args.levels))
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
