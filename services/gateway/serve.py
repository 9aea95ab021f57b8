"""The gateway process: model servers, backends, the scheduler and its subscriptions, in one ``run``.

Everything started here is stopped by one ``contextlib.ExitStack``: the
embedded servers, the event loop and the backends' connections, the Zenoh
declarations. A failure after the first start (a bad config value, a voice
file that does not load, a router that goes away) stops them all.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import os
import threading

from heedful.shared import topics
from heedful.shared.bus import Bus
from heedful.shared.checker import prepare as prepare_checker
from heedful.shared.errors import ConfigError, LLMUnavailable

from .backend import Backend
from .config import GatewayConfig
from .embedded import EmbeddedServer, may_lower_nice
from .health import Health
from .ownership import Classroom
from .responder import Responder
from .scheduler import Gateway
from .tutor import Tutor
from .warmup import warm_up

log = logging.getLogger(__name__)


def slots_for(config: GatewayConfig, embedded: EmbeddedServer | None) -> int:
    """How many requests the backend works on at once: configured, else the embedded server's slots, else 64 (a batching host)."""
    if config.max_concurrent:
        return config.max_concurrent
    return embedded.slots if embedded is not None else 64


def _start(servers: list[EmbeddedServer]) -> None:
    """Start the embedded servers side by side (each loads the model for 3-4 s: one after another, six took
    22 s); one that fails is retried by the health watch, not fatal."""
    launched = []
    for server in servers:
        try:
            server.launch()
            launched.append(server)
        except LLMUnavailable as exc:
            log.warning("the embedded model server did not start: %s; retrying", exc)
    for server in launched:
        try:
            server.wait_ready()
        except LLMUnavailable as exc:
            log.warning("the embedded model server did not start: %s; retrying", exc)


def run(config: GatewayConfig, bus: Bus, stop: threading.Event) -> None:
    """Serve every robot's triggers and questions until ``stop``."""
    # httpx logs every request at INFO: the health probes alone would fill the journal.
    logging.getLogger("httpx").setLevel(logging.WARNING)
    with contextlib.ExitStack() as stack:
        server: EmbeddedServer | None = None
        own: dict[str, EmbeddedServer] = {}
        replicas: list[EmbeddedServer] = []
        endpoint = config.endpoint
        if not endpoint:
            server = EmbeddedServer(port=config.embedded_port, threads=config.embedded_threads, model=config.embedded_model)
            endpoint = server.endpoint
            replicas = [EmbeddedServer(threads=config.embedded_threads, model=config.embedded_model)
                        for _ in range(config.embedded_slots - 1)]
            own = {kind: EmbeddedServer(threads=config.embedded_threads, model=config.embedded_model)
                   for kind in dict.fromkeys(config.own_server)}
            follows = may_lower_nice()
            if not follows:
                log.info("the embedded servers' CPU priority cannot follow the work (the gateway may not lower a nice "
                         "value again: systemd's LimitNICE=); replies made ahead compete with fired ones for the CPU")
            for each in (server, *replicas, *own.values()):
                each.follows_work = follows
                stack.callback(each.stop)
            _start([server, *replicas, *own.values()])
        api_key = ""
        if config.api_key_env:
            api_key = os.environ.get(config.api_key_env, "")
            if not api_key:
                raise ConfigError("gateway.api_key_env", f"${config.api_key_env} is not set")
        loop = asyncio.new_event_loop()
        stack.callback(loop.close)
        backend_id = config.backend_id or ("llama.cpp-embedded" if server else "")
        backend = Backend(endpoint, model=config.model, api_key=api_key, backend_id=backend_id,
                          max_connections=max(8, slots_for(config, server)), slots=slots_for(config, server),
                          replicas=tuple(r.endpoint for r in replicas), processes=(server, *replicas) if server else ())
        routes = {kind: Backend(extra.endpoint, backend_id=f"llama.cpp-embedded-{kind}", slots=extra.slots, processes=(extra,))
                  for kind, extra in own.items()}
        for closing in (backend, *routes.values()):
            stack.callback(lambda c=closing: loop.run_until_complete(c.aclose()))
        responder = Responder(config, backend, routes=routes)  # a bad voice file stops here, the servers with it
        kept = config.keep_warm if server and config.keep_warm not in routes else ""
        classroom = Classroom(bus.session, bus.robot_id, schedule=lambda f: loop.call_soon_threadsafe(f))
        stack.callback(classroom.close)
        gateway = Gateway(bus, responder, loop, keep_warm=kept, tutor=Tutor(config, backend), classroom=classroom)
        servers = {backend.backend_id: [server, *replicas]} if server else {}
        servers |= {routes[kind].backend_id: [extra] for kind, extra in own.items()}
        health = Health(bus, bus.robot_id, {b.backend_id: b for b in (backend, *routes.values())}, servers=servers,
                        robots=gateway.recent_robots)
        classroom.listen()
        for topic, deliver in ((topics.TRIGGER, gateway.on_trigger), (topics.PENDING, gateway.on_pending),
                               (topics.QUESTION_REQUEST, gateway.on_question), (topics.RESPONSE, gateway.on_answered),
                               (topics.QUESTION_REPLY, gateway.on_answered)):
            bus.subscribe(topic, deliver, every_robot=True)
        # A get goes to one complete queryable (QueryTarget.BEST_MATCHING, the default): one gateway answers it.
        queryable = bus.session.declare_queryable(topics.RESPONSE_REQUEST.every_robot(), gateway.on_query, complete=True)
        stack.callback(queryable.undeclare)
        draining = threading.Event()
        bus.subscribe(topics.GATEWAY_DRAIN, lambda item: (log.info("asked to drain"), draining.set(), stop.set()))
        loop.run_until_complete(_serve(config, bus, stop, draining, gateway, health, classroom, routes))


async def _serve(config: GatewayConfig, bus: Bus, stop: threading.Event, draining: threading.Event, gateway: Gateway,
                 health: Health, classroom: Classroom, routes: dict[str, Backend]) -> None:
    """Warm up and join once the model answers; serve until ``stop``; hand over and finish."""
    responder = gateway.responder

    async def when_up() -> None:
        for backend in (responder.backend, *routes.values()):
            if not backend.model:
                await backend.discover_model()
        if config.endpoint and not config.max_concurrent:
            await responder.backend.discover_slots()  # the host's real slots, when it says
        await asyncio.to_thread(prepare_checker)  # the embedding model, before the first reply needs it
        await warm_up(responder, last=gateway.keeper.kind)
        settle = classroom.join()
        await asyncio.sleep(settle)
        if routes:
            log.info("own embedded servers for %s", ", ".join(routes))
        log.info("gateway serving every robot with %s (%s), %s mode by default", responder.backend.backend_id, responder.backend.model,
                 config.mode)
        health.set_state("serving")
        bus.ready()

    watching = asyncio.get_running_loop().create_task(health.watch(stop, when_up))
    await gateway.drain(stop)
    # Stopping or drained: take no new work, so the others take these robots now; finish what is under way.
    classroom.leave()
    health.set_state("draining")
    await gateway.finish()
    watching.cancel()
    with contextlib.suppress(asyncio.CancelledError):
        await watching
    log.info("gateway %s handed its robots over%s", bus.robot_id, " (drained)" if draining.is_set() else "")

