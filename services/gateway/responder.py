"""From a trigger to something the robot can say: prompt, attempts at rising
temperatures, validation, the relevance gate, and the fallback when time or
attempts run out.

The model's output streams in. As soon as its first sentence is complete and
passes the validator and the gate on its own, it is handed to ``on_sentence``
(the gateway publishes it, so speech starts while the rest is written). The
final text is the longest run of whole sentences from the start that passes
both: a refused second sentence is dropped, and the first is said alone.
"""

from __future__ import annotations

import asyncio
import collections
import logging
import random
import re
import time
import uuid
from dataclasses import dataclass, field
from typing import Callable

from heedful.shared import messages as m
from heedful.shared.errors import LLMError, LLMTimeout, LLMUnavailable
from heedful.shared.fallbacks import Fallbacks
from heedful.shared.validation import Verdict, validate
from heedful.shared.voice import Voice, resolve

from . import gate, prompt
from .backend import Backend
from .config import GatewayConfig, Strategy

log = logging.getLogger(__name__)

_SENTENCE = re.compile(r"(?<=[.!?])\s+")


def sentences(text: str) -> list[str]:
    """Whole sentences, in order; text after the last full stop counts as one."""
    return [s for s in (p.strip() for p in _SENTENCE.split(text.strip())) if s]


class History(collections.OrderedDict[str, collections.deque[str]]):
    """The recent responses of each robot, for at most ``robots`` robots (the least recent are forgotten)."""

    def __init__(self, per_robot: int, robots: int = 1000) -> None:
        super().__init__()
        self.per_robot = per_robot
        self.robots = robots

    def __missing__(self, robot_id: str) -> collections.deque[str]:
        while len(self) >= self.robots:
            self.popitem(last=False)
        self[robot_id] = collections.deque(maxlen=self.per_robot)
        return self[robot_id]


@dataclass
class _Outcome:
    """What the attempts at one reply came to: the passing text ("" if none), why the last failed."""

    text: str = ""
    reason: str = ""
    attempts: list[m.Attempt] = field(default_factory=list)
    queued_sec: float = 0.0


class Responder:
    """Makes one validated, relevant response per trigger, for any number of robots at once."""

    def __init__(self, config: GatewayConfig, backend: Backend, fallbacks: Fallbacks | None = None, *,
                 strategy: Strategy | None = None, voice: Voice | None = None, routes: dict[str, Backend] | None = None) -> None:
        self.config = config
        self.backend = backend
        #: Trigger types answered by a backend of their own (an embedded server that holds only their prompt).
        self.routes = dict(routes or {})
        self.voice = voice or resolve(config.voice)
        self.fallbacks = fallbacks or Fallbacks(self.voice.fallbacks())
        self.strategy: Strategy = strategy or config.strategy_for(embedded=not config.endpoint)
        self._history = History(config.history)
        slots = config.max_concurrent or (64 if config.endpoint else 1)
        self._slots = {id(b): asyncio.Semaphore(slots) for b in (backend, *self.routes.values())}

    def backend_for(self, kind: str) -> Backend:
        """The backend that answers triggers of type ``kind``."""
        return self.routes.get(kind, self.backend)

    def mode_for(self, robot_id: str) -> m.Mode:
        """The prompt mode for a robot: its own setting, else the default."""
        return self.config.modes.get(robot_id, self.config.mode)

    def prompt_for(self, trigger: m.Trigger, mode: m.Mode, history: list[str] | None = None) -> prompt.Prompt:
        """The prompt for a trigger. A stable example order per trigger type keeps
        the prompt's long prefix the same, so the model server reuses it."""
        return prompt.make(self.strategy, trigger, mode, history or [], self.config, self.voice, random.Random(f"{trigger.type}{mode}"))

    def check(self, trigger: m.Trigger, text: str, history: list[str]) -> Verdict:
        """The validator, then the relevance gate, then no repeat of a recent reply."""
        checked = validate(text, trigger.observation, trigger.quiz)
        if checked.ok:
            checked = gate.check(trigger.type, checked.text, quiz=trigger.quiz)
        if checked.ok and checked.text in history:
            checked = Verdict("repeated", "same as a recent response")
        return checked

    def best(self, trigger: m.Trigger, raw: str, history: list[str], *, complete: bool, at_least: int = 1) -> Verdict:
        """The longest run of whole sentences from the start that passes every check.

        ``complete`` is False when the output was cut off, so its last
        sentence is unfinished; ``at_least`` keeps sentences already spoken.
        """
        parts = sentences(raw)
        if not complete and parts and not re.search(r"[.!?]$", parts[-1]):
            parts = parts[:-1]
        first: Verdict | None = None
        for count in range(len(parts), at_least - 1, -1):
            checked = self.check(trigger, " ".join(parts[:count]), history)
            if checked.ok:
                return checked
            first = first or checked
        if first is not None:
            return first
        return Verdict("truncated", f"cut off at {self.config.max_tokens} tokens") if raw.strip() else Verdict("empty")

    async def respond(self, trigger: m.Trigger, robot_id: str, *, mode: m.Mode | None = None, received_at: float | None = None,
                      on_sentence: Callable[[str], None] | None = None, record: bool = True,
                      deadline_sec: float | None = None) -> m.LLMResponse:
        """The response to ``trigger``; always returns, within the deadline, with speakable text.

        ``record`` False leaves the robot's history alone (a reply prepared
        ahead that may never be said); ``deadline_sec`` replaces the
        configured deadline (a preparation has until its trigger fires, and then some).
        """
        received = received_at or time.time()
        deadline = time.monotonic() + (deadline_sec or self.config.deadline_sec) - (time.time() - received)
        mode = mode or self.mode_for(robot_id)
        history = list(self._history[robot_id])
        made = self.prompt_for(trigger, mode, history)
        outcome = await self._attempt(trigger, robot_id, made, history, deadline, on_sentence)
        fallback = not outcome.text
        text = self.fallbacks.next(robot_id, trigger.type) if fallback else outcome.text
        reason = (outcome.reason or "no_attempts") if fallback else ""
        if record:
            self._history[robot_id].append(text)
        done = time.time()
        attempts = outcome.attempts
        backend = self.backend_for(trigger.type)
        response = m.LLMResponse(
            id=f"r-{uuid.uuid4().hex[:12]}", trigger_id=trigger.id, robot_id=robot_id, trigger_type=trigger.type, mode=mode,
            text=text, fallback_used=fallback, fallback_reason=reason, attempts=attempts,
            prompt=made.record, backend_id=backend.backend_id, model=backend.model, received_at=received,
            total_sec=done - received, backend_sec=sum(a.elapsed_sec for a in attempts), t=done, queued_sec=outcome.queued_sec,
            strategy=made.strategy,
        )
        log.info("%s %s for %s in %.2f s%s", mode, trigger.type, robot_id, response.total_sec, f" (fallback: {reason})" if fallback else "")
        log.debug("response to %s: %s", trigger.id, text)  # the robot's words stay out of the journal at INFO
        return response

    async def _attempt(self, trigger: m.Trigger, robot_id: str, made: prompt.Prompt, history: list[str], deadline: float,
                       on_sentence: Callable[[str], None] | None) -> _Outcome:
        """Ask the model at each configured temperature until a reply passes or the deadline comes.

        A first sentence that passes on its own is handed to ``on_sentence``
        while the rest is still being written; if the whole reply then fails,
        that first sentence is the reply.
        """
        outcome = _Outcome()
        spoken: list[str] = []  # the sentences handed to on_sentence already

        def stream(so_far: str) -> None:
            if spoken or on_sentence is None:
                return
            parts = sentences(so_far)
            if len(parts) < 2:
                return  # the first sentence is complete only once the next one starts
            checked = self.check(trigger, parts[0], history)
            if checked.ok:
                spoken.append(checked.text)
                on_sentence(checked.text)

        waiting = time.monotonic()
        backend = self.backend_for(trigger.type)
        async with self._slots[id(backend)]:
            outcome.queued_sec = time.monotonic() - waiting
            for number, temperature in enumerate(self.config.temperatures, start=1):
                left = deadline - time.monotonic()
                if left <= 0.05:
                    outcome.reason = "deadline"
                    break
                try:
                    completion = await backend.complete(made.messages, temperature=temperature, max_tokens=self.config.max_tokens,
                                                             timeout=left, text=made.text, on_text=stream)
                except LLMError as exc:
                    verdict = "timeout" if isinstance(exc, LLMTimeout) else "backend_error" if isinstance(exc, LLMUnavailable) else "bad_response"
                    outcome.attempts.append(m.Attempt(number=number, temperature=temperature, raw="", verdict=verdict, detail=str(exc)[:300],
                                                      elapsed_sec=max(0.0, left - (deadline - time.monotonic()))))
                    log.info("%s attempt %d for %s: %s", verdict, number, robot_id, exc)
                    outcome.reason = verdict
                    if spoken:
                        outcome.text = spoken[0]
                        break
                    continue
                checked = self.best(trigger, completion.text, history, complete=completion.finish_reason != "length",
                                    at_least=len(spoken) or 1)
                if not checked.ok and spoken:
                    checked = Verdict("ok", text=spoken[0])
                outcome.attempts.append(m.Attempt(number=number, temperature=temperature, raw=completion.text, verdict=checked.verdict,
                                                  detail=checked.detail, first_token_sec=completion.first_token_sec,
                                                  elapsed_sec=completion.elapsed_sec))
                if checked.ok:
                    outcome.text = checked.text
                    break
                outcome.reason = checked.verdict
                log.debug("attempt %d for %s refused (%s: %s): %r", number, robot_id, checked.verdict, checked.detail, completion.text)
        return outcome

    def remember(self, robot_id: str, text: str) -> None:
        """Count a prepared reply as said, so the next reply does not repeat it."""
        self._history[robot_id].append(text)

    def partial(self, trigger: m.Trigger, robot_id: str, mode: m.Mode, text: str, received: float) -> m.LLMResponse:
        """The partial response that carries the first sentence ahead of the rest."""
        now = time.time()
        backend = self.backend_for(trigger.type)
        return m.LLMResponse(
            id=f"r-{uuid.uuid4().hex[:12]}", trigger_id=trigger.id, robot_id=robot_id, trigger_type=trigger.type, mode=mode,
            text=text, fallback_used=False, backend_id=backend.backend_id, model=backend.model,
            received_at=received, total_sec=now - received, backend_sec=0.0, t=now, strategy=self.strategy, partial=True,
        )
