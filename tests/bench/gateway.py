"""Gateway benchmark (not a test), against the embedded llama.cpp server.

    ./run bench gateway [--rounds N]

Prints, for 1, 10 and 30 robots triggering at once: the gateway's own
overhead (end-to-end time minus time spent waiting on the backend) at p50 and
p99, the fallback share, time to first token and time to a validated
response. The backend is one CPU model server, so many robots queue on it;
the overhead figure is what the gateway adds on top.
"""

from __future__ import annotations

import argparse
import asyncio
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from heedful.services.gateway.backend import Backend  # noqa: E402
from heedful.services.gateway.config import GatewayConfig  # noqa: E402
from heedful.services.gateway.embedded import EmbeddedServer  # noqa: E402
from heedful.services.gateway.responder import Responder  # noqa: E402
from heedful.shared.messages import TRIGGER_TYPES  # noqa: E402
from tests.samples import trigger  # noqa: E402


def pct(values: list[float], q: int) -> float:
    if len(values) < 2:
        return values[0] if values else float("nan")
    return statistics.quantiles(values, n=100, method="inclusive")[q - 1]


async def burst(responder: Responder, robots: int, round_no: int) -> list:
    kinds = list(TRIGGER_TYPES)
    return await asyncio.gather(*(
        responder.respond(trigger(kinds[(i + round_no) % 5], id=f"t-{round_no}-{i}", robot_id=f"marty-{i}"), f"marty-{i}")
        for i in range(robots)
    ))


async def main(endpoint: str, rounds: int) -> None:
    backend = Backend(endpoint)
    await backend.discover_model()
    responder = Responder(GatewayConfig(), backend)
    await burst(responder, 1, 0)  # warm the server's prompt cache
    print(f"backend: {backend.backend_id} ({backend.model}), deadline {responder.config.deadline_sec} s")
    print(
        f"{'robots':>6} {'n':>4} {'overhead p50':>13} {'p99':>9} {'queued p50':>11} {'fallback':>9} "
        f"{'1st token p50':>14} {'validated p50':>14}"
    )
    for robots in (1, 10, 30):
        responses = []
        for r in range(rounds if robots == 1 else max(1, rounds // 5)):
            responses += await burst(responder, robots, r)
        # The gateway's own time: neither the backend's nor the wait for a free backend slot.
        overhead = [(x.total_sec - x.backend_sec - x.queued_sec) * 1000 for x in responses]
        queued = [x.queued_sec for x in responses]
        first = [a.first_token_sec for x in responses for a in x.attempts if a.first_token_sec]
        validated = [x.total_sec for x in responses if not x.fallback_used]
        fallback = sum(x.fallback_used for x in responses) / len(responses)
        print(
            f"{robots:>6} {len(responses):>4} {pct(overhead, 50):>10.2f} ms {pct(overhead, 99):>6.2f} ms "
            f"{pct(queued, 50):>9.2f} s {fallback:>8.0%}"
            f" {pct(first, 50) if first else float('nan'):>12.2f} s {pct(validated, 50) if validated else float('nan'):>12.2f} s"
        )
    await backend.aclose()


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=20)
    parser.add_argument("--endpoint", help="an already running server (default: start the embedded one)")
    args = parser.parse_args()
    if args.endpoint:
        asyncio.run(main(args.endpoint, args.rounds))
    else:
        with EmbeddedServer() as server:
            asyncio.run(main(server.endpoint, args.rounds))
