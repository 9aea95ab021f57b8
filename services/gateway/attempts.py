"""The one loop that asks a model for something the robot can say (issue 25).

Fired triggers, replies prepared ahead and the child's questions all come
through :func:`ask`: wait for a slot of the backend (its :class:`~.slots.Slots`,
by priority), then one attempt per configured temperature until the ``check``
passes an output or the deadline comes. What varies between callers is only
the prompt and the check, which is an argument:

    ``await check(raw, complete) -> Judged``, ``complete`` False when ``max_tokens`` cut the output off.

With ``candidates`` above 1 (issue 26: best of several) the loop goes on after
a passing output while time allows, and the passing output the checker ranks
best is said; of those that rank about as well, one that is not a near-copy of
a voice-file example (``shared.voice.near_copy``, the session report's rule).
While the output that would be said is a near-copy, or none has passed, up to
:data:`FRESH_TRIES` more attempts are made, time allowing. A passing output the
checker ranks below :data:`MIN_RANK` is not said (a reply to a trigger, made now or ahead). Every attempt, passed or
not, is kept as an :class:`~heedful.shared.messages.Attempt` with its scores in the reply's
record; a model error becomes the attempt's verdict ("timeout",
"backend_error", "bad_response"), never an exception to the caller.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Awaitable, Callable, Coroutine
from dataclasses import dataclass, field
from typing import Any

import msgspec

from heedful.shared import messages as m
from heedful.shared.errors import LLMError, LLMTimeout, LLMUnavailable

from .backend import Backend, Completion
from .prompt import Prompt
from .slots import Kind, Shed

log = logging.getLogger(__name__)

#: Less time than this left: no new attempt starts.
MIN_ATTEMPT_SEC = 0.05
#: Attempts beyond the temperatures while the candidate that would be said is a near-copy of a voice-file example
#: (best of several only): the small base model copies its few-shot examples most of the time, and a reply
#: made ahead has the time for another try.
FRESH_TRIES = 2
#: A candidate that is no near-copy is said over a near-copy that ranks up to this much better (rank: the
#: checker's fit less its worst bad score, -1 to 1). Beyond it the copy fits clearly better and is said.
FRESH_MARGIN = 0.15
#: A passing candidate the checker ranks below this is not said (verdict "off_moment"): of the model's passing
#: outputs that ranked below it, most missed their moment by hand labels, and a fallback line always fits.
#: More attempts follow as for a refused one; a first sentence already said stands whatever its rank.
MIN_RANK = 0.4
#: The kinds the floor holds for: it was chosen on replies to triggers (tests/bench/gateway.py --pool). A tutor's answer
#: ("question") is not held to it: of the repo's hand-labelled good tutor answers that the checker passes, 31% of those
#: in its never-trained splits (80) rank below 0.4, and no tutor output was replayed for the choice.
RANKED = frozenset({"trigger", "prepared"})


@dataclass(frozen=True)
class Judged:
    """What a check made of one output: "ok" or why not, the text to say, the checker's scores."""

    verdict: str
    detail: str = ""
    text: str = ""
    scores: dict[str, float] = field(default_factory=dict)
    #: Higher is better, among passing outputs (the checker's fit less its worst bad score).
    rank: float = 0.0
    #: A near-copy of a voice-file example (``shared.voice.near_copy``): said only when no fresh one ranks about as well,
    #: and more candidates are looked for while it is the one that would be said (:data:`FRESH_TRIES`).
    copy: bool = False
    #: It says a sentence already said to the robot this session: said only when no fresh one ranks about as well
    #: (no more candidates are asked for on its account).
    repeats: bool = False

    @property
    def ok(self) -> bool:
        return self.verdict == "ok"


#: Judges one output.
Check = Callable[[str, bool], Awaitable[Judged]]


@dataclass
class Outcome:
    """What the attempts at one reply came to: the passing text ("" if none) and why the last failed."""

    text: str = ""
    reason: str = ""
    attempts: list[m.Attempt] = field(default_factory=list)
    queued_sec: float = 0.0
    #: The work never reached the model (its slot never came, or it was idle-only work).
    shed: bool = False

    @property
    def backend_sec(self) -> float:
        """Time spent in the model over all attempts."""
        return sum(a.elapsed_sec for a in self.attempts)


def verdict_of(exc: LLMError) -> str:
    """The attempt verdict for a model error."""
    if isinstance(exc, LLMTimeout):
        return "timeout"
    if isinstance(exc, LLMUnavailable):
        return "backend_error"
    return "bad_response"


def deadline_from(received: float, deadline_sec: float) -> float:
    """The monotonic deadline of work that arrived at wall-clock ``received`` with ``deadline_sec`` to answer."""
    return time.monotonic() + deadline_sec - (time.time() - received)


async def ask(backend: Backend, made: Prompt, check: Check, *, kind: Kind, robot_id: str, deadline: float,
              temperatures: tuple[float, ...], max_tokens: int, on_text: Callable[[str], None] | None = None,
              salvage: Callable[[], str] | None = None, affinity: str = "", candidates: int = 1, more_until: float | None = None,
              wanted: asyncio.Event | None = None, vary: Callable[[int], Prompt] | None = None) -> Outcome:
    """Ask ``backend`` until ``check`` passes an output (``candidates`` of them, time allowing) or ``deadline`` (monotonic) comes.

    ``more_until`` (monotonic): another candidate only if it would end by then (a reply made ahead,
    and its sound, must be ready before its trigger fires). ``on_text`` sees the output so far while
    it streams; ``salvage`` gives text already said from this output (a streamed first sentence),
    which stands as the reply when the rest fails or the model errs, and stops the search for more
    candidates (what follows must start with what was said). ``affinity`` names the prompt's kind,
    so a backend with several servers sends it where that prompt is cached. ``wanted``: see
    :func:`_no_more` (a candidate being written after one passed is dropped once it is set). ``vary(number)``: the
    prompt of each attempt after the first (``made`` without it)."""
    outcome = Outcome()
    passed: list[tuple[Judged, int]] = []  # (judgement, index into outcome.attempts)
    started = time.monotonic()
    try:
        async with backend.slots.hold(kind, robot_id, deadline, wanted) as waited:
            outcome.queued_sec = waited
            for number, temperature in enumerate(_plan(temperatures, candidates), start=1):
                left = deadline - time.monotonic()
                if not _another(backend, kind, robot_id, outcome, passed, number, left, len(temperatures), candidates,
                                more_until, wanted):
                    break
                asked = vary(number) if vary is not None and number > 1 else made
                try:
                    completion = await _unless(wanted if passed else None, backend.complete(
                        asked.messages, temperature=temperature, max_tokens=max_tokens, timeout=left, text=asked.text,
                        on_text=on_text, affinity=affinity, kind=kind, wanted=wanted))
                except _Wanted:
                    log.info("%s for %s wanted now: the candidate being written is dropped", kind, robot_id)
                    break
                except LLMError as exc:
                    outcome.reason = _failed(outcome, exc, number, temperature, max(0.0, left - (deadline - time.monotonic())), robot_id)
                    if _salvaged(outcome, passed, salvage):
                        break
                    continue
                checking = time.monotonic()
                checked = await check(completion.text, completion.finish_reason != "length")
                check_sec = time.monotonic() - checking
                kept = salvage() if salvage is not None else ""
                checked = _strong(checked) if kind in RANKED else checked
                if not checked.ok and kept:
                    checked = Judged("ok", text=kept)
                outcome.attempts.append(_record(number, temperature, completion, checked, check_sec))
                if checked.ok:
                    passed.append((checked, len(outcome.attempts) - 1))
                    if kept:
                        break  # a first sentence is out: the reply is this one
                    continue
                outcome.reason = checked.verdict
                log.debug("attempt %d for %s refused (%s: %s): %r", number, robot_id, checked.verdict, checked.detail, completion.text)
    except Shed as shed:
        outcome.shed = True
        outcome.reason = "deadline" if "deadline" in shed.why else "shed"
        outcome.queued_sec = time.monotonic() - started
        log.info("%s for %s shed before the model: %s", kind, robot_id, shed.why)
    _choose(outcome, passed, robot_id)
    return outcome



def _another(backend: Backend, kind: Kind, robot_id: str, outcome: Outcome, passed: list[tuple[Judged, int]], number: int,
             left: float, temperatures: int, candidates: int, more_until: float | None, wanted: asyncio.Event | None) -> bool:
    """Whether attempt ``number`` starts, ``left`` seconds before the deadline: not when too little time is left (the
    reason is then "deadline"), not beyond the ``temperatures`` unless the candidate that would be said is a near-copy
    or (best of several) none passed yet, and not once enough candidates passed (:func:`_no_more`)."""
    if left <= MIN_ATTEMPT_SEC:
        outcome.reason = outcome.reason or "deadline"
        return False
    copies = bool(passed) and pick(passed)[0].copy
    if number > temperatures and not copies and (passed or candidates <= 1):
        return False
    wanted_count = candidates + FRESH_TRIES if copies and candidates > 1 else candidates
    return not (passed and _no_more(backend, kind, robot_id, len(passed), wanted_count, outcome.attempts[-1].elapsed_sec,
                                    left, more_until, wanted))


def _strong(checked: Judged) -> Judged:
    """``checked``, or a refusal if it passed but ranks below :data:`MIN_RANK` (a check with no scores is not ranked)."""
    if checked.ok and checked.scores and checked.rank < MIN_RANK:
        return Judged("off_moment", f"ranks {checked.rank:.2f}, below {MIN_RANK}: too weak a fit to say", scores=checked.scores,
                      rank=checked.rank)
    return checked


def _plan(temperatures: tuple[float, ...], candidates: int) -> tuple[float, ...]:
    """The temperatures of the attempts, in order: the configured ones, then (best of several only) the
    :data:`FRESH_TRIES` that are made only while the candidate that would be said is a near-copy, at the higher ones."""
    if candidates <= 1:
        return temperatures
    higher = temperatures[1:] or temperatures
    return temperatures + tuple(higher[i % len(higher)] for i in range(FRESH_TRIES))


class _Wanted(Exception):
    """The reply is needed now and a candidate has passed already."""


async def _unless(wanted: asyncio.Event | None, work: Coroutine[Any, Any, Completion]) -> Completion:
    """``work``'s result, or :class:`_Wanted` (``work`` cancelled) as soon as ``wanted`` is set."""
    if wanted is None:
        return await work
    if wanted.is_set():
        work.close()
        raise _Wanted
    task = asyncio.ensure_future(work)
    waiting = asyncio.ensure_future(wanted.wait())
    try:
        await asyncio.wait((task, waiting), return_when=asyncio.FIRST_COMPLETED)
    finally:
        waiting.cancel()
        if not task.done():
            task.cancel()
            # Its own ``finally`` (the stream closed, the in-flight count) runs before the slot is handed on.
            await asyncio.wait({task})
    if task.cancelled():
        raise _Wanted
    return task.result()  # the completion, or its error for the loop to record


def _salvaged(outcome: Outcome, passed: list[tuple[Judged, int]], salvage: Callable[[], str] | None) -> bool:
    """After a model error: whether the first sentence of this attempt was said before it, and so is the reply."""
    if salvage is None or not (kept := salvage()):
        return False
    outcome.attempts[-1] = msgspec.structs.replace(outcome.attempts[-1], raw=kept, chosen=True)
    passed.append((Judged("ok", text=kept), -1))
    return True


def _no_more(backend: Backend, kind: Kind, robot_id: str, passed: int, candidates: int, last_sec: float, left: float,
             more_until: float | None, wanted: asyncio.Event | None) -> bool:
    """Whether to look for no further candidate, one having passed: :func:`_enough` of them; or the reply
    is ``wanted`` now (a reply made ahead whose trigger fired); or another robot's work, or more urgent
    work, waits for the model (another candidate is a luxury, another robot's first reply is not)."""
    if _enough(passed, candidates, last_sec, left, more_until) or (wanted is not None and wanted.is_set()):
        return True
    if backend.slots.needed_by_others(kind, robot_id):
        log.debug("%s for %s: others wait for the model, no more candidates", kind, robot_id)
        return True
    return False


def _record(number: int, temperature: float, completion: Completion, checked: Judged, check_sec: float) -> m.Attempt:
    """The record of one attempt the model answered, with the check's verdict and scores, and the wait for it."""
    return m.Attempt(number=number, temperature=temperature, raw=completion.text, verdict=checked.verdict,
                     detail=checked.detail[:1000], first_token_sec=completion.first_token_sec,
                     elapsed_sec=completion.elapsed_sec, scores=_bounded(checked.scores), check_sec=check_sec)


def _enough(passed: int, candidates: int, last_sec: float, left: float, more_until: float | None) -> bool:
    """Whether to stop looking for candidates: enough of them, or no time for another (as long as the last one took)."""
    return (passed >= candidates or left < 2 * last_sec
            or (more_until is not None and time.monotonic() + last_sec > more_until))


def _choose(outcome: Outcome, passed: list[tuple[Judged, int]], robot_id: str) -> None:
    """Say the passing output the checker ranks best (the only one, usually), or the best of those that are
    no near-copy of an example and repeat no sentence said this session, if it ranks within :data:`FRESH_MARGIN`
    of it; mark it in the record.

    It is marked whenever the record could mislead otherwise: among several that passed, and when
    a later candidate (looked for, time allowing) was refused, so the last attempt is not the one said.
    """
    if not passed:
        return
    best, index = pick(passed)
    outcome.text = best.text
    if index >= 0 and (len(passed) > 1 or index != len(outcome.attempts) - 1):
        outcome.attempts[index] = msgspec.structs.replace(outcome.attempts[index], chosen=True)
    if len(passed) > 1:
        log.info("best of %d candidates for %s (rank %.2f)", len(passed), robot_id, best.rank)


def pick(passed: list[tuple[Judged, int]]) -> tuple[Judged, int]:
    """The passing candidate to say (see :func:`_choose`): one that is no near-copy and repeats nothing said
    this session, if it ranks within :data:`FRESH_MARGIN` of the best; else the best
    that repeats no sentence said this session, whatever its rank, since every passing candidate fits and a child
    should not hear the same sentence twice while another fitting one is at hand (issue 26: with every candidate a near-copy, the
    best ranked one was said, though it ended as an earlier reply had); else the best."""
    top = max(judged.rank for judged, _ in passed)
    fresh = [p for p in passed if not p[0].copy and not p[0].repeats and p[0].rank >= top - FRESH_MARGIN]
    new = [p for p in passed if not p[0].repeats]
    return max(fresh or new or passed, key=lambda p: p[0].rank)


def _failed(outcome: Outcome, exc: LLMError, number: int, temperature: float, elapsed: float, robot_id: str) -> str:
    """Record an attempt the model failed; returns its verdict."""
    verdict = verdict_of(exc)
    outcome.attempts.append(m.Attempt(number=number, temperature=temperature, raw="", verdict=verdict, detail=str(exc)[:300],
                                      elapsed_sec=elapsed))
    log.info("%s attempt %d for %s: %s", verdict, number, robot_id, exc)
    return verdict


def _bounded(scores: dict[str, float]) -> dict[str, float]:
    return {k[:128]: round(float(v), 4) for k, v in list(scores.items())[:16]}
