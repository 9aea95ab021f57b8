"""A gateway killed while its replies stream (issue 30): nothing its robots asked for is lost.

The classroom bench lost 5 of 20 triggers when it killed one of two
gateways: no whole response and no robot fallback on the record. The cause:
the dead gateway had streamed its first sentences (partial responses), the
survivor counted a partial as the answer and took nothing over, and the robot
was left saying a first sentence whose whole never came. Here the model (a
real server on loopback) streams each reply's first sentence at once and the
rest only seconds later, and the owner is killed in that pause: the survivor
must finish each of those replies, once, within the deadline; and a trigger
the dead gateway had not begun must be answered by the survivor.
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
from .samples import observation, trigger

pytestmark = pytest.mark.slow
ROBOTS = [f"table-{i:02d}" for i in range(1, 9)]
MEMBERS = {"gw-a", "gw-b"}
DEADLINE_SEC = 4.0


def test_a_killed_gateways_streamed_replies_are_finished_by_the_other(tmp_path: Path, router, open_peer, spawn) -> None:  # noqa: ANN001
    model = FaultServer("ok")  # warm-up comes whole; the pause begins once both gateways serve
    try:
        def start(name: str):  # noqa: ANN202
            config = tmp_path / f"{name}.toml"
            config.write_text(f'[gateway]\nbackend_id = "{name}-model"\nmax_concurrent = 8\nkeep_warm = ""\nown_server = []\n'
                              f"deadline_sec = {DEADLINE_SEC}\ndeadlines = {{ hand_raised = {DEADLINE_SEC} }}\n")
            return spawn("gateway", "--connect", router, "--robot-id", name, "--endpoint", model.endpoint, "--config", str(config))

        a, b = start("gw-a"), start("gw-b")
        for gateway in (a, b):
            gateway.wait_stderr("gateway serving", timeout=240)  # the checker's model loads first: slow under load
        wait_for(lambda: "joined" in "".join(a.stderr) and "joined" in "".join(b.stderr), timeout=10,
                 what="each gateway to count the other")

        inbox: Inbox[Received[m.LLMResponse]] = Inbox(10_000)
        buses = {robot: Bus(open_peer(), "engagement", robot, alive=False) for robot in ROBOTS}
        publishers = {robot: bus.publisher(topics.TRIGGER) for robot, bus in buses.items()}
        for bus in buses.values():
            bus.subscribe(topics.RESPONSE, inbox.put)
        for publisher in publishers.values():
            assert publisher.wait_for_subscribers(10)
        partials: dict[str, m.LLMResponse] = {}
        finals: dict[str, list[tuple[m.LLMResponse, float]]] = collections.defaultdict(list)

        def collect(until: float) -> None:
            while (item := inbox.get(max(0.0, until - time.monotonic()))) is not None:
                if item.msg.partial:
                    partials.setdefault(item.msg.trigger_id, item.msg)
                else:
                    finals[item.msg.trigger_id].append((item.msg, time.time()))

        def fire(robot: str, tag: str) -> str:
            trigger_id = f"t-{tag}-{robot}"
            publishers[robot].put(trigger("hand_raised", id=trigger_id, robot_id=robot, t=time.time(),
                                          observation=observation(hand_raised=True, hand_raise_side="right")))
            return trigger_id

        model.slow_sec, model.mode = 8.0, "pause"  # the rest of each reply comes long after its first sentence: the kill falls between
        a_robots = [r for r in ROBOTS if owner_of(r, MEMBERS) == "gw-a"]
        assert a_robots, "rendezvous hashing gave gw-a no robot of eight"
        sent = time.time()
        in_flight = [fire(robot, "in-flight") for robot in a_robots]
        # gw-a says the first sentences as they pass its checks, and waits for the rest of its model's replies.
        end = time.monotonic() + DEADLINE_SEC - 1.5  # and kill it well before it would end them itself, at its deadline
        while time.monotonic() < end and not all(t in partials for t in in_flight):
            collect(min(end, time.monotonic() + 0.05))
        streaming = [t for t in in_flight if t in partials]
        assert streaming, "gw-a streamed no first sentence: the fault was not injected"
        assert not any(finals[t] for t in in_flight), "the model's pause should hold every whole reply back"
        model.slow_sec, model.mode = 0.2, "slow"  # from now on replies come whole, quickly (those in the pause stay there)
        a.proc.send_signal(signal.SIGKILL)
        a.proc.wait(5)
        killed = time.time()
        collect(time.monotonic() + 2.0)
        b.wait_stderr("gateway gw-a left", timeout=2)
        after = [fire(robot, "after-kill") for robot in a_robots]
        collect(time.monotonic() + DEADLINE_SEC + 1.0)

        for trigger_id in streaming:
            got = finals[trigger_id]
            assert len(got) == 1, f"{trigger_id}: {len(got)} whole responses after its gateway died mid-stream (the robot waits in vain)"
            response, at = got[0]
            assert response.text == partials[trigger_id].text, "the whole reply is the sentence the robot is already saying"
            assert at - sent <= DEADLINE_SEC + 1.0 and at - killed <= 2.0, f"{trigger_id} finished {at - sent:.2f} s after it was sent"
        for trigger_id in set(in_flight) - set(streaming):
            # Not begun: taken over with the time left, or left to the robot's fallback (no response); never twice.
            assert len(finals[trigger_id]) <= 1, finals[trigger_id]
        for trigger_id in after:
            got = finals[trigger_id]
            assert len(got) == 1 and got[0][0].backend_id == "gw-b-model", (trigger_id, got)
        assert any("finishing" in line and "gw-a" in line for line in b.stderr), b.stderr[-10:]
    finally:
        model.close()
