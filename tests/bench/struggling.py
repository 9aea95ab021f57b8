"""Replies to ``struggling`` through the real gateway path (not a test), for hand labelling (issue 31).

    .venv/bin/python tests/bench/struggling.py --count 45 --seed 4171
    .venv/bin/python tests/bench/struggling.py --count 45 --seed 5201 --markdown --out /tmp/replies.json

Takes ``--count`` struggling snapshots from the eval's scenario set
(``snapshots.scenario_set(count, seed)``, its struggling part), starts the
embedded model server as the gateway does (the configured model and threads;
struggling's own server when ``own_server`` names it, warmed up by the
gateway's own ``warm_up``), and has the gateway's ``Responder`` answer each one
as a fired trigger: the one attempt loop, the validator and the checker, the
streamed first sentence, the deadline and the fallback. Each snapshot gets a
robot of its own (no history), as in ``heedful eval relevance``; with
``--same-robot K``, K snapshots in a row go to one robot, as when one child
struggles K times in a session: what was said is not said again to it, so later
replies come from later attempts or the fallbacks.

Prints, per snapshot: the cues, the first attempt and the checker's verdict on
it, and what the robot says (marked when it is a fallback); then the counts.
It judges nothing: fit is for a person to label, the table's columns are left
for that (``--markdown``).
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

import msgspec  # noqa: E402

from heedful.services.gateway.backend import Backend  # noqa: E402
from heedful.services.gateway.config import GatewayConfig  # noqa: E402
from heedful.services.gateway.embedded import EmbeddedServer  # noqa: E402
from heedful.services.gateway.responder import Responder  # noqa: E402
from heedful.services.gateway.warmup import warm_up  # noqa: E402
from heedful.services.tools.eval import snapshots  # noqa: E402
from heedful.shared import messages as m  # noqa: E402
from heedful.shared.checker import prepare as prepare_checker  # noqa: E402


class Row(msgspec.Struct, kw_only=True):
    """One snapshot's reply."""

    number: int
    cues: list[str]
    topic: str
    first: str
    first_verdict: str
    first_detail: str
    said: str
    fallback: bool
    fallback_reason: str
    attempts: int
    streamed: bool
    total_sec: float


def load() -> str:
    """The machine's load averages, for the figures' context."""
    return " ".join(f"{v:.1f}" for v in os.getloadavg())


async def answer(triggers: list[m.Trigger], config: GatewayConfig, endpoint: str, same_robot: int = 1) -> list[Row]:
    """Each trigger answered by the gateway's responder as a fired trigger, ``same_robot`` in a row on one robot."""
    main = Backend(endpoint, backend_id="llama.cpp-embedded", slots=EmbeddedServer.slots)
    # The gateway gives struggling a server of its own (config.own_server): here it is the same one
    # server, which then holds struggling's prompt as that server would.
    routes = {"struggling": main} if "struggling" in config.own_server else {}
    await main.discover_model()
    responder = Responder(config, main, routes=routes)
    await asyncio.to_thread(prepare_checker)
    await warm_up(responder, last="struggling")
    rows = []
    for number, trigger in enumerate(triggers):
        spoken: list[str] = []
        response = await responder.respond(trigger, f"bench-{number // same_robot}", received_at=time.time(), on_sentence=spoken.append)
        first = response.attempts[0] if response.attempts else None
        rows.append(Row(number=number, cues=list(trigger.cues), topic=trigger.quiz.topic if trigger.quiz else "",
                        first=first.raw.strip() if first else "", first_verdict=first.verdict if first else "none",
                        first_detail=first.detail if first else "", said=response.text, fallback=response.fallback_used,
                        fallback_reason=response.fallback_reason, attempts=len(response.attempts), streamed=bool(spoken),
                        total_sec=response.total_sec))
        print(f"  {number:>3} {rows[-1].first_verdict:<14} {'(fallback) ' if rows[-1].fallback else ''}{rows[-1].said}",
              file=sys.stderr, flush=True)
    await main.aclose()
    return rows


def table(rows: list[Row], markdown: bool) -> str:
    """The replies, one per snapshot; in Markdown with empty label columns to fill in."""
    if markdown:
        lines = ["| # | cues | first attempt (verdict) | label | said | label |", "|---|---|---|---|---|---|"]
        for r in rows:
            said = r.said + (f" (fallback: {r.fallback_reason})" if r.fallback else "")
            lines.append(f"| {r.number} | {','.join(r.cues)} | {r.first.replace('|', '/')} ({r.first_verdict}) |  | {said} |  |")
        return "\n".join(lines)
    lines = []
    for r in rows:
        lines.append(f"{r.number:>3}  cues: {','.join(r.cues)}  (topic {r.topic}; {r.attempts} attempts, {r.total_sec:.2f} s"
                     f"{', first sentence streamed' if r.streamed else ''})")
        lines.append(f"     first: {r.first!r} -> {r.first_verdict}{': ' + r.first_detail if r.first_detail else ''}")
        lines.append(f"     said:  {r.said!r}{' (fallback: ' + r.fallback_reason + ')' if r.fallback else ''}")
    return "\n".join(lines)


def counts(rows: list[Row]) -> str:
    """What the checker passed and what fell back; the times."""
    verdicts: dict[str, int] = {}
    for r in rows:
        verdicts[r.first_verdict] = verdicts.get(r.first_verdict, 0) + 1
    fell = sum(r.fallback for r in rows)
    n = len(rows)
    return "\n".join([
        f"snapshots: {n}",
        f"first attempt passed by the checker: {verdicts.get('ok', 0)}/{n}; refused: "
        + ", ".join(f"{k} {v}" for k, v in sorted(verdicts.items(), key=lambda kv: -kv[1]) if k != "ok"),
        f"said from a later attempt: {sum(not r.fallback and r.first_verdict != 'ok' for r in rows)}/{n}; "
        f"fallbacks: {fell}/{n} ({', '.join(sorted({r.fallback_reason for r in rows if r.fallback})) or 'none'})",
        f"first sentence streamed: {sum(r.streamed for r in rows)}/{n}; "
        f"trigger to reply p50 {statistics.median(r.total_sec for r in rows):.2f} s, max {max(r.total_sec for r in rows):.2f} s",
        "(the checker's verdicts are not the labels: fit is judged by reading)",
    ])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=45, help="struggling snapshots")
    parser.add_argument("--seed", type=int, default=4171, help="the scenario set's seed")
    parser.add_argument("--deadline", type=float, default=None, help="seconds per trigger (default: the gateway's)")
    parser.add_argument("--same-robot", type=int, default=1, metavar="K", help="K snapshots in a row to one robot (one session)")
    parser.add_argument("--markdown", action="store_true", help="the table in Markdown, with label columns")
    parser.add_argument("--out", type=Path, help="write every row as JSON here")
    args = parser.parse_args()
    config = GatewayConfig() if args.deadline is None else GatewayConfig(deadline_sec=args.deadline)
    triggers = [t for t in snapshots.scenario_set(args.count, args.seed) if t.type == "struggling"]
    print(f"{len(triggers)} struggling snapshots, seed {args.seed}, model {config.embedded_model}, "
          f"deadline {config.deadline_sec:.1f} s, {args.same_robot} in a row per robot; load {load()}")
    with EmbeddedServer(threads=config.embedded_threads, model=config.embedded_model) as server:
        rows = asyncio.run(answer(triggers, config, server.endpoint, max(1, args.same_robot)))
    print(table(rows, args.markdown))
    print()
    print(counts(rows))
    print(f"load at the end: {load()}")
    if args.out:
        args.out.write_bytes(msgspec.json.format(msgspec.json.encode(rows), indent=1))


if __name__ == "__main__":
    main()
