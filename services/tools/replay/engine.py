"""A recorded session through the engagement state machine, on the session's own clock.

The inputs are what the engagement service subscribes to, as the logger
recorded them: observations, quiz contexts, speech states and the gateway's
responses. They go into the same :class:`EngagementManager`, with the same
evaluations in between (every ``tick_sec`` when nothing arrives), so given
the session's own settings it fires the same triggers.

With other settings, triggers fire at other times, and what answered them
in the session has to follow: the response to a trigger and the speech about
it (which keep the robot busy) are moved along with the trigger they
belonged to when a trigger of the same type fires within ``MATCH_SEC`` of
it; a trigger with no such partner gets the session's median response time
for its type and the median length of the robot's engagement speech.
"""

from __future__ import annotations

import heapq
import itertools
import statistics
import uuid
from dataclasses import dataclass, field
from typing import Any

import msgspec

from heedful.services.engagement.config import EngagementConfig
from heedful.services.engagement.manager import EngagementManager
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.config import convert
from heedful.shared.sessions import SessionStore

#: A trigger in a replay takes over the response of a recorded trigger of its type this close.
MATCH_SEC = 5.0
#: A message's own time stamp stands for when engagement received it if the
#: logger got it within this much of the stamp (the logger alone lags by a
#: tenth of a second when busy); later than that, the machine stalled for
#: every service, and the logged time stands.
STAMP_LAG_SEC = 0.25
_TYPES = {(t.service, t.name): t.type for t in topics.TOPICS}
_INPUTS = (m.Observation, m.QuizContext, m.SpeechState, m.LLMResponse)


@dataclass(frozen=True)
class Fired:
    """One trigger: its type and when it fired (seconds since the epoch)."""

    type: str
    t: float
    id: str = ""


@dataclass
class Session:
    """What a recorded session gives a replay."""

    session_id: str
    robot_id: str
    started_at: float
    ended_at: float
    #: The engagement settings the session ran with (None if it did not record them).
    config: EngagementConfig | None
    inputs: list[tuple[float, m.Message]] = field(default_factory=list)
    fired: list[Fired] = field(default_factory=list)
    #: What followed each recorded trigger, by its id: (seconds after it, message).
    echoes: dict[str, list[tuple[float, m.Message]]] = field(default_factory=dict)

    @property
    def minutes(self) -> float:
        return max(1e-9, (self.ended_at - self.started_at) / 60)

    def response_sec(self, kind: str) -> float | None:
        """The median time from a trigger of ``kind`` (else of any kind) to its response."""
        by_kind = {f.id: f.type for f in self.fired}
        delays = [(by_kind[trigger_id], at) for trigger_id, echo in self.echoes.items() if trigger_id in by_kind
                  for at, msg in echo if isinstance(msg, m.LLMResponse)]
        same = [at for k, at in delays if k == kind]
        return statistics.median(same or [at for _, at in delays]) if delays else None

    def speech_sec(self) -> float:
        """The median length of the robot's engagement speech (3 s if it said nothing)."""
        starts: dict[str, float] = {}
        lengths = []
        for at, msg in (item for echo in self.echoes.values() for item in echo):
            if isinstance(msg, m.SpeechState):
                if msg.state == "started":
                    starts[msg.say_id] = at
                elif msg.say_id in starts:
                    lengths.append(at - starts[msg.say_id])
        return statistics.median(lengths) if lengths else 3.0


def arrival(msg: m.Message, logged_at: float) -> float:
    """When the engagement service got ``msg``: its sender's stamp, else when the logger got it."""
    stamp = msg.window_end if isinstance(msg, m.Observation) else getattr(msg, "t", None)
    return stamp if stamp is not None and 0.0 <= logged_at - stamp <= STAMP_LAG_SEC else logged_at


def load(store: SessionStore, session_id: str) -> Session:
    """A session from its log."""
    meta = store.meta(session_id)
    records = list(store.records(session_id))
    if not records:
        raise FileNotFoundError(f"session {session_id} has no log records")
    session = Session(session_id, meta.get("robot_id", ""), meta.get("started_at") or min(r["at"] for r in records),
                      max(r["at"] for r in records), None)
    # The fired triggers first: a reply made ahead is served within milliseconds of its trigger, and the
    # logger may write the reply (or its speech) before the trigger; read in log order, it would be no echo.
    triggers: dict[str, float] = {
        str(r["msg"]["id"]): float(r["msg"]["t"]) for r in records
        if isinstance(r.get("msg"), dict) and r["msg"].get("message") == "engagement.trigger"
        and isinstance(r["msg"].get("id"), str) and isinstance(r["msg"].get("t"), (int, float))
    }
    for record in records:
        parts = topics.parse_key(record["key"])
        kind = _TYPES.get((parts.service, parts.name)) if parts else None
        if kind is None:
            continue
        try:
            msg = msgspec.convert(record["msg"], kind)
        except msgspec.ValidationError:
            continue  # the service would have refused it too
        at = arrival(msg, record["at"])
        session.robot_id = session.robot_id or parts.robot_id  # type: ignore[union-attr]
        match msg:
            case m.EngagementSettings():
                session.config = convert(msg.config, EngagementConfig, "engagement")
            case m.Trigger():
                session.fired.append(Fired(msg.type, msg.t, msg.id))
                session.echoes.setdefault(msg.id, [])
            case m.LLMResponse() if msg.trigger_id in triggers:
                session.echoes.setdefault(msg.trigger_id, []).append((at - triggers[msg.trigger_id], msg))
            case m.SpeechState() if msg.about in triggers:
                session.echoes.setdefault(msg.about, []).append((at - triggers[msg.about], msg))
            case _ if isinstance(msg, _INPUTS):
                session.inputs.append((at, msg))
    session.inputs.sort(key=lambda item: item[0])
    return session


@dataclass
class _Run:
    """One replay in progress: the manager, the queue of what arrives, what fired."""

    session: Session
    manager: EngagementManager
    queue: list[tuple[float, int, m.Message]] = field(default_factory=list)
    order: itertools.count = field(default_factory=itertools.count)
    fired: list[Fired] = field(default_factory=list)
    used: set[str] = field(default_factory=set)
    invented: set[str] = field(default_factory=set)

    def put(self, at: float, msg: m.Message) -> None:
        heapq.heappush(self.queue, (at, next(self.order), msg))

    def take(self, out: list[Any], now: float) -> None:
        for msg in out:
            if isinstance(msg, m.Trigger):
                self.fired.append(Fired(msg.type, now, msg.id))
                self._follow(msg, now)
            elif isinstance(msg, m.SayRequest) and msg.about in self.invented:
                say_id = f"replay-{uuid.uuid4().hex[:8]}"
                for state, after in (("started", 0.0), ("finished", self.session.speech_sec())):
                    self.put(now + after, m.SpeechState(say_id=say_id, state=state, priority="engagement", about=msg.about,  # type: ignore[arg-type]
                                                        requested_at=now, t=now + after))

    def _follow(self, trigger: m.Trigger, now: float) -> None:
        """Schedule what answers ``trigger``: a recorded trigger's echo, or the session's typical one."""
        near = [f for f in self.session.fired if f.type == trigger.type and f.id not in self.used and abs(f.t - now) <= MATCH_SEC]
        if near:
            partner = min(near, key=lambda f: abs(f.t - now))
            self.used.add(partner.id)
            for after, msg in self.session.echoes[partner.id]:
                if isinstance(msg, m.LLMResponse):
                    msg = msgspec.structs.replace(msg, trigger_id=trigger.id, t=now + after)
                elif isinstance(msg, m.SpeechState):
                    msg = msgspec.structs.replace(msg, about=trigger.id)
                self.put(now + after, msg)
            return
        self.invented.add(trigger.id)
        delay = self.session.response_sec(trigger.type)
        if delay is not None and delay < self.manager.config.response_timeout_for(trigger.type):
            self.put(now + delay, m.LLMResponse(
                id=f"replay-{uuid.uuid4().hex[:8]}", trigger_id=trigger.id, robot_id=trigger.robot_id, trigger_type=trigger.type,
                mode="grounded", text="", fallback_used=True, backend_id="replay", model="replay", received_at=now,
                total_sec=delay, backend_sec=delay, t=now + delay))


def replay(session: Session, config: EngagementConfig) -> list[Fired]:
    """The triggers ``config`` would have fired in ``session``."""
    run = _Run(session, EngagementManager(config, session.robot_id or "replay"))
    for at, msg in session.inputs:
        run.put(at, msg)
    tick = config.tick_sec
    last = session.inputs[0][0] if session.inputs else session.started_at
    while run.queue:
        at, _, msg = heapq.heappop(run.queue)
        while last + tick < at:  # quiet: the service evaluates every tick
            last += tick
            run.take(run.manager.tick(last), last)
        run.take(run.manager.handle(msg, at), at)
        last = at
    while last + tick <= session.ended_at:
        last += tick
        run.take(run.manager.tick(last), last)
    return run.fired


def pair(before: list[Fired], after: list[Fired], window: float = MATCH_SEC) -> list[tuple[Fired | None, Fired | None]]:
    """Match two lists of triggers by type and nearest time (within ``window``); unmatched ones pair with None."""
    rows: list[tuple[Fired | None, Fired | None]] = []
    free = list(after)
    for a in sorted(before, key=lambda f: f.t):
        near = [b for b in free if b.type == a.type and abs(b.t - a.t) <= window]
        b = min(near, key=lambda f: abs(f.t - a.t)) if near else None
        if b is not None:
            free.remove(b)
        rows.append((a, b))
    rows += [(None, b) for b in free]
    return sorted(rows, key=lambda r: (r[0] or r[1]).t)  # type: ignore[union-attr]
