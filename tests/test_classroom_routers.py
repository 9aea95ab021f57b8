"""Two routers joined as Zenoh routers (issue 30): the classroom's and the GPU host's, from the
deploy/ profiles. A robot on the classroom router is answered by a gateway on the host router."""

from __future__ import annotations

import time
from pathlib import Path

import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received, free_port

from .conftest import REPO, loopback_config, wait_for
from .fault_server import FaultServer
from .samples import trigger


def loopback_profile(name: str, tmp_path: Path, *, listen: str, connect: list[str]) -> Path:
    """The deploy profile with loopback endpoints and without TLS and logins (those are the access test's)."""
    conf = zenoh.Config.from_file(str(REPO / "deploy" / "zenoh" / name))
    assert conf.get_json("mode") == '"router"'
    conf.insert_json5("transport", "{}")
    conf.insert_json5("listen/endpoints", f'["{listen}"]')
    conf.insert_json5("connect/endpoints", str(connect).replace("'", '"'))
    path = tmp_path / name.replace(".json5", ".json")
    path.write_text(str(conf))
    return path


def test_a_robot_on_the_classroom_router_is_answered_by_a_gateway_on_the_host_router(tmp_path: Path, spawn) -> None:
    host, room = f"tcp/127.0.0.1:{free_port()}", f"tcp/127.0.0.1:{free_port()}"
    host_router = spawn("router", "--zenoh-config", str(loopback_profile("host-router.json5", tmp_path, listen=host, connect=[])))
    room_router = spawn("router", "--zenoh-config", str(loopback_profile("classroom-router.json5", tmp_path, listen=room, connect=[host])))
    model = FaultServer("ok")
    try:
        host_router.wait_stderr("router", timeout=10)
        room_router.wait_stderr("router", timeout=10)
        gateway = spawn("gateway", "--connect", host, "--robot-id", "gpu-host", "--endpoint", model.endpoint)
        gateway.wait_stderr("gateway serving", timeout=240)
        with zenoh.open(loopback_config("client", connect=[room])) as session:
            robot = Bus(session, "engagement", "marty-1", alive=False)
            # The gateway's liveliness crosses the router-to-router link too.
            seen = [r for r in session.liveliness().get(topics.alive_key("gpu-host", "gateway"), timeout=5.0) if r.ok is not None]
            assert seen, "the gateway's token is not seen from the classroom router"
            inbox: Inbox[Received[m.LLMResponse]] = Inbox()
            robot.subscribe(topics.RESPONSE, inbox.put)
            triggers = robot.publisher(topics.TRIGGER)

            def answered() -> Received[m.LLMResponse] | None:
                triggers.put(trigger("hand_raised", id=f"t-{time.monotonic_ns()}", t=time.time()))
                item = inbox.get(3.0)
                return item if item is not None and not item.msg.partial else None

            response = wait_for(answered, timeout=20, what="a response through both routers")
            assert response.msg.robot_id == "marty-1" and not response.msg.fallback_used
    finally:
        model.close()
