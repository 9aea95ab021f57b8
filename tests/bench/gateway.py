"""Gateway benchmark (not a test), against the embedded llama.cpp server.

    ./run bench gateway [--rounds N]

Prints, for 1, 10 and 30 robots triggering at once: the gateway's own
overhead (end-to-end time minus time spent waiting on the backend) at p50 and
p99, the fallback share, time to first token and time to a validated
response. The backend is one CPU model server, so many robots queue on it;
the overhead figure is what the gateway adds on top.

    ./run bench gateway --pool 3 --out pool.jsonl        # raw outputs per type, topic and temperature, checked
    ./run bench gateway --picks POOL LABELS [--margins ...] [--min-ranks ...]

``--picks`` replays the pick over a pool against hand labels (issue 26): how many
said replies fit their moment, are near-copies of an example, or fall back. Kept
here: ``gateway_pool_a.jsonl`` and ``_b`` (made at 0.5, 0.8, 1.1 on 7824782's
prompt; the pick's changes were chosen on them: in-sample), ``_c`` (made at 0.5
after the choice, labelled before any replay: out of set for it, one labeller),
and ``gateway_pool_labels.tsv`` (``yes|no<TAB>type<TAB>text``, a strict reading:
a reply that ignores the moment, invents, rambles or does the sum does not fit). Made with ``--variants 5`` (the
five candidates of a reply made ahead, each on its prompt variant) and labelled by another labeller in
``gateway_pool_labels12.tsv`` (every passing text ranked 0.4 or more, labelled before any replay; replay them with
``--runs 5``): ``_d`` (2 replies per type and topic; the moment rules of that stop were written after reading it:
in-sample for them) and ``_e`` (1 per type and topic, made after every change of that stop: out of set).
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
from tests.samples import context, trigger  # noqa: E402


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


#: The situations of ``--pool``: a question of each topic the voice file's examples name (the prompt shows the topic only).
POOL_QUESTIONS = {"addition": "What is 8 + 6?", "subtraction": "What is 13 - 5?", "times tables": "What is 4 x 6?",
                  "division": "What is 18 divided by 3?", "fractions": "What is half of 14?",
                  "money": "How many 2p coins make 10p?"}
#: Cues a struggling trigger carries in the pool, in turn (each a line of the voice file's [struggling.cues]).
POOL_CUES = (["wrong_streak"], ["slowing", "frowning"], ["quiet"], ["wrong_streak", "quiet"])


async def pool(endpoint: str, server: EmbeddedServer | None, per: int, out: Path, variants: int = 0, canonical: bool = False) -> None:
    """``per`` raw outputs per trigger type, topic and configured temperature, each checked as a candidate is: one JSON
    line each (type, topic, temperature, variant, raw, verdict, text said, near-copy, rank) in ``out``, for labelling by
    hand and for comparing ways of picking among candidates offline. The prompt is the responder's own (``prompt_for``).
    ``variants`` N: instead, ``per`` outputs for each of the N candidates of a reply made ahead, at the first reply
    temperature, the i-th on prompt variant i as the responder asks for them (``canonical``: every one on variant 0)."""
    import json

    from heedful.shared.voice import near_copy

    backend = Backend(endpoint, processes=(server,) if server is not None else ())
    await backend.discover_model()
    responder = Responder(GatewayConfig(), backend)
    examples = responder.voice.example_replies()
    config = responder.config
    with out.open("w", encoding="utf-8") as sink:
        for kind in TRIGGER_TYPES:
            for number, (topic, question) in enumerate(POOL_QUESTIONS.items()):
                fired = trigger(kind, id=f"t-pool-{number}", quiz=context(topic=topic, question=question, accepted_answers=[]),
                                cues=POOL_CUES[number % len(POOL_CUES)] if kind == "struggling" else [])
                plan = ([(config.reply_temperatures[0], 0 if canonical else v) for v in range(variants)] if variants
                        else [(t, 0) for t in config.reply_temperatures[:3]])
                for temperature, variant in plan:
                    made = responder.prompt_for(fired, "grounded", variant=variant)
                    for _ in range(per):
                        done = await backend.complete(made.messages, temperature=temperature, max_tokens=config.max_tokens,
                                                      timeout=30.0, text=made.text, kind="prepared")
                        judged = responder.best(fired, done.text, [], complete=done.finish_reason != "length")
                        row = dict(type=kind, topic=topic, temperature=temperature, variant=variant, raw=done.text, verdict=judged.verdict,
                                   detail=judged.detail, text=judged.text, copy=near_copy(judged.text, examples) if judged.ok else None,
                                   rank=round(judged.rank, 3))
                        sink.write(json.dumps(row) + "\n")
                        sink.flush()
    await backend.aclose()


def picks(pool_file: Path, labels_file: Path, margins: tuple[float, ...], min_ranks: tuple[float, ...] = (),
          temperatures: int = 3) -> None:
    """What the pick (``attempts.pick``) says from the candidates of a ``--pool`` run, each raw output checked again by
    this tree's checker: per trigger type, how many said replies fit their moment by the hand labels in
    ``labels_file`` (lines ``yes|no<TAB>type<TAB>text``; "?" for a text not labelled), are near-copies, or fall back.
    The outputs of one type and topic at the pool's ``temperatures`` (its runs), the i-th of each, are one reply's candidates;
    while the pick is a near-copy or none passed, the next ones at the higher temperatures are its
    :data:`attempts.FRESH_TRIES`. ``margins``, ``min_ranks``: values of ``attempts.FRESH_MARGIN`` and ``MIN_RANK`` to
    compare (each alone, the other as configured)."""
    import collections
    import json

    from heedful.services.gateway import attempts
    from heedful.shared.voice import near_copy

    labels = {}
    for line in labels_file.read_text(encoding="utf-8").splitlines():
        fit, kind, text = line.split("\t")
        labels[(kind, text)] = fit
    responder = Responder(GatewayConfig(), Backend("http://127.0.0.1:9"))
    examples = responder.voice.example_replies()
    outputs: dict[tuple[str, str], list[attempts.Judged]] = collections.defaultdict(list)
    for line in pool_file.read_text(encoding="utf-8").splitlines():
        row = json.loads(line)
        fired = trigger(row["type"], quiz=context(topic=row["topic"], question=POOL_QUESTIONS[row["topic"]], accepted_answers=[]))
        outputs[(row["type"], row["topic"])].append(responder.best(fired, row["raw"], [], complete=True))
    print(f"{'setting':<18} {'trigger':<12} {'n':>3} {'fit':>5} {'unfit':>5} {'unlabelled':>10} {'near-copy':>9} {'fallback':>8}")
    configured = (attempts.FRESH_MARGIN, attempts.MIN_RANK)
    for setting in [(m, configured[1]) for m in margins] + [(configured[0], r) for r in min_ranks]:
        attempts.FRESH_MARGIN, attempts.MIN_RANK = setting
        name = "margin {} min {}".format(*setting)
        totals = collections.Counter()
        for kind in TRIGGER_TYPES:
            counts = collections.Counter()
            for topic in POOL_QUESTIONS:
                made = outputs[(kind, topic)]
                per = len(made) // temperatures  # the pool's outputs come temperature by temperature
                for i in range(per):
                    plan = [made[t * per + i] for t in range(temperatures)]
                    plan += [made[t * per + (i + 1) % per] for t in range(1, temperatures)][:attempts.FRESH_TRIES]
                    plan = [attempts._strong(j) for j in plan]
                    passed = [(j, n) for n, j in enumerate(plan[:temperatures]) if j.ok]
                    for extra in plan[temperatures:]:
                        if passed and not attempts.pick(passed)[0].copy:
                            break
                        if extra.ok:
                            passed.append((extra, len(passed)))
                    counts["n"] += 1
                    if not passed:
                        counts["fallback"] += 1
                        continue
                    said = attempts.pick(passed)[0]
                    counts["copy"] += near_copy(said.text, examples)
                    counts[{"yes": "fit", "no": "unfit"}.get(labels.get((kind, said.text), "?"), "unlabelled")] += 1
            totals.update(counts)
            print(f"{name:<18} {kind:<12} {counts['n']:>3} {counts['fit']:>5} {counts['unfit']:>5} {counts['unlabelled']:>10} "
                  f"{counts['copy']:>9} {counts['fallback']:>8}")
        n = totals["n"]
        print(f"{name:<18} {'all':<12} {n:>3} {totals['fit'] / n:>5.0%} {totals['unfit'] / n:>5.0%} {totals['unlabelled']:>10} "
              f"{totals['copy'] / n:>9.0%} {totals['fallback'] / n:>8.0%}")


def attempts_margin() -> float:
    from heedful.services.gateway import attempts

    return attempts.FRESH_MARGIN


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=20)
    parser.add_argument("--endpoint", help="an already running server (default: start the embedded one)")
    parser.add_argument("--pool", type=int, default=0, metavar="N", help="N raw outputs per type, topic and reply temperature")
    parser.add_argument("--variants", type=int, default=0, metavar="N", help="with --pool: N candidates of a reply made ahead")
    parser.add_argument("--canonical", action="store_true", help="with --variants: every candidate on the prompt's variant 0")
    parser.add_argument("--out", type=Path, default=Path("pool.jsonl"), help="with --pool: where the JSON lines go")
    parser.add_argument("--picks", type=Path, nargs=2, metavar=("POOL", "LABELS"), help="what the pick says from a --pool run")
    parser.add_argument("--margins", type=float, nargs="*", default=[], help="with --picks: FRESH_MARGIN values to compare")
    parser.add_argument("--runs", type=int, default=3, help="with --picks: the pool's runs per type and topic (its temperatures)")
    parser.add_argument("--min-ranks", type=float, nargs="*", default=[], help="with --picks: MIN_RANK values to compare")
    args = parser.parse_args()
    if args.picks:
        picks(args.picks[0], args.picks[1], tuple(args.margins) or (attempts_margin(),), tuple(args.min_ranks), args.runs)
    elif args.pool:
        with EmbeddedServer() as server:
            asyncio.run(pool(server.endpoint, server, args.pool, args.out, args.variants, args.canonical))
    elif args.endpoint:
        asyncio.run(main(args.endpoint, args.rounds))
    else:
        with EmbeddedServer() as server:
            asyncio.run(main(server.endpoint, args.rounds))
