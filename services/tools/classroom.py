"""What a laptop knows of every robot on the bus, for the terminal monitor and
the teacher's dashboard alike: the state, kept apart from any drawing, and the
Zenoh subscriptions that feed it.

:func:`watch` declares the subscriptions; its callbacks only decode and hand a
:class:`Seen` or :class:`Alive` event to a queue (never block on a Zenoh
thread). The drawing side drains the queue into a :class:`Classroom`.
"""

from __future__ import annotations

import collections
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import decode_sample
from heedful.shared.fallbacks import Fallbacks

#: The services a robot runs, in the order a panel lists them.
SERVICES = ("sensing", "engagement", "quiz", "speech_out", "speech_in", "marty", "logger")
#: Tools that watch the bus: their liveliness says nothing about a robot.
WATCHERS = ("tap", "monitor", "tester", "dashboard")
#: The live engagement strip: about one observation a second for the last minute.
STRIP_LENGTH = 60
STRIP_STEP_SEC = 1.0
_FALLBACK_PHRASES = Fallbacks().all_phrases()


@dataclass(frozen=True)
class Seen:
    """A message from a robot."""

    robot_id: str
    msg: m.Message


@dataclass(frozen=True)
class Alive:
    """A service's liveliness token appeared (``up``) or went."""

    robot_id: str
    service: str
    up: bool


@dataclass(frozen=True)
class Said:
    """What the robot said about a trigger, and whether it was a pre-written fallback."""

    text: str
    trigger_id: str
    fallback: bool
    reason: str
    t: float


@dataclass
class Robot:
    """What the laptop knows of one robot."""

    alive: set[str] = field(default_factory=set)
    #: Every service that has been up at some time: one not alive now is down.
    seen: set[str] = field(default_factory=set)
    observation: m.Observation | None = None
    strip: collections.deque[m.Observation] = field(default_factory=lambda: collections.deque(maxlen=STRIP_LENGTH))
    triggers: collections.deque[tuple[float, str]] = field(default_factory=lambda: collections.deque(maxlen=5))
    trigger: m.Trigger | None = None
    response: m.LLMResponse | None = None
    said: Said | None = None
    context: m.QuizContext | None = None
    status: m.RobotStatus | None = None
    #: Safeguarding alerts that stand until a teacher clears them (issue 27), by id.
    alerts: dict[str, m.SafeguardingAlert] = field(default_factory=dict)
    errors: int = 0
    #: The classroom's change counter when this robot last changed.
    version: int = 0

    @property
    def connected(self) -> bool:
        """Some service of the robot is up."""
        return bool(self.alive)

    @property
    def down(self) -> list[str]:
        """Services that were up and are gone."""
        return sorted(self.seen - self.alive)


@dataclass
class Classroom:
    """Every robot, and which gateways serve them."""

    robots: dict[str, Robot] = field(default_factory=dict)
    gateways: set[str] = field(default_factory=set)
    #: Each gateway's last health report (``gateway/status``, under the gateway's own id), by gateway id.
    gateway_status: dict[str, m.GatewayStatus] = field(default_factory=dict)
    #: Counts every change, so a viewer can ask for what changed since it last looked.
    version: int = 0

    def robot(self, robot_id: str) -> Robot:
        """The robot's entry, made on first sight."""
        return self.robots.setdefault(robot_id, Robot())

    def _changed(self, robot: Robot | None = None) -> None:
        self.version += 1
        if robot is not None:
            robot.version = self.version

    def touch(self, robot_id: str) -> None:
        """Mark a robot changed by something outside the bus (what a viewer sent it)."""
        self._changed(self.robot(robot_id))

    def apply(self, event: Seen | Alive) -> None:
        """Take one event from :func:`watch`."""
        if isinstance(event, Alive):
            self.alive(event.robot_id, event.service, event.up)
        else:
            self.update(event.robot_id, event.msg)

    def alive(self, robot_id: str, service: str, up: bool) -> None:
        """A liveliness token of ``robot_id``'s ``service`` appeared or went."""
        if service == "gateway":
            (self.gateways.add if up else self.gateways.discard)(robot_id)
            self._changed()
            return
        if service in WATCHERS:
            return
        robot = self.robot(robot_id)
        if up:
            robot.alive.add(service)
            robot.seen.add(service)
        else:
            robot.alive.discard(service)
        self._changed(robot)

    def update(self, robot_id: str, msg: m.Message) -> None:
        """A message published under ``robot_id``."""
        if isinstance(msg, m.GatewayStatus):  # a gateway's, not a robot's: no card for it
            self.gateway_status[robot_id] = msg
            self._changed()
            return
        robot = self.robot(robot_id)
        match msg:
            case m.Observation():
                robot.observation = msg
                strip = robot.strip
                # Within a step of the point before it, the newest replaces the last point.
                if len(strip) >= 2 and msg.window_end - strip[-2].window_end < STRIP_STEP_SEC:
                    strip[-1] = msg
                else:
                    strip.append(msg)
            case m.Trigger():
                robot.trigger = msg
                robot.triggers.appendleft((msg.t, msg.type))
            case m.LLMResponse():
                robot.response = msg
            case m.SayRequest(priority="engagement"):
                robot.said = _said(msg, robot.response)
            case m.QuizContext():
                robot.context = msg
            case m.SafeguardingAlert(active=True):
                robot.alerts[msg.id] = msg
            case m.SafeguardingAlert():
                robot.alerts.pop(msg.id, None)
            case m.RobotStatus():
                robot.status = msg
            case m.ServiceError():
                robot.errors += 1
            case _:
                return
        self._changed(robot)


def _said(say: m.SayRequest, response: m.LLMResponse | None) -> Said:
    """Whether what the robot says is a fallback, and why.

    The gateway marks its own fallbacks; when the robot says a fallback
    itself (no valid response in time), only the phrase tells.
    """
    if response is not None and response.trigger_id == say.about:
        if response.fallback_used:
            return Said(say.text, say.about, True, response.fallback_reason or "the model's answers failed validation", say.t)
        if response.text == say.text:
            return Said(say.text, say.about, False, "", say.t)
    if say.text in _FALLBACK_PHRASES:
        return Said(say.text, say.about, True, "no valid response in time", say.t)
    return Said(say.text, say.about, False, "", say.t)


def watch(session: zenoh.Session, deliver: Callable[[Seen | Alive], None], robot: str = "*") -> list[Any]:
    """Subscribe to every message and liveliness token of ``robot`` (``*``: every robot).

    ``deliver`` runs on a Zenoh thread and must not block. Returns the
    declared subscribers, which live as long as the session unless undeclared.
    """

    def on_sample(sample: zenoh.Sample) -> None:
        # A watcher shows what it can read; the receiving service reports the rest.
        got = decode_sample(sample)
        if got.msg is not None and got.robot_id:
            deliver(Seen(got.robot_id, got.msg))

    def on_alive(sample: zenoh.Sample) -> None:
        parts = topics.parse_key(str(sample.key_expr))
        if parts is not None:
            deliver(Alive(parts.robot_id, parts.service, sample.kind == zenoh.SampleKind.PUT))

    return [
        session.declare_subscriber(topics.robot_keys(robot), on_sample),
        session.liveliness().declare_subscriber(topics.alive_key(robot, "*"), on_alive, history=True),
    ]
