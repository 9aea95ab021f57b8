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
from collections.abc import Callable

from heedful.shared import messages as m
from heedful.shared.errors import LLMError
from heedful.shared.fallbacks import Fallbacks
from heedful.shared.validation import validate
from heedful.shared.voice import Voice, near_copy, resolve

from . import attempts, gate, prompt
from .attempts import Judged, Outcome
from .backend import Backend
from .checks import THREADS
from .config import GatewayConfig, Strategy
from .slots import URGENT, Kind, Shed

log = logging.getLogger(__name__)

_SENTENCE = re.compile(r"(?<=[.!?])\s+")


def sentences(text: str) -> list[str]:
    """Whole sentences, in order; text after the last full stop counts as one."""
    return [s for s in (p.strip() for p in _SENTENCE.split(text.strip())) if s]


#: Checks of an output made while it streams, at most (one per sentence end; a reply is a few sentences).
AHEAD_CHECKS = 4
_ENDS_SENTENCE = re.compile(r"[.!?]$")  # as ``best`` reads a sentence end


class _Ahead:
    """The output so far, checked whole each time it ends a sentence while the model writes on (issue 30).

    The reply usually ends there, so its check is done or under way when the stream closes, instead of
    starting after it (the meaning checker's ~12 ms was most of the gateway's overhead). An output that
    ends a sentence reads the same finished or cut off (``best`` drops only an unfinished last sentence),
    so a check made while it streamed stands for it. One reply's attempts, one after the other.
    """

    def __init__(self, best: Callable[[str], Judged], keep: list[asyncio.Future[Judged]], urgent: bool,
                 wanted: asyncio.Event | None) -> None:
        self._best = best
        #: Whether a child is waiting for this reply, or (``wanted`` set) will be once its trigger fires: its checks then
        #: run on the urgent threads (``checks``), a check still waiting for the background thread included.
        self._urgent = urgent
        self._wanted = wanted
        #: Checks not to cancel when the others are dropped (a first sentence's, which says it when it passes).
        self._keep = keep
        self._made: dict[str, asyncio.Future[Judged]] = {}
        self._streamed = 0  # the length of the output so far: shorter, and a new attempt has begun

    def judge(self, text: str) -> asyncio.Future[Judged]:
        """The check of ``text`` (whole sentences), made now unless it is under way."""
        if text not in self._made:
            self._made[text] = asyncio.ensure_future(THREADS.run(self._urgent, self._best, text, wanted=self._wanted))
            self._made[text].add_done_callback(_retrieved)
        return self._made[text]

    def has_room(self, text: str) -> bool:
        """Whether ``text`` is checked already or may be (at most ``AHEAD_CHECKS`` an attempt)."""
        return text in self._made or len(self._made) < AHEAD_CHECKS

    def saw(self, so_far: str) -> None:
        """The output streamed so far: checked if it ends a sentence."""
        if len(so_far) < self._streamed:
            self.drop()  # the last attempt failed without a check (a model error): this is the next one
        self._streamed = len(so_far)
        text = so_far.strip()
        if _ENDS_SENTENCE.search(text) and self.has_room(text):
            self.judge(text)

    def take(self, raw: str) -> asyncio.Future[Judged] | None:
        """The check made of the whole output ``raw`` while it streamed, if any; the attempt's others are dropped."""
        made = self._made.get(raw.strip())
        self.drop(keep=made)
        self._streamed = 0
        return made

    def drop(self, keep: asyncio.Future[Judged] | None = None) -> None:
        """Forget the checks made so far; one not begun yet never runs (its thread is free for another robot's)."""
        for made in self._made.values():
            if made is not keep and made not in self._keep:
                made.cancel()
        self._made.clear()


def _retrieved(done: asyncio.Future[Judged]) -> None:
    """A check made ahead and never used: its error, if any, is logged here, not lost."""
    if not done.cancelled() and (error := done.exception()) is not None:
        log.warning("a check made while the output streamed failed: %r", error)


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


class SaidThisSession:
    """Every reply said to each robot in each of its sessions (its quiz's session id), and every sentence of
    them, so none is said twice in a session.

    A robot's sessions are kept apart: a reply made ahead in the session before (a preparation resumed after
    a restart, say) reads and adds to that session's record, never empties the one going on now."""

    #: Sessions kept per robot: the one going on, and those before it whose work may still be in flight.
    SESSIONS = 3

    def __init__(self, robots: int = 1000, per_robot: int = 500) -> None:
        #: Per (robot, session): the replies said (normalised) and their sentences (normalised), least recent first.
        self._records: collections.OrderedDict[tuple[str, str], tuple[set[str], set[str]]] = collections.OrderedDict()
        #: Per robot: the session whose id was seen first most recently, for work that names none.
        self._current: collections.OrderedDict[str, str] = collections.OrderedDict()
        self.robots = robots
        self.per_robot = per_robot

    def _of(self, robot_id: str, quiz: m.QuizContext | None) -> tuple[set[str], set[str]]:
        session = quiz.session_id if quiz is not None else ""
        if not session:
            session = self._current.get(robot_id, "")
        key = (robot_id, session)
        known = self._records.get(key)
        if known is None:
            known = self._records[key] = (set(), set())
            if session:
                self._current[robot_id] = session  # a session not seen before is the one going on now
                self._current.move_to_end(robot_id)
            while len(self._records) > self.robots * self.SESSIONS:  # the least recently used are forgotten
                self._records.popitem(last=False)
            while len(self._current) > self.robots:
                self._current.popitem(last=False)
        self._records.move_to_end(key)
        return known

    def said(self, robot_id: str, quiz: m.QuizContext | None, text: str) -> bool:
        """Whether ``text`` was said to this robot in this session, alone or as part of a longer reply:
        the first sentence of a reply said before is no new reply (with the whole refused as said,
        its first sentence alone passed, and a child heard the same start again and again)."""
        said, _ = self._of(robot_id, quiz)
        words = _norm(text)
        return words in said or any(f" {words} " in f" {before} " for before in said)

    def repeats_a_sentence(self, robot_id: str, quiz: m.QuizContext | None, text: str) -> bool:
        """Whether a whole sentence of ``text`` (of three words or more, other than the question itself) is one
        said to this robot in this session, in any reply: a new reply that ends as an earlier one did ("… Go
        ahead, I am listening.") is said only when no other fitting candidate is at hand (issue 26)."""
        _, sentences_said = self._of(robot_id, quiz)
        question = _norm(quiz.question) if quiz is not None else ""
        return any(len(words.split()) >= 3 and words != question and words in sentences_said
                   for words in map(_norm, sentences(text)))

    def add(self, robot_id: str, quiz: m.QuizContext | None, text: str) -> None:
        """Note ``text`` as said."""
        said, sentences_said = self._of(robot_id, quiz)
        if len(said) < self.per_robot:
            said.add(_norm(text))
            sentences_said.update(_norm(sentence) for sentence in sentences(text))


def _norm(text: str) -> str:
    return " ".join(re.findall(r"[a-z0-9']+", text.lower().replace("\u2019", "'")))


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
        self._strategy = strategy
        self._history = History(config.history)
        self._said = SaidThisSession()
        self._examples = self.voice.example_replies()
        #: Model servers being had to read a trigger type's own prompt again (:meth:`_read_again`).
        self._reading: set[asyncio.Task[None]] = set()
        gate.prepare()  # the checker's embedding model and head load with the gateway, not on its first reply

    @property
    def strategy(self) -> Strategy:
        """How prompts are written for this backend: configured, else by the model it serves."""
        return self._strategy or self.config.strategy_for(embedded=not self.config.endpoint, model=self.backend.model)

    def backend_for(self, kind: str) -> Backend:
        """The backend that answers triggers of type ``kind``."""
        return self.routes.get(kind, self.backend)

    def mode_for(self, robot_id: str) -> m.Mode:
        """The prompt mode for a robot: its own setting, else the default."""
        return self.config.modes.get(robot_id, self.config.mode)

    def prompt_for(self, trigger: m.Trigger, mode: m.Mode, history: list[str] | None = None, variant: int = 0) -> prompt.Prompt:
        """The prompt for a trigger. A stable example order per trigger type keeps
        the prompt's long prefix the same, so the model server reuses it; ``variant`` ends it with other examples
        (``fewshot.examples``: the candidates of a reply made ahead after the first)."""
        return prompt.make(self.strategy, trigger, mode, history or [], self.config, self.voice, random.Random(f"{trigger.type}{mode}"),
                           variant)

    def check(self, trigger: m.Trigger, text: str, history: list[str], robot_id: str = "") -> Judged:
        """The validator, then the checker (``gate.check``: answer by arithmetic, form, meaning), then no
        repeat: of a recent reply, or of anything said to this robot this session (issue 26)."""
        checked = validate(text, trigger.observation, trigger.quiz)
        if checked.ok:
            checked = gate.check(trigger.type, checked.text, quiz=trigger.quiz, observation=trigger.observation)
        scores = dict(checked.scores or {})
        if not checked.ok:
            return Judged(checked.verdict, checked.detail, "", scores)
        if checked.text in history or (robot_id and self._said.said(robot_id, trigger.quiz, checked.text)):
            return Judged("repeated", "said already this session", "", scores)
        # Of several passing candidates, the one that fits best; of those that fit about as well, one that is no
        # near-copy of an example (``attempts.FRESH_MARGIN``, issue 26: the report's own rule, over every example)
        # and says no sentence said to this robot already (best of several only: a fired reply takes the first that passes).
        repeats = bool(robot_id) and self._said.repeats_a_sentence(robot_id, trigger.quiz, checked.text)
        return Judged("ok", "", checked.text, scores, gate.rank(checked), copy=near_copy(checked.text, self._examples), repeats=repeats)

    def best(self, trigger: m.Trigger, raw: str, history: list[str], *, complete: bool, at_least: int = 1, robot_id: str = "",
             known: dict[str, Judged] | None = None) -> Judged:
        """The longest run of whole sentences from the start that passes every check.

        ``complete`` is False when the output was cut off, so its last
        sentence is unfinished; ``at_least`` keeps sentences already spoken.
        ``known``: checks made already for this reply (its robot's record and history unchanged since), kept
        there by text: a run of sentences checked while the output streamed is not checked again.
        """
        parts = sentences(raw)
        if not complete and parts and not re.search(r"[.!?]$", parts[-1]):
            parts = parts[:-1]
        first: Judged | None = None
        for count in range(len(parts), at_least - 1, -1):
            text = " ".join(parts[:count])
            checked = known.get(text) if known is not None else None
            if checked is None:
                checked = self.check(trigger, text, history, robot_id)
                if known is not None:
                    known[text] = checked
            if checked.ok:
                return checked
            first = first or checked
        if first is not None:
            return first
        return Judged("truncated", f"cut off at {self.config.max_tokens} tokens") if raw.strip() else Judged("empty")

    async def respond(self, trigger: m.Trigger, robot_id: str, *, mode: m.Mode | None = None, received_at: float | None = None,
                      on_sentence: Callable[[str], None] | None = None, record: bool = True,
                      deadline_sec: float | None = None, kind: Kind = "trigger", ready_by_sec: float | None = None,
                      wanted: asyncio.Event | None = None) -> m.LLMResponse:
        """The response to ``trigger``; always returns, within the deadline, with speakable text.

        ``record`` False leaves the robot's history alone (a reply prepared
        ahead that may never be said); ``deadline_sec`` replaces the
        configured deadline (a preparation has until its trigger fires, and then some);
        ``ready_by_sec`` (from ``received_at``) is when it is wanted: more candidates are
        looked for only while they would be done by then, and not once ``wanted`` is set (its trigger fired).
        """
        received = received_at or time.time()
        deadline = attempts.deadline_from(received, deadline_sec or self.config.deadline_for(trigger.type))
        ready_by = attempts.deadline_from(received, ready_by_sec) if ready_by_sec is not None else None
        mode = mode or self.mode_for(robot_id)
        history = list(self._history[robot_id])
        made = self.prompt_for(trigger, mode, history)
        # A reply made ahead asks for its candidates after the first with other examples at the prompt's end: one
        # prompt gave the same near-copy again and again (issue 26).
        varies = kind == "prepared" and self.strategy == "fewshot_completion" and mode == "grounded" and not self.config.shared_examples
        vary = (lambda number: self.prompt_for(trigger, mode, history, variant=number - 1)) if varies else None
        outcome = await self._attempt(trigger, robot_id, made, history, deadline, on_sentence, kind, ready_by, wanted, vary)
        if vary is not None and any(a.number > 1 for a in outcome.attempts):
            self._read_again(trigger, made, robot_id)
        fallback = not outcome.text
        text = self.fallbacks.next(robot_id, trigger.type) if fallback else outcome.text
        reason = (outcome.reason or "no_attempts") if fallback else ""
        if record:
            self.remember(robot_id, text, trigger.quiz)
        done = time.time()
        backend = self.backend_for(trigger.type)
        response = m.LLMResponse(
            id=f"r-{uuid.uuid4().hex[:12]}", trigger_id=trigger.id, robot_id=robot_id, trigger_type=trigger.type, mode=mode,
            text=text, fallback_used=fallback, fallback_reason=reason, attempts=outcome.attempts,
            prompt=made.record, backend_id=backend.backend_id, model=backend.model, received_at=received,
            total_sec=done - received, backend_sec=outcome.backend_sec, t=done, queued_sec=outcome.queued_sec,
            strategy=made.strategy,
        )
        log.info("%s %s for %s in %.2f s%s", mode, trigger.type, robot_id, response.total_sec, f" (fallback: {reason})" if fallback else "")
        log.debug("response to %s: %s", trigger.id, text)  # the robot's words stay out of the journal at INFO
        return response

    async def _attempt(self, trigger: m.Trigger, robot_id: str, made: prompt.Prompt, history: list[str], deadline: float,
                       on_sentence: Callable[[str], None] | None, kind: Kind, ready_by: float | None = None,
                       wanted: asyncio.Event | None = None, vary: Callable[[int], prompt.Prompt] | None = None) -> Outcome:
        """The one attempt loop (``attempts.ask``) with this module's check and streamed first sentence.

        A first sentence that passes on its own is handed to ``on_sentence``
        while the rest is still being written; if the whole reply then fails,
        that first sentence is the reply.
        """
        spoken: list[str] = []  # the sentences handed to on_sentence already
        generation = [0]  # which attempt is streaming: a first sentence is said only from the current one
        first: list[asyncio.Future[Judged]] = []
        finished = [False]
        known: dict[str, Judged] = {}  # every check of this reply's outputs, by text: none is made twice
        ahead = _Ahead(lambda text: self.best(trigger, text, history, complete=True, at_least=1, robot_id=robot_id, known=known),
                       first, kind in URGENT, wanted)

        def stream(so_far: str) -> None:
            ahead.saw(so_far)
            if spoken or on_sentence is None or len(first) > generation[0]:
                return
            parts = sentences(so_far)
            if len(parts) < 2:
                return  # the first sentence is complete only once the next one starts
            mine = generation[0]
            # One sentence: the whole check of it (``best``) is its own check, most often made already.
            checking = ahead.judge(parts[0])
            first.append(checking)

            def said(done: asyncio.Future[Judged]) -> None:
                if done.cancelled() or done.exception() is not None or spoken or finished[0] or generation[0] != mine:
                    return
                if done.result().ok:
                    spoken.append(done.result().text)
                    on_sentence(done.result().text)  # type: ignore[misc]

            checking.add_done_callback(said)

        async def check(raw: str, complete: bool) -> Judged:
            made = ahead.take(raw)  # ``spoken`` holds one sentence at most: ``at_least`` is 1 either way
            judged = await made if made is not None else await THREADS.run(
                kind in URGENT, self.best, trigger, raw, history, complete=complete, at_least=len(spoken) or 1, robot_id=robot_id,
                known=known, wanted=wanted)
            generation[0] += 1
            while len(first) < generation[0]:
                first.append(asyncio.get_running_loop().create_future())  # no first sentence was checked in that attempt
            return judged

        fired = kind == "trigger"
        try:
            return await attempts.ask(self.backend_for(trigger.type), made, check, kind=kind, robot_id=robot_id, deadline=deadline,
                                      temperatures=self.config.reply_temperatures, max_tokens=self.config.max_tokens,
                                      on_text=stream, salvage=lambda: spoken[0] if spoken else "", affinity=trigger.type,
                                      candidates=self.config.fired_candidates if fired else self.config.candidates, more_until=ready_by,
                                      wanted=wanted, vary=vary)
        finally:
            finished[0] = True

    def _read_again(self, trigger: m.Trigger, made: prompt.Prompt, robot_id: str) -> None:
        """Have the server that made a reply ahead on a prompt's variants read the prompt itself again, once idle: it
        holds the last prompt it read, and the next reply of the type (a fired one, a child waiting) would first read the
        variant's end again (0.5-0.8 s in a loaded demo). As a keep-warm request: never waits for the model."""
        backend = self.backend_for(trigger.type)

        async def read() -> None:
            try:
                async with backend.slots.hold("keep_warm", robot_id, time.monotonic() + 10.0):
                    await backend.complete(made.messages, temperature=0.0, max_tokens=1, timeout=10.0, text=made.text,
                                           affinity=trigger.type, kind="keep_warm")
            except (Shed, LLMError) as exc:
                log.debug("reading the %s prompt again failed: %s", trigger.type, exc)

        task = asyncio.get_running_loop().create_task(read())
        self._reading.add(task)
        task.add_done_callback(self._reading.discard)

    def remember(self, robot_id: str, text: str, quiz: m.QuizContext | None = None) -> None:
        """Count a reply as said, so the next replies do not repeat it."""
        self._history[robot_id].append(text)
        self._said.add(robot_id, quiz, text)

    def partial(self, trigger: m.Trigger, robot_id: str, mode: m.Mode, text: str, received: float) -> m.LLMResponse:
        """The partial response that carries the first sentence ahead of the rest."""
        now = time.time()
        backend = self.backend_for(trigger.type)
        return m.LLMResponse(
            id=f"r-{uuid.uuid4().hex[:12]}", trigger_id=trigger.id, robot_id=robot_id, trigger_type=trigger.type, mode=mode,
            text=text, fallback_used=False, backend_id=backend.backend_id, model=backend.model,
            received_at=received, total_sec=now - received, backend_sec=0.0, t=now, strategy=self.strategy, partial=True,
        )
