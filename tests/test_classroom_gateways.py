"""Two gateways on one router share a classroom (issue 30): each trigger answered
exactly once, a killed gateway's robots (and its trigger in flight) served by
the other within 2 s, and a drain that hands robots over without a lost trigger.

The gateways are real processes on a real router; their model is a real
OpenAI-compatible server on loopback that answers well after a delay (so
work is in flight when a gateway dies: the fault this test injects).
"""

from __future__ import annotations

import collections
import signal
import time
from pathlib import Path

import pytest

from heedful.services.gateway.ownership import owner_of
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received

from .conftest import wait_for
from .fault_server import FaultServer
from .samples import trigger

pytestmark = pytest.mark.slow
ROBOTS = [f"table-{i:02d}" for i in range(1, 9)]


def gateway_config(path: Path, name: str) -> Path:
    path.write_text(f'[gateway]\nbackend_id = "{name}-model"\nmax_concurrent = 4\nkeep_warm = ""\nown_server = []\n')
    return path


class Room:
    """The robots' side: publishes triggers as each robot's engagement service would, collects responses."""

    def __init__(self, open_peer) -> None:  # noqa: ANN001
        self.inbox: Inbox[Received[m.LLMResponse]] = Inbox(10_000)
        self.buses = {robot: Bus(open_peer(), "engagement", robot, alive=False) for robot in ROBOTS}
        self.publishers = {robot: bus.publisher(topics.TRIGGER) for robot, bus in self.buses.items()}
        for bus in self.buses.values():
            bus.subscribe(topics.RESPONSE, self.inbox.put)
        self.final: dict[str, list[m.LLMResponse]] = collections.defaultdict(list)
        self.sent: dict[str, tuple[str, float]] = {}

    def fire(self, robot: str, tag: str) -> str:
        trigger_id = f"t-{tag}-{robot}"
        self.sent[trigger_id] = (robot, time.time())
        self.publishers[robot].put(trigger("head_turned", id=trigger_id, robot_id=robot, t=time.time()))
        return trigger_id

    def collect(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while (item := self.inbox.get(max(0.0, end - time.monotonic()))) is not None:
            if not item.msg.partial:
                self.final[item.msg.trigger_id].append(item.msg)

    def answered_by(self, trigger_id: str) -> str:
        return self.final[trigger_id][0].backend_id.removesuffix("-model")


def test_two_gateways_answer_each_trigger_once_fail_over_and_drain(tmp_path: Path, router, open_peer, spawn) -> None:
    model = FaultServer("slow")
    model.slow_sec = 1.0
    try:
        start = lambda name: spawn("gateway", "--connect", router, "--robot-id", name, "--endpoint", model.endpoint,  # noqa: E731
                                   "--config", str(gateway_config(tmp_path / f"{name}.toml", name)))
        a, b = start("gw-a"), start("gw-b")
        for gateway in (a, b):
            gateway.wait_stderr("gateway serving", timeout=240)  # the checker's model loads first: slow under load
        wait_for(lambda: "gw-a" in "".join(b.stderr) and "joined" in "".join(b.stderr) and "joined" in "".join(a.stderr),
                 timeout=10, what="each gateway to count the other")
        room = Room(open_peer)
        for publisher in room.publishers.values():
            assert publisher.wait_for_subscribers(10)

        # Exactly once, shared: every robot's trigger answered by one gateway, the one rendezvous hashing names.
        for robot in ROBOTS:
            room.fire(robot, "shared")
        room.collect(4.0)
        members = {"gw-a", "gw-b"}
        for robot in ROBOTS:
            answers = room.final[f"t-shared-{robot}"]
            assert len(answers) == 1, (robot, answers)
            assert room.answered_by(f"t-shared-{robot}") == owner_of(robot, members)
        assert {room.answered_by(f"t-shared-{r}") for r in ROBOTS} == members, "one gateway did all the work"

        # Failover: kill gw-a while its robots' triggers are in flight (the model takes 1 s).
        a_robots = [r for r in ROBOTS if owner_of(r, members) == "gw-a"]
        in_flight = [room.fire(robot, "in-flight") for robot in a_robots]
        time.sleep(0.3)
        a.proc.send_signal(signal.SIGKILL)
        a.proc.wait(5)
        room.collect(2.0)  # the robots move within 2 s ...
        after = [room.fire(robot, "after-kill") for robot in a_robots]
        room.collect(3.5)
        for trigger_id in in_flight:
            # ... answered once, by gw-b with the time left (or, too late, by the robot's fallback: no response at all)
            assert len(room.final[trigger_id]) <= 1, room.final[trigger_id]
        assert any(room.final[t] for t in in_flight), "no trigger in flight at the killed gateway was taken over"
        for trigger_id in after:
            assert len(room.final[trigger_id]) == 1 and room.answered_by(trigger_id) == "gw-b", trigger_id
        b.wait_stderr("gateway gw-a left", timeout=2)

        # Drain: gw-c joins, then gw-b drains while triggers keep coming; none lost, none twice.
        c = start("gw-c")
        c.wait_stderr("gateway serving", timeout=240)
        b.wait_stderr("gateway gw-c joined", timeout=5)
        drainer = spawn("gateway", "--drain", "--connect", router, "--robot-id", "gw-b")
        during = []
        for robot in ROBOTS * 2:  # a trigger every 0.2 s, each robot's 1.6 s apart (a robot's own newer trigger would supersede it)
            during.append(room.fire(robot, f"drain-{len(during)}"))
            time.sleep(0.2)
        assert drainer.proc.wait(60) == 0, drainer.stderr[-5:]
        assert b.proc.wait(10) == 0, b.stderr[-10:]
        later = [room.fire(robot, "drained") for robot in ROBOTS]
        room.collect(4.0)
        for trigger_id in during:
            assert len(room.final[trigger_id]) <= 1, room.final[trigger_id]
        answered = sum(bool(room.final[t]) for t in during)
        assert answered >= len(during) - 1, f"only {answered} of {len(during)} triggers sent during the drain were answered"
        for trigger_id in later:
            assert len(room.final[trigger_id]) == 1 and room.answered_by(trigger_id) == "gw-c", trigger_id
        assert any("handed its robots over (drained)" in line for line in b.stderr)
    finally:
        model.close()


def test_a_hand_raised_while_its_reply_is_made_ahead_keeps_that_wait_on_its_record(tmp_path: Path, router, open_peer, spawn) -> None:
    """Issue 30: a hand goes up while its reply is still being made ahead (the model takes 4 s); the gateway
    waits for it within the deadline, then makes a fresh one, and the reply it publishes says how long it waited,
    so that wait is not taken for the gateway's own time."""
    model = FaultServer("slow")
    model.slow_sec = 4.0
    try:
        config = gateway_config(tmp_path / "gw-a.toml", "gw-a")
        config.write_text(config.read_text() + 'strategy = "fewshot_chat"\n')  # a prompt that shows no readings: made ahead
        gateway = spawn("gateway", "--connect", router, "--robot-id", "gw-a", "--endpoint", model.endpoint, "--config", str(config))
        gateway.wait_stderr("gateway serving", timeout=240)
        robot = ROBOTS[0]
        bus = Bus(open_peer(), "engagement", robot, alive=False)
        inbox: Inbox[Received[m.LLMResponse]] = Inbox(100)
        bus.subscribe(topics.RESPONSE, inbox.put)
        pending, fired = bus.publisher(topics.PENDING), bus.publisher(topics.TRIGGER)
        assert pending.wait_for_subscribers(10) and fired.wait_for_subscribers(10)
        hand = trigger("hand_raised", id="t-hand", robot_id=robot, t=time.time(), pending_id="p-hand")
        pending.put(m.PendingTrigger(id="p-hand", robot_id=robot, type="hand_raised", observation=hand.observation, quiz=hand.quiz,
                                     fires_at=time.time() + 30, t=time.time(), anticipated=True))
        wait_for(lambda: model.requests, timeout=20, what="the reply to be being made ahead")
        fired.put(hand)
        final = None
        end = time.monotonic() + 20
        while final is None and (item := inbox.get(max(0.0, end - time.monotonic()))) is not None:
            final = None if item.msg.partial else item.msg
    finally:
        model.close()
    assert final is not None and final.trigger_id == "t-hand" and not final.prepared
    assert 1.5 <= final.prepared_wait_sec <= final.total_sec, (final.prepared_wait_sec, final.total_sec)
