"""The gateway's scheduler: every robot's work in, one task per piece of work, answers out.

Four kinds of work come from the bus, and all go through :meth:`Gateway._spawn`,
so the per-robot limit (``per_robot``: a newer piece of work cancels that
robot's oldest) covers them all:

- a fired trigger (``heedful/*/engagement/trigger``) -> ``LLMResponse`` on
  ``heedful/<robot>/gateway/response``, preceded by a partial one with the first
  sentence when the reply has more than one;
- a child's question (``heedful/*/quiz/ask``) -> ``QuestionReply`` on
  ``heedful/<robot>/gateway/reply``;
- a pending trigger (``heedful/*/engagement/pending``) -> a reply prepared
  ahead, ``PreparedReply`` on ``heedful/<robot>/gateway/prepared``;
- a ``get`` on ``heedful/<robot>/gateway/request`` (evaluation) -> the reply.

At the model, the backend's :class:`~.slots.Slots` order them: fired trigger,
question, prepared reply, keep-warm. With several gateways on one router,
each robot's work is done by the gateway that owns it (``ownership.py``).
"""

from __future__ import annotations

import asyncio
import collections
import logging
import threading
import time
import uuid
from collections.abc import Callable, Coroutine
from typing import Any, TypeVar

import msgspec
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Publisher, Received

from . import attempts
from .keepwarm import PromptCacheKeeper
from .ownership import Classroom
from .prepared import Prepared
from .responder import Responder
from .tutor import Tutor

log = logging.getLogger(__name__)
M = TypeVar("M", bound=m.Message)


class Gateway:
    """Schedules one task per piece of work on an asyncio loop, within each robot's limit."""

    def __init__(self, bus: Bus, responder: Responder, loop: asyncio.AbstractEventLoop, *, keep_warm: str = "",
                 tutor: Tutor | None = None, classroom: Classroom | None = None) -> None:
        self.bus = bus
        self.responder = responder
        self.tutor = tutor or Tutor(responder.config, responder.backend, strategy=None)
        self.loop = loop
        #: The other gateways on the router, if any share the classroom: who owns which robot.
        self.classroom = classroom
        #: Robots whose work this gateway took, and when last (for its status).
        self.served: dict[str, float] = {}
        #: One publisher per key (topic and robot), made when first needed.
        self._publishers: dict[str, Publisher[Any]] = {}
        self._tasks: set[asyncio.Task[None]] = set()
        #: Each robot's tasks, oldest first: at most ``per_robot``, the newest win.
        self._by_robot: dict[str, collections.deque[asyncio.Task[None]]] = {}
        self._encoder = msgspec.msgpack.Encoder()
        self.prepared = Prepared(responder, on_ready=self._prepared_ready)
        self.keeper = PromptCacheKeeper(responder, keep_warm, idle=self.idle, count=bus.count)

    # what is under way --------------------------------------------------------

    def idle(self) -> bool:
        """No task, no preparation, nothing at any backend's slots."""
        backends = {id(b): b for b in (self.responder.backend, *self.responder.routes.values(), self.tutor.backend)}
        return not self._tasks and not self.prepared.busy() and all(b.slots.idle() for b in backends.values())

    def _spawn(self, robot_id: str, work: Coroutine[Any, Any, None]) -> asyncio.Task[None]:
        """Run ``work`` for ``robot_id``, cancelling that robot's oldest task beyond its limit."""
        mine = self._by_robot.setdefault(robot_id, collections.deque())
        while len(mine) >= self.responder.config.per_robot:
            mine.popleft().cancel()
            self.bus.count("superseded")
        task = self.loop.create_task(work)
        mine.append(task)
        self._tasks.add(task)
        task.add_done_callback(lambda done: self._done(robot_id, done))
        return task

    def _done(self, robot_id: str, task: asyncio.Task[None]) -> None:
        self._tasks.discard(task)
        mine = self._by_robot.get(robot_id)
        if mine is not None:
            if task in mine:
                mine.remove(task)
            if not mine:
                del self._by_robot[robot_id]
        if not self._tasks:
            self.prepared.resume()
        self.keeper.when_idle()

    def publisher(self, topic: topics.Topic[M], robot_id: str) -> Publisher[M]:
        """The one publisher of ``topic`` for ``robot_id``."""
        publisher = self._publishers.get(topic.key(robot_id))
        if publisher is None:
            publisher = self._publishers[topic.key(robot_id)] = self.bus.publisher(topic, robot_id)
        return publisher

    def owns(self, robot_id: str) -> bool:
        """Whether this gateway answers ``robot_id`` (always, when it is the only one)."""
        return self.classroom is None or self.classroom.owns(robot_id)

    def _take(self, robot_id: str, work_id: str, received: float, start: Callable[[Any], None]) -> bool:
        """Whether to do this work now; work of a robot another gateway owns is watched instead."""
        if self.owns(robot_id):
            self.served[robot_id] = time.time()
            return True
        if self.classroom is not None:
            self.classroom.watch(work_id, robot_id, received + self.responder.config.deadline_sec, start)
        return False

    def on_answered(self, item: Received[Any]) -> None:
        """Zenoh callback: any gateway's response or reply; work answered needs no taking over.

        A partial response (a first sentence) does not answer its trigger: the
        whole follows, and if its gateway dies first, the new owner finishes it.
        """
        if self.classroom is None:
            return
        if isinstance(item.msg, m.LLMResponse) and item.msg.partial:
            self.loop.call_soon_threadsafe(self.classroom.began, item.msg.trigger_id, item.msg)
            return
        done = item.msg.trigger_id if isinstance(item.msg, m.LLMResponse) else item.msg.request_id
        self.loop.call_soon_threadsafe(self.classroom.answered, done)

    def _mismatch(self, item: Received[Any], says: str) -> bool:
        # A robot may only ask for itself: the key (which access control guards) is the truth, not the payload.
        if says == item.robot_id:
            return False
        self.bus.report_error("robot_mismatch", f"{type(item.msg).__name__} says {says}, key says {item.robot_id}", key=item.key)
        return True

    # triggers -------------------------------------------------------------------

    def on_trigger(self, item: Received[m.Trigger]) -> None:
        """Zenoh callback: hand the trigger to the loop, nothing more."""
        self.loop.call_soon_threadsafe(self.start_trigger, item)

    def start_trigger(self, item: Received[m.Trigger]) -> None:
        """Answer a fired trigger, if this gateway owns its robot. Runs on the loop."""
        if self._mismatch(item, item.msg.robot_id):
            return

        def start(said: m.LLMResponse | None = None) -> None:
            if said is None:
                self._spawn(item.robot_id, self._answer(item))
            else:
                self._finish_said(said)

        if self._take(item.robot_id, item.msg.id, item.at, start):
            start()

    def _finish_said(self, said: m.LLMResponse) -> None:
        """A gone gateway's reply whose first sentence the robot is saying: that sentence is the whole reply."""
        now = time.time()
        response = msgspec.structs.replace(said, id=f"r-{uuid.uuid4().hex[:12]}", partial=False, t=now,
                                           total_sec=max(0.0, now - said.received_at))
        self.publisher(topics.RESPONSE, said.robot_id).put(response)
        self.bus.count("responses")
        self.bus.count("validated")
        self.bus.count("finished_for_others")

    async def _answer(self, item: Received[m.Trigger]) -> None:
        with self.bus.handling(item.key):
            trigger, robot_id = item.msg, item.robot_id
            # A preparation under way is further along than a fresh start would be: wait for it, within the deadline
            # (counted from the trigger's arrival, less the time its check against the fired snapshot takes).
            wait = max(0.0, attempts.deadline_from(item.at, self.responder.config.deadline_for(trigger.type)) - time.monotonic() - 0.3)
            taken = await self.prepared.take(trigger, robot_id, wait=wait, received=item.at)
            response = taken.reply
            if response is None:
                self.prepared.make_way(trigger.type)
                publish = self.publisher(topics.RESPONSE, robot_id).put
                mode = self.responder.mode_for(robot_id)

                def first_sentence(text: str) -> None:
                    publish(self.responder.partial(trigger, robot_id, mode, text, item.at))
                    self.bus.count("first_sentences")

                response = await self.responder.respond(trigger, robot_id, mode=mode, received_at=item.at, on_sentence=first_sentence)
                # Its wait for the reply being made ahead is on the record apart (that reply's making, not this one's).
                response = msgspec.structs.replace(response, prepared_wait_sec=taken.waited_sec)
            self.publisher(topics.RESPONSE, robot_id).put(response)
            if trigger.type != self.keeper.kind:
                self.keeper.served_other(robot_id, trigger)  # this task is under way: warmed when it is done
            self.bus.count("responses")
            self.bus.count("fallbacks" if response.fallback_used else "validated")
            if response.prepared:
                self.bus.count("prepared")

    # replies prepared ahead -------------------------------------------------------

    def on_pending(self, item: Received[m.PendingTrigger]) -> None:
        """Zenoh callback: a timed trigger is coming (or no longer is)."""
        self.loop.call_soon_threadsafe(self.start_pending, item)

    def start_pending(self, item: Received[m.PendingTrigger]) -> None:
        """Prepare (or drop) the reply for a pending trigger of an owned robot. Runs on the loop."""
        if self._mismatch(item, item.msg.robot_id) or not self.owns(item.robot_id):
            return
        self.prepared.announce(item.msg, item.robot_id)

    def _prepared_ready(self, robot_id: str, reply: m.PreparedReply) -> None:
        """A reply made ahead: tell the robot, whose speech-out may make its sound ahead too."""
        self.publisher(topics.PREPARED, robot_id).put(reply)
        self.bus.count("prepared_ahead")
        self.keeper.served_other(robot_id)

    # the child's questions ----------------------------------------------------------

    def on_question(self, item: Received[m.QuestionRequest]) -> None:
        """Zenoh callback: hand the question to the loop, nothing more."""
        self.loop.call_soon_threadsafe(self.start_question, item)

    def start_question(self, item: Received[m.QuestionRequest]) -> None:
        """Answer a child's question within the robot's limit. Runs on the loop.

        A question superseded by newer work of its robot is still answered, at
        once, with the bank's hint: the child asked, the robot says something.
        """
        if self._mismatch(item, item.msg.robot_id):
            return

        def finished(task: asyncio.Task[None]) -> None:
            if task.cancelled():
                self._reply(item, self.tutor.answer(item.msg, item.at))

        def start(_said: object = None) -> None:  # a reply to a question is never streamed in parts
            self._spawn(item.robot_id, self._answer_question(item)).add_done_callback(finished)

        if self._take(item.robot_id, item.msg.id, item.at, start):
            start()

    async def _answer_question(self, item: Received[m.QuestionRequest]) -> None:
        with self.bus.handling(item.key):
            self.prepared.make_way(backend=self.tutor.backend)  # the child asked: a reply made in case waits
            self._reply(item, await self.tutor.reply(item.msg, received_at=item.at))

    def _reply(self, item: Received[m.QuestionRequest], reply: m.QuestionReply) -> None:
        self.publisher(topics.QUESTION_REPLY, item.robot_id).put(reply)
        self.bus.count("question_replies")
        self.keeper.served_other(item.robot_id)

    # requests by query (evaluation) ------------------------------------------------------

    def on_query(self, query: zenoh.Query) -> None:
        """Zenoh callback for the request queryable: decode, then answer on the loop."""
        try:
            request = topics.RESPONSE_REQUEST.decoder.decode(query.payload.to_bytes() if query.payload else b"")
        except (msgspec.ValidationError, msgspec.DecodeError) as exc:
            self.bus.reject(str(query.key_expr), str(exc))
            query.reply_err(str(exc).encode())
            query.drop()
            return
        parts = topics.parse_key(str(query.key_expr))
        key_robot = parts.robot_id if parts else ""
        if request.robot_id != key_robot or request.trigger.robot_id != key_robot:
            # The key (which access control guards) is the truth: a query answers for its own robot only.
            problem = f"request for {request.robot_id} (trigger of {request.trigger.robot_id}) on {key_robot or 'no robot'}'s key"
            self.bus.report_error("robot_mismatch", problem, key=str(query.key_expr))
            query.reply_err(problem.encode())
            query.drop()
            return
        received = time.time()
        self.loop.call_soon_threadsafe(self._start_query, query, request, received)

    def _start_query(self, query: zenoh.Query, request: m.ResponseRequest, received: float) -> None:
        async def answer() -> None:
            with self.bus.handling(str(query.key_expr)):
                response = await self.responder.respond(request.trigger, request.robot_id, mode=request.mode, received_at=received)
                query.reply(topics.RESPONSE_REQUEST.key(request.robot_id), self._encoder.encode(response))

        def finished(task: asyncio.Task[None]) -> None:
            # Also when cancelled before it ran: every query is answered and dropped.
            if task.cancelled():
                query.reply_err(b"superseded by a newer request of the same robot")
            query.drop()

        self._spawn(request.robot_id, answer()).add_done_callback(finished)

    # the end ------------------------------------------------------------------------------

    async def drain(self, stop: threading.Event) -> None:
        """Run until ``stop``, then let answers under way finish."""
        while not stop.is_set():
            await asyncio.sleep(0.05)
        await self.finish()

    def recent_robots(self, within: float = 60.0) -> list[str]:
        """The robots this gateway did work for in the last ``within`` seconds."""
        now = time.time()
        return [robot for robot, at in self.served.items() if now - at <= within]

    async def finish(self) -> None:
        """Let the work under way end (each within its deadline)."""
        if self._tasks:
            await asyncio.wait(self._tasks, timeout=self.responder.config.deadline_sec + 1)
