"""``heedful gateway``: answers every robot's triggers with a validated response.

It subscribes to ``heedful/*/engagement/trigger`` and publishes exactly one
final ``LLMResponse`` per trigger on ``heedful/<that robot>/gateway/response``,
preceded by a partial one with the first sentence when the model's reply has
more than one. It also subscribes to ``heedful/*/engagement/pending`` and
prepares replies for timed triggers before they fire, publishing each on
``heedful/<robot>/gateway/prepared`` once made.
``heedful/*/quiz/ask`` (the child's own questions) is answered with one
``QuestionReply`` on ``heedful/<that robot>/gateway/reply`` (``tutor.py``).
``heedful/*/gateway/request`` is a queryable: a ``get`` carrying a
``ResponseRequest`` is answered with the ``LLMResponse`` (evaluation uses it).
With no endpoint configured it starts the embedded llama.cpp server.
"""

from __future__ import annotations

import argparse
import asyncio
import collections
import logging
import os
import threading
import time
from typing import Any, Coroutine, Sequence, TypeVar

import msgspec
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Publisher, Received
from heedful.shared.errors import ConfigError, LLMError
from heedful.shared.config import override
from heedful.shared.service import Service, main as run_service

from .backend import Backend
from .config import GatewayConfig
from .embedded import EmbeddedServer
from .prepared import Prepared
from .responder import Responder
from .tutor import Tutor, TutorDesk

log = logging.getLogger(__name__)
M = TypeVar("M", bound=m.Message)


class Gateway:
    """Schedules one response task per trigger on an asyncio loop."""

    def __init__(self, bus: Bus, responder: Responder, loop: asyncio.AbstractEventLoop, *, keep_warm: str = "") -> None:
        self.bus = bus
        self.responder = responder
        self.loop = loop
        #: One publisher per key (topic and robot), made when first needed.
        self._publishers: dict[str, Publisher[Any]] = {}
        self._tasks: set[asyncio.Task[None]] = set()
        #: Each robot's tasks, oldest first: at most ``per_robot``, the newest win.
        self._by_robot: dict[str, collections.deque[asyncio.Task[None]]] = {}
        self._encoder = msgspec.msgpack.Encoder()
        self.prepared = Prepared(responder, on_ready=self._prepared_ready)
        #: The trigger type whose prompt the model server is made to hold between replies (embedded server only).
        self.keep_warm = keep_warm
        self._warming: asyncio.Task[None] | None = None
        #: The last trigger of another type answered: the server now holds its prompt, not the kept one.
        self._last_other: tuple[str, m.Trigger | None] | None = None

    def on_pending(self, item: Received[m.PendingTrigger]) -> None:
        """Zenoh callback: a timed trigger is coming (or no longer is)."""
        if item.msg.robot_id != item.robot_id:
            self.bus.report_error("robot_mismatch", f"pending trigger says {item.msg.robot_id}, key says {item.robot_id}", key=item.key)
            return
        self.loop.call_soon_threadsafe(self.prepared.announce, item.msg, item.robot_id)

    def _prepared_ready(self, robot_id: str, reply: m.PreparedReply) -> None:
        """A reply made ahead: tell the robot, whose speech-out may make its sound ahead too."""
        self._publisher(topics.PREPARED, robot_id).put(reply)
        self.bus.count("prepared_ahead")
        self.served_other(robot_id)

    def served_other(self, robot_id: str, like: m.Trigger | None = None) -> None:
        """The model server read another prompt than the kept one (a reply of
        another type, a child's question): warm it again now if idle, else when
        the last task under way is done."""
        self._last_other = (robot_id, like)
        self._warm_again(robot_id, like)

    def _warm_again(self, robot_id: str, like: m.Trigger | None) -> None:
        """When nothing else is under way, have the model server read the ``keep_warm`` type's prompt again.

        llama.cpp reuses the beginning it shares with the last prompt it read;
        after a reply of another type that is only the first line. Reading the
        kept type's prompt while idle means its next trigger starts at once.
        A trigger arriving meanwhile waits at most for this one short request.
        """
        if not self.keep_warm or (self._warming is not None and not self._warming.done()) or self._tasks or self.prepared.busy():
            return
        self._last_other = None
        now = time.time()
        observation = like.observation if like is not None else _seen(now)
        quiz = like.quiz if like is not None else None
        trigger = m.Trigger(id="t-keep-warm", robot_id=robot_id, type=self.keep_warm, priority=m.PRIORITY[self.keep_warm],  # type: ignore[arg-type]
                            observation=observation, quiz=quiz, t=now)

        async def warm() -> None:
            made = self.responder.prompt_for(trigger, self.responder.mode_for(robot_id))
            try:
                await self.responder.backend_for(self.keep_warm).complete(made.messages, temperature=0.0, max_tokens=1, timeout=10.0,
                                                                          text=made.text)
                self.bus.count("kept_warm")
            except LLMError as exc:
                log.debug("keeping the %s prompt warm failed: %s", self.keep_warm, exc)

        self._warming = self.loop.create_task(warm())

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
        if self._last_other is not None and not self._tasks:
            self._warm_again(*self._last_other)
        mine = self._by_robot.get(robot_id)
        if mine is not None:
            if task in mine:
                mine.remove(task)
            if not mine:
                del self._by_robot[robot_id]

    def on_trigger(self, item: Received[m.Trigger]) -> None:
        """Zenoh callback: hand the trigger to the loop, nothing more."""
        self.loop.call_soon_threadsafe(self._start, item)

    def _start(self, item: Received[m.Trigger]) -> None:
        if item.msg.robot_id != item.robot_id:
            # A robot may only ask for itself: the key (which access control
            # guards) is the truth, not what the payload claims.
            self.bus.report_error("robot_mismatch", f"trigger says {item.msg.robot_id}, key says {item.robot_id}", key=item.key)
            return
        self._spawn(item.robot_id, self._answer(item))

    def _publisher(self, topic: topics.Topic[M], robot_id: str) -> Publisher[M]:
        publisher = self._publishers.get(topic.key(robot_id))
        if publisher is None:
            publisher = self._publishers[topic.key(robot_id)] = self.bus.publisher(topic, robot_id)
        return publisher

    async def _answer(self, item: Received[m.Trigger]) -> None:
        with self.bus.handling(item.key):
            trigger, robot_id = item.msg, item.robot_id
            # A preparation under way is further along than a fresh start would be: wait for it, within the deadline.
            response = await self.prepared.take(trigger, robot_id, wait=max(0.0, self.responder.config.deadline_sec - 0.3), received=item.at)
            if response is None:
                self.prepared.make_way(trigger.type)
                publish = self._publisher(topics.RESPONSE, robot_id).put
                mode = self.responder.mode_for(robot_id)

                def first_sentence(text: str) -> None:
                    publish(self.responder.partial(trigger, robot_id, mode, text, item.at))
                    self.bus.count("first_sentences")

                response = await self.responder.respond(trigger, robot_id, mode=mode, received_at=item.at, on_sentence=first_sentence)
            self._publisher(topics.RESPONSE, robot_id).put(response)
            if trigger.type != self.keep_warm:
                self.served_other(robot_id, trigger)  # this task is under way: warmed when it is done
            self.bus.count("responses")
            self.bus.count("fallbacks" if response.fallback_used else "validated")
            if response.prepared:
                self.bus.count("prepared")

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

    async def drain(self, stop: threading.Event) -> None:
        """Run until ``stop``, then let answers under way finish."""
        while not stop.is_set():
            await asyncio.sleep(0.05)
        if self._tasks:
            await asyncio.wait(self._tasks, timeout=self.responder.config.deadline_sec + 1)


def run(config: GatewayConfig, bus: Bus, stop: threading.Event) -> None:
    """Serve every robot's triggers until ``stop``."""
    server: EmbeddedServer | None = None
    own: dict[str, EmbeddedServer] = {}
    endpoint = config.endpoint
    if not endpoint:
        server = EmbeddedServer(port=config.embedded_port, threads=config.embedded_threads, model=config.embedded_model)
        endpoint = server.start()
        for kind in dict.fromkeys(config.own_server):
            own[kind] = EmbeddedServer(threads=config.embedded_threads, model=config.embedded_model)
            own[kind].start()
    api_key = ""
    if config.api_key_env:
        api_key = os.environ.get(config.api_key_env, "")
        if not api_key:
            raise ConfigError("gateway.api_key_env", f"${config.api_key_env} is not set")
    loop = asyncio.new_event_loop()
    backend = Backend(endpoint, model=config.model, api_key=api_key, backend_id=config.backend_id or ("llama.cpp-embedded" if server else ""), max_connections=config.max_concurrent or 64)
    routes = {kind: Backend(extra.endpoint, backend_id=f"llama.cpp-embedded-{kind}") for kind, extra in own.items()}
    try:
        loop.run_until_complete(backend.discover_model())
        for routed in routes.values():
            loop.run_until_complete(routed.discover_model())
        responder = Responder(config, backend, routes=routes)
        loop.run_until_complete(warm_up(responder, last=config.keep_warm if server else ""))
        if routes:
            log.info("own embedded servers for %s", ", ".join(routes))
        kept = config.keep_warm if server and config.keep_warm not in routes else ""
        gateway = Gateway(bus, responder, loop, keep_warm=kept)
        bus.subscribe(topics.TRIGGER, gateway.on_trigger, every_robot=True)
        bus.subscribe(topics.PENDING, gateway.on_pending, every_robot=True)
        # The child's own questions (issue 16): a second kind of request beside triggers.
        desk = TutorDesk(bus, Tutor(config, backend), loop, after=gateway.served_other)
        desk.listen()
        queryable = bus.session.declare_queryable(topics.RESPONSE_REQUEST.every_robot(), gateway.on_query)
        log.info("gateway serving every robot with %s (%s), %s mode by default", backend.backend_id, backend.model, config.mode)
        bus.ready()
        loop.run_until_complete(gateway.drain(stop))
        loop.run_until_complete(desk.drain(config.deadline_sec + 1))
        queryable.undeclare()
    finally:
        for closing in (backend, *routes.values()):
            loop.run_until_complete(closing.aclose())
        loop.close()
        for stopping in (server, *own.values()):
            if stopping is not None:
                stopping.stop()


def _seen(now: float) -> m.Observation:
    """An attentive child: the snapshot of warm-up requests."""
    return m.Observation(face_detected=True, gaze_on_robot=0.9, head_yaw_deg=0.0, head_pitch_deg=0.0, head_moving=False,
                         body_detected=True, hand_raised=False, no_movement_sec=1.0, window_start=now, window_end=now, frames=1)


async def warm_up(responder: Responder, timeout: float = 120.0, last: str = "") -> None:
    """One request per trigger type before serving: the first ones pay for
    paging in the weights and reading each few-shot prefix, not a child.
    ``last`` goes last, so the server holds its prompt when serving starts."""
    started = time.monotonic()
    now = time.time()
    seen = _seen(now)
    for kind in sorted(m.TRIGGER_TYPES, key=lambda k: k == last):
        trigger = m.Trigger(id="t-warm-up", robot_id="warm-up", type=kind, priority=m.PRIORITY[kind], observation=seen, t=now)  # type: ignore[arg-type]
        made = responder.prompt_for(trigger, responder.config.mode)
        try:
            await responder.backend_for(kind).complete(made.messages, temperature=responder.config.temperatures[0], max_tokens=8,
                                                       timeout=timeout, text=made.text)
        except LLMError as exc:
            log.warning("warm-up request failed (%s); the first trigger may be slow", exc)
            return
    log.info("warmed up the model in %.1f s", time.monotonic() - started)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--endpoint", help="OpenAI-compatible base URL (default: the embedded llama.cpp server)")
    parser.add_argument("--model", help="model name to request")
    parser.add_argument("--ungrounded", action="store_true", help="ungrounded prompts for every robot (experiments)")


def apply(config: GatewayConfig, args: argparse.Namespace) -> GatewayConfig:
    return override(config, endpoint=args.endpoint or None, model=args.model or None,
                    mode="ungrounded" if args.ungrounded else None)


SERVICE = Service(
    name="gateway",
    summary="Answer every robot's engagement triggers with validated, grounded LLM responses.",
    config_type=GatewayConfig,
    run=run,
    add_arguments=add_arguments,
    apply=apply,
    announces_ready=True,
)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful gateway``."""
    return run_service(SERVICE, argv)
