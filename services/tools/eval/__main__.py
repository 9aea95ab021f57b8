"""``heedful eval relevance`` and ``heedful eval latency``.

    heedful eval relevance --per-type 8                  # the embedded model, every strategy, both modes
    heedful eval relevance --embedded gemma-3-270m SmolLM2-135M --strategies fewshot_completion fewshot_chat
    heedful eval relevance --endpoint URL --compare URL  # e.g. Phi-3-mini on vLLM against the local model
    heedful eval relevance --sessions s-1234abcd         # the triggers of recorded sessions
    heedful eval latency [SESSION ...]                   # Table II from session logs
    heedful eval questions                               # the child's-question path on its tune and held-out sets
"""

from __future__ import annotations

import argparse
import asyncio
import sys
from collections.abc import Sequence
from pathlib import Path

import msgspec

from heedful.services.gateway.config import EMBEDDED, ONE_DEADLINE, GatewayConfig
from heedful.services.gateway.embedded import EmbeddedServer
from heedful.shared.errors import HeedfulError
from heedful.shared.paths import data_dir
from heedful.shared.service import setup_logging
from heedful.shared.sessions import SessionStore

from . import latency, relevance, snapshots


def _relevance(args: argparse.Namespace) -> int:
    from rich.progress import Progress

    from .labelled import HandLabels, heldout_table

    for session_id in args.sessions or []:
        SessionStore().require(session_id)  # a mistyped id: UnknownSession names the nearest
    print(heldout_table(show_wrong=args.show_wrong))
    if args.heldout_only:
        return 0
    labels = HandLabels.shipped()

    triggers = snapshots.from_sessions(args.sessions) if args.sessions else snapshots.scenario_set(args.per_type, args.seed)
    if not triggers:
        print("heedful eval: no triggers to evaluate", file=sys.stderr)
        return 1
    config = GatewayConfig(deadline_sec=args.deadline, deadlines=ONE_DEADLINE)  # the same time for every trigger
    strategies = tuple(args.strategies)
    endpoints: dict[str, str] = {}
    if args.endpoint:
        endpoints[args.name or "endpoint"] = args.endpoint
    if args.compare:
        endpoints[args.compare_name or "compare"] = args.compare
    embedded = args.embedded if args.embedded is not None else ([] if endpoints else [config.embedded_model])
    result = relevance.Result()
    with Progress(transient=False) as bar:
        task = bar.add_task("responses", total=len(triggers) * 2 * len(strategies) * (len(endpoints) + len(embedded)))
        tick = lambda: bar.advance(task)  # noqa: E731
        # One embedded server at a time: two would share the same two cores.
        for name in embedded:
            with EmbeddedServer(model=name) as server:
                part = asyncio.run(relevance.evaluate(triggers, {name: server.endpoint}, config=config, judge_endpoint=args.judge,
                                                      templated=False, progress=tick, strategies=strategies, labels=labels))
            result.rows += part.rows
        part = asyncio.run(relevance.evaluate(triggers, endpoints, config=config, judge_endpoint=args.judge,
                                              progress=tick, strategies=strategies, labels=labels))
        result.rows += part.rows
    print("\nRelevance of the raw model output (first attempt):")
    print(relevance.render(result, "raw"))
    print("\nRelevance of what the robot would say (after validation, the relevance gate, retries and fallback):")
    print(relevance.render(result, "said"))
    print("\n" + relevance.summary(result))
    out = args.out or data_dir() / "eval" / "relevance.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_bytes(msgspec.json.format(msgspec.json.encode(result.rows), indent=1))
    print(f"\nevery prompt, response and verdict: {out}")
    unlabelled = labels.write_unlabelled(out.with_name("unlabelled.txt"))
    if unlabelled:
        print(f"{unlabelled} replies nobody has labelled yet, to label by hand: {out.with_name('unlabelled.txt')}")
    return 0


def _latency(args: argparse.Namespace) -> int:
    store = SessionStore()
    ids = [store.require(s) for s in args.sessions] or store.ids()  # a mistyped id: UnknownSession names the nearest
    if not ids:
        print("heedful eval: no sessions recorded yet", file=sys.stderr)
        return 1
    print(latency.render(latency.table(ids, store)))
    return 0


def _questions(args: argparse.Namespace) -> int:
    from heedful.quiz import bank as banks
    from heedful.services.quiz.explainer import for_bank

    from . import questions

    bank = banks.resolve(args.bank)
    explainer = for_bank(bank)
    failed = False
    for name in args.sets or questions.SETS:
        outcome = questions.run(name, questions.load_set(name), explainer, bank)
        print(questions.render(outcome, show_wrong=not args.quiet))
        failed |= outcome.revealing > 0 or outcome.caring_right < outcome.caring_expected or outcome.hints_to_caring > 0
    print("(tune sets and safeguarding-redteam are in-sample: the thresholds and the list were chosen on them; "
          "the held-out sets were not used to tune)")
    return 1 if failed else 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful eval``."""
    parser = argparse.ArgumentParser(prog="heedful eval", description=__doc__.splitlines()[0])
    parser.add_argument("--log-level", default="WARNING")
    sub = parser.add_subparsers(dest="command", required=True)
    rel = sub.add_parser("relevance", help="Table I: grounded against ungrounded relevance")
    rel.add_argument("--per-type", type=int, default=5, help="scenario snapshots per trigger type")
    rel.add_argument("--seed", type=int, default=1)
    rel.add_argument("--sessions", nargs="*", help="evaluate the triggers of these recorded sessions instead")
    rel.add_argument("--endpoint", help="an OpenAI-compatible endpoint (default: the embedded model)")
    rel.add_argument("--embedded", nargs="*", choices=sorted(EMBEDDED), help="embedded models to run (default: the configured one)")
    rel.add_argument("--strategies", nargs="+", choices=["chat", "fewshot_chat", "fewshot_completion"],
                     default=["fewshot_completion", "chat"], help="prompt strategies, each in both modes")
    rel.add_argument("--name", help="its column name")
    rel.add_argument("--compare", help="a second endpoint, side by side")
    rel.add_argument("--compare-name")
    rel.add_argument("--judge", default="", help="an LLM-as-judge endpoint, given the same rubric")
    rel.add_argument("--deadline", type=float, default=10.0, help="seconds per trigger, any type (live: 3; a hand or head 1.5)")
    rel.add_argument("--out", type=Path, help="where the JSON of every row goes")
    rel.add_argument("--heldout-only", action="store_true", help="only the checker against the hand-labelled held-out corpus and outputs")
    rel.add_argument("--show-wrong", action="store_true", help="list the held-out replies the checker got wrong")
    lat = sub.add_parser("latency", help="Table II from session logs")
    lat.add_argument("sessions", nargs="*")
    qs = sub.add_parser("questions", help="the child's questions: right concept (or rightly none), on tune and held-out sets")
    qs.add_argument("sets", nargs="*", help="set names (tune, heldout, safeguarding-tune|-heldout|-redteam|-dev|-dev2) or files")
    qs.add_argument("--bank", default="maths-7-14")
    qs.add_argument("--quiet", action="store_true", help="figures only, not each miss")
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    try:
        if args.command == "questions":
            return _questions(args)
        return _relevance(args) if args.command == "relevance" else _latency(args)
    except HeedfulError as exc:
        print(f"heedful eval: {exc}", file=sys.stderr)
        return exc.exit_code
