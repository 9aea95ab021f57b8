"""Several gateways on one router: which one answers which robot (issue 30).

Every gateway subscribes to every robot's work; each robot's work is done by
exactly one of them, its *owner*: of the gateways now serving, the one with
the highest ``hash(gateway id, robot id)`` (rendezvous hashing). Who is
serving is what Zenoh's liveliness says: each serving gateway holds a token
on ``heedful/<gateway id>/gateway/serving`` and every gateway watches them all.
There is no coordinator and no election: each gateway computes the same
owner from the same tokens, and adding or removing a gateway moves only the
robots it gains or had (about 1/N of them).

Why not Zenoh's own routing alone: a ``get`` with ``QueryTarget.BEST_MATCHING``
does reach exactly one complete queryable, but always the same one
(``tests/bench/classroom.py --routing``: 100 of 100 queries for 30 robots
went to the first of two gateways), so a second gateway would share no load;
and the robots publish their triggers, they do not query. The request
queryable (evaluation's ``get``) does use it: every gateway declares it
complete, and each query is answered once. Liveliness is Zenoh's too: the
tokens say who serves, and go when a gateway's link closes.

The edges, in the order things happen:

- *Join*: a gateway declares its token once its model answers, then counts
  itself a member only ``SETTLE_SEC`` + ``MARGIN_SEC`` later, while the others count
  it ``SETTLE_SEC`` after they see the token. In between (about 0.1 s) its
  robots' triggers are nobody's: their robots' own fallback covers them,
  rather than two gateways answering.
- *Drain* (``heedful gateway --drain``): the token goes first, so the others
  take its robots at once; it finishes the work it had and then stops.
- *Crash*: its tokens go together (the router sees its link close). The
  others took note of every trigger and question they did not own; those of
  the lost gateway still unanswered (no whole response seen on the bus) are
  answered by their new owner with the time left, or, with too little left,
  by the robot's own fallback at its deadline. One whose first sentence the
  dead gateway had streamed (a partial response: the robot is saying it) is
  finished at once with that sentence, as the gateway itself does when its
  model fails after a first sentence: without that, the robot waits for a
  rest that never comes and ends the trigger with no reply on the record.
  Never twice: the dead one can no longer answer, and a response it sent
  before dying reaches the others before its tokens' end does (one session,
  one link, in order).
"""

from __future__ import annotations

import hashlib
import logging
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import zenoh

from heedful.shared import topics
from heedful.shared.errors import ConfigError

log = logging.getLogger(__name__)

#: A newcomer's token is counted this long after it is seen.
SETTLE_SEC = 0.5
#: ...and by the newcomer itself this much later still (a gap, never an overlap).
MARGIN_SEC = 0.1
#: Less time than this left before the deadline: leave a lost gateway's trigger to the robot's own fallback.
TAKE_OVER_MIN_SEC = 0.4
#: Work whose first sentence was said is kept this long past its deadline: finishing it needs no model, and the
#: robot waits longer than the gateway (engagement's ``response_timeout_sec``, 5 s, 3.5 s for a hand, against the gateway's 3 s).
SAID_GRACE_SEC = 2.0


def score(gateway_id: str, robot_id: str) -> int:
    """The rendezvous weight of one gateway for one robot: the same on every host."""
    return int.from_bytes(hashlib.blake2b(f"{gateway_id}\0{robot_id}".encode(), digest_size=8).digest(), "big")


def owner_of(robot_id: str, members: set[str] | frozenset[str]) -> str | None:
    """The member that owns ``robot_id``, or None when no gateway is serving."""
    return max(members, key=lambda g: (score(g, robot_id), g)) if members else None


@dataclass
class Watched:
    """Work this gateway saw but did not take: kept until it is answered or its time is up."""

    robot_id: str
    owner: str | None
    deadline: float  # time.time()
    #: Does the work; given what the owner already said of it (its partial response), finishes that instead.
    start: Callable[[Any], None]
    #: The owner's partial response (its first sentence, being said), if one was seen.
    said: Any = None


class Classroom:
    """The serving gateways as liveliness shows them, and this gateway's place among them."""

    def __init__(self, session: zenoh.Session, gateway_id: str, *, schedule: Callable[[Callable[[], None]], None]) -> None:
        self.session = session
        self.gateway_id = gateway_id
        #: Runs a function on the gateway's loop (from Zenoh's threads).
        self._schedule = schedule
        #: Serving gateways counted as members now (after settling).
        self.members: set[str] = set()
        #: Gateway processes up (their ``alive`` tokens), serving or not.
        self.alive: set[str] = set()
        self.joined = False
        self._token: Any = None
        self._watched: dict[str, Watched] = {}
        self._subscribers: list[Any] = []
        self._timers: list[Any] = []
        self.moves = 0

    # liveliness --------------------------------------------------------------------------

    def listen(self) -> None:
        """Watch every gateway's serving and alive tokens (those already there included)."""
        live = self.session.liveliness()
        # Gateways already serving count at once: they were there first (only newcomers settle).
        for reply in live.get(topics.serving_key("*"), timeout=2.0):
            parts = topics.parse_key(str(reply.ok.key_expr)) if reply.ok is not None else None
            if parts is not None and parts.robot_id != self.gateway_id:
                self.members.add(parts.robot_id)
                log.info("gateway %s joined (serving already): serving gateways %s", parts.robot_id, sorted(self.members))
        self._subscribers.append(live.declare_subscriber(topics.serving_key("*"), self._on_serving, history=True))
        self._subscribers.append(live.declare_subscriber(topics.alive_key("*", "gateway"), self._on_alive, history=True))

    def others_serving(self) -> bool:
        """Whether another gateway holds a serving token now."""
        replies = self.session.liveliness().get(topics.serving_key("*"), timeout=1.0)
        return any(r.ok is not None and topics.parse_key(str(r.ok.key_expr)).robot_id != self.gateway_id for r in replies)  # type: ignore[union-attr]

    def join(self) -> float:
        """Declare this gateway serving; returns the seconds until it counts itself a member."""
        same = [r for r in self.session.liveliness().get(topics.serving_key(self.gateway_id), timeout=1.0) if r.ok is not None]
        if same:
            # Two gateways under one id would both think they own the same robots.
            raise ConfigError("robot_id", f"another gateway already serves as {self.gateway_id!r}: give each gateway its own --robot-id")
        alone = not self.others_serving()
        self._token = self.session.liveliness().declare_token(topics.serving_key(self.gateway_id))
        wait = 0.0 if alone else SETTLE_SEC + MARGIN_SEC
        self._later(wait, self._self_in)
        return wait

    def leave(self) -> None:
        """Stop taking work: undeclare the serving token (the others take the robots at once)."""
        self.joined = False
        self.members.discard(self.gateway_id)
        if self._token is None:
            return
        self._token.undeclare()
        self._token = None
        log.info("gateway %s no longer takes new work; its robots go to %s", self.gateway_id, sorted(self.members) or "nobody")

    def close(self) -> None:
        """Undeclare everything."""
        self.leave()
        for timer in self._timers:
            timer.cancel()
        for subscriber in self._subscribers:
            subscriber.undeclare()
        self._subscribers.clear()

    def _self_in(self) -> None:
        if self._token is None:
            return
        self.joined = True
        self.members.add(self.gateway_id)
        log.info("gateway %s serving beside %s", self.gateway_id, sorted(self.members - {self.gateway_id}) or "no other")

    def _later(self, delay: float, then: Callable[[], None]) -> None:
        if delay <= 0:
            self._schedule(then)
            return
        timer = threading.Timer(delay, lambda: self._schedule(then))
        timer.daemon = True
        timer.start()
        self._timers.append(timer)

    def _on_serving(self, sample: zenoh.Sample) -> None:
        parts = topics.parse_key(str(sample.key_expr))
        if parts is None or parts.robot_id == self.gateway_id:
            return
        gateway = parts.robot_id
        if sample.kind == zenoh.SampleKind.PUT:
            if gateway not in self.members:
                self._later(SETTLE_SEC, lambda: self._member(gateway, True))
        else:
            self._schedule(lambda: self._member(gateway, False))

    def _on_alive(self, sample: zenoh.Sample) -> None:
        parts = topics.parse_key(str(sample.key_expr))
        if parts is None or parts.robot_id == self.gateway_id:
            return
        gateway, up = parts.robot_id, sample.kind == zenoh.SampleKind.PUT
        self._schedule(lambda: self._alive(gateway, up))

    def _member(self, gateway: str, serving: bool) -> None:
        if serving:
            if gateway not in self.members:
                self.members.add(gateway)
                self.moves += 1
                log.info("gateway %s joined: serving gateways %s", gateway, sorted(self.members))
        elif gateway in self.members:
            self.members.discard(gateway)
            self.moves += 1
            log.info("gateway %s left: serving gateways %s", gateway, sorted(self.members))
            self._take_over()

    def _alive(self, gateway: str, up: bool) -> None:
        if up:
            self.alive.add(gateway)
        else:
            self.alive.discard(gateway)
            self._take_over()

    # who answers ---------------------------------------------------------------------------

    def owner(self, robot_id: str) -> str | None:
        """The gateway that answers ``robot_id`` now."""
        return owner_of(robot_id, self.members)

    def owns(self, robot_id: str) -> bool:
        """Whether this gateway answers ``robot_id`` now. Not joined (its model is down) and no
        gateway serving at all: it answers (with fallbacks) so robots hear something sooner."""
        if not self.members:
            return not self.joined
        return self.owner(robot_id) == self.gateway_id

    def watch(self, work_id: str, robot_id: str, deadline: float, start: Callable[[Any], None]) -> None:
        """Note work this gateway does not own, to take it over if its owner dies before answering."""
        self._prune()
        self._watched[work_id] = Watched(robot_id, self.owner(robot_id), deadline, start)

    def answered(self, work_id: str) -> None:
        """Some gateway answered ``work_id`` in whole: nothing to take over."""
        self._watched.pop(work_id, None)

    def began(self, work_id: str, said: Any) -> None:
        """Its owner streamed the first part of ``work_id`` (``said``); the whole is still to come."""
        item = self._watched.get(work_id)
        if item is not None and item.said is None:
            item.said = said

    def _prune(self) -> None:
        now = time.time()
        for work_id in [w for w, item in self._watched.items() if item.deadline + (SAID_GRACE_SEC if item.said else 0.0) < now]:
            del self._watched[work_id]

    def _take_over(self) -> None:
        """Work whose owner is gone (not serving, and not alive to finish it) and is now ours: answer it."""
        self._prune()
        now = time.time()
        for work_id, item in list(self._watched.items()):
            lost = item.owner is not None and item.owner not in self.members and item.owner not in self.alive
            if not lost:
                continue
            if self.owner(item.robot_id) != self.gateway_id:
                continue  # another survivor owns the robot now: it takes it over
            del self._watched[work_id]
            if item.said is not None:
                log.info("finishing %s for %s, which is gone, with the first sentence it said", work_id, item.owner)
                item.start(item.said)
                continue
            if item.deadline - now < TAKE_OVER_MIN_SEC:
                log.info("too little time to take over %s from %s; the robot's fallback answers", work_id, item.owner)
                continue
            log.info("taking over %s from %s, which is gone", work_id, item.owner)
            item.start(None)

