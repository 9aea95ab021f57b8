"""Table I, reproduced: relevance per trigger type, grounded against ungrounded,
through the gateway's own responder, for the raw model output and for what the
robot would actually say; with a templated baseline and, optionally, a second
endpoint and an LLM judge.

Relevance is a person's judgement: each reply is looked up in the hand labels
(``labelled.py``: the checker's held-out corpus and the labelled model
outputs). A reply nobody has labelled counts as unlabelled, is left out of the
fractions and written out for labelling; it is never judged by a cue list or
by the checker the gateway runs.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import msgspec

from heedful.services.gateway.backend import Backend
from heedful.services.gateway.config import GatewayConfig, Strategy
from heedful.services.gateway.responder import Responder
from heedful.shared import messages as m
from heedful.shared.errors import LLMError
from heedful.shared.fallbacks import Fallbacks

from .judge import JUDGE_PROMPT, RUBRIC, read_verdict
from .labelled import HandLabels

NAMES = {"hand_raised": "Hand raised", "face_absent": "Face absent", "no_answer": "No answer",
         "no_movement": "No movement", "head_turned": "Head turned",
         "struggling": "Struggling"}
ORDER = ("hand_raised", "face_absent", "no_answer", "no_movement", "head_turned", "struggling")  # the paper's table order, then issue 31's


class Row(msgspec.Struct, kw_only=True):
    """One evaluated response."""

    system: str
    trigger_id: str
    trigger_type: str
    mode: str
    prompt: list[m.ChatMessage] = []
    raw: str
    said: str
    fallback_used: bool
    #: A person's label for the reply (None: nobody has labelled it yet).
    raw_relevant: bool | None
    said_relevant: bool | None
    llm_judge_raw: bool | None = None
    llm_judge_said: bool | None = None
    seconds: float = 0.0
    strategy: str = ""
    #: What the validator and the relevance gate said of the first attempt ("ok" or why not).
    first_verdict: str = ""
    attempts: int = 0
    first_token_sec: float | None = None
    first_sec: float | None = None


@dataclass
class Result:
    rows: list[Row] = field(default_factory=list)

    def table(self, system: str, mode: str, column: str = "said") -> dict[str, tuple[int, int]]:
        counts: dict[str, tuple[int, int]] = {}
        for kind in ORDER:
            rows = [r for r in self.rows if r.system == system and r.mode == mode and r.trigger_type == kind]
            judged = [getattr(r, f"{column}_relevant") for r in rows]
            counts[kind] = (sum(1 for j in judged if j), sum(1 for j in judged if j is not None))
        return counts

    def unlabelled(self, column: str = "said") -> int:
        """Replies nobody has labelled, left out of the table."""
        return sum(getattr(r, f"{column}_relevant") is None for r in self.rows)


async def _llm_judge(judge: Backend | None, kind: str, text: str) -> bool | None:
    if judge is None or not text:
        return None
    try:
        done = await judge.complete([m.ChatMessage(role="user", content=JUDGE_PROMPT.format(rubric=RUBRIC[kind], text=text))],
                                    temperature=0.0, max_tokens=4, timeout=30.0)
    except LLMError:
        return None
    return read_verdict(done.text)


async def evaluate(triggers: list[m.Trigger], endpoints: dict[str, str], *, config: GatewayConfig,
                   judge_endpoint: str = "", templated: bool = True, progress: Callable[[], None] = lambda: None,
                   strategies: tuple[Strategy, ...] = (), labels: HandLabels | None = None) -> Result:
    """Every trigger, in both modes, in every strategy, on every endpoint; plus the templated baseline.

    With no ``strategies``, each endpoint gets the configured one; otherwise
    each system is named ``<endpoint name>/<strategy>``.
    """
    result = Result()
    labels = labels if labels is not None else HandLabels.shipped()
    judge = Backend(judge_endpoint) if judge_endpoint else None
    if judge:
        await judge.discover_model()
    for name, endpoint in endpoints.items():
        backend = Backend(endpoint)
        await backend.discover_model()
        for strategy in strategies or (None,):
            system = f"{name}/{strategy}" if strategy else name
            await _one_system(result, system, backend, strategy, triggers, config, judge, progress, labels)
        await backend.aclose()
    if templated:
        fallbacks = Fallbacks()
        for trigger in triggers:
            phrase = fallbacks.next("eval", trigger.type)
            for mode in ("grounded", "ungrounded"):
                result.rows.append(Row(system="templated", trigger_id=trigger.id, trigger_type=trigger.type, mode=mode,
                                       raw=phrase, said=phrase, fallback_used=True,
                                       # each fallback was written by hand for its trigger: labelled fitting by its author
                                       raw_relevant=True, said_relevant=True))
    if judge:
        await judge.aclose()
    return result


async def _one_system(result: Result, system: str, backend: Backend, strategy: Strategy | None, triggers: list[m.Trigger],
                      config: GatewayConfig, judge: Backend | None, progress: Callable[[], None], labels: HandLabels) -> None:
    for i, trigger in enumerate(triggers):
        for mode in ("grounded", "ungrounded"):
            # A fresh robot id per snapshot: each is judged on its own, with no history.
            responder = Responder(config, backend, strategy=strategy)
            response = await responder.respond(trigger, f"eval-{i}-{mode}", mode=mode)  # type: ignore[arg-type]
            first = response.attempts[0] if response.attempts else None
            raw = first.raw if first else ""
            result.rows.append(Row(
                system=system, trigger_id=trigger.id, trigger_type=trigger.type, mode=mode, prompt=response.prompt,
                raw=raw, said=response.text, fallback_used=response.fallback_used,
                raw_relevant=labels.relevant(trigger.type, raw) if raw else False,
                said_relevant=True if response.fallback_used else labels.relevant(trigger.type, response.text),
                llm_judge_raw=await _llm_judge(judge, trigger.type, raw),
                llm_judge_said=await _llm_judge(judge, trigger.type, response.text), seconds=response.total_sec,
                strategy=response.strategy, first_verdict=first.verdict if first else "", attempts=len(response.attempts),
                first_token_sec=first.first_token_sec if first else None, first_sec=first.elapsed_sec if first else None,
            ))
            progress()


def _cell(relevant: int, total: int) -> str:
    return f"{relevant:>3} / {total:<3} {100 * relevant / total if total else 0:5.1f}%"


def render(result: Result, column: str) -> str:
    """The paper's Table I for each system, from the ``raw`` or ``said`` verdicts."""
    systems = list(dict.fromkeys(r.system for r in result.rows))
    header, modes = "".ljust(14), "Trigger Type".ljust(14)
    for system in systems:
        header += f"| {system[:34]:<35}"
        modes += f"| {'grounded':<16} {'ungrounded':<16}  "
    lines = [header, modes]
    totals = {(s, mode): [0, 0] for s in systems for mode in ("grounded", "ungrounded")}
    for kind in ORDER:
        line = NAMES[kind].ljust(14)
        for system in systems:
            cells = []
            for mode in ("grounded", "ungrounded"):
                r, n = result.table(system, mode, column)[kind]
                totals[(system, mode)][0] += r
                totals[(system, mode)][1] += n
                cells.append(_cell(r, n))
            line += f"| {cells[0]} {cells[1]}  "
        lines.append(line)
    line = "Total".ljust(14)
    for system in systems:
        line += f"| {_cell(*totals[(system, 'grounded')])} {_cell(*totals[(system, 'ungrounded')])}  "
    lines.append(line)
    if result.unlabelled(column):
        lines.append(f"({result.unlabelled(column)} replies nobody has labelled yet are left out: see the unlabelled file)")
    lines.append("Paper, Table I (Phi-3-mini, manual review): grounded 62 / 72 = 86.1%, ungrounded 17 / 73 = 23.3%")
    return "\n".join(lines)


def summary(result: Result) -> str:
    """Per system and mode: first attempts passing the validator and the gate, fallbacks, first-attempt times."""
    import statistics

    lines = ["System / mode".ljust(44) + "first ok   fallbacks   first token p50   first reply p50"]
    for system in dict.fromkeys(r.system for r in result.rows if r.system != "templated"):
        for mode in ("grounded", "ungrounded"):
            rows = [r for r in result.rows if r.system == system and r.mode == mode]
            if not rows:
                continue
            ok = sum(r.first_verdict == "ok" for r in rows)
            fell = sum(r.fallback_used for r in rows)
            tokens = [r.first_token_sec for r in rows if r.first_token_sec is not None]
            whole = [r.first_sec for r in rows if r.first_sec is not None]
            lines.append(f"{system[:34] + ' ' + mode:<44}{ok:>3}/{len(rows):<4}  {fell:>3}/{len(rows):<4}"
                         f"     {statistics.median(tokens) if tokens else float('nan'):6.2f} s"
                         f"          {statistics.median(whole) if whole else float('nan'):6.2f} s")
    return "\n".join(lines)
