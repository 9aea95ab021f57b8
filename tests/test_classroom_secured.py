"""Two gateways in the secured deployment (issue 30): `heedful access --gateway gpu-a gpu-b` over TLS.

Each gateway logs in with its own profile and declares its own serving
token; robots see who serves; nobody else (a robot, the laptop, a gateway
for another's id) can declare one. Each trigger is answered once, by its
robot's owner; and when a gateway dies after answering, the other heard
those answers and answers none of them again.
"""

from __future__ import annotations

import collections
import signal
import time
from pathlib import Path

import pytest
import zenoh

from heedful.services.gateway.ownership import owner_of
from heedful.services.tools.access.__main__ import main as access_main
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received, zenoh_config

from .conftest import free_port, wait_for
from .fault_server import FaultServer
from .samples import trigger
from .test_deploy import make_certificates
from .test_deploy_tls import _openssl

pytestmark = pytest.mark.slow
GATEWAYS = {"gpu-a", "gpu-b"}
# One robot owned by each gateway (rendezvous hashing is the same on every host).
ROBOTS = [next(r for r in (f"marty-{i}" for i in range(1, 50)) if owner_of(r, GATEWAYS) == g) for g in sorted(GATEWAYS)]


def serving(session: zenoh.Session) -> set[str]:
    """The gateways whose serving token ``session`` sees."""
    replies = session.liveliness().get(topics.serving_key("*"), timeout=1.0)
    return {topics.parse_key(str(r.ok.key_expr)).robot_id for r in replies if r.ok is not None}  # type: ignore[union-attr]


def test_two_gateways_share_a_secured_room(tmp_path: Path, spawn) -> None:  # noqa: ANN001
    _openssl()
    tls = tmp_path / "tls"
    tls.mkdir()
    make_certificates(tls)
    out = tmp_path / "access"
    assert access_main(["--robots", *ROBOTS, "--gateway", *sorted(GATEWAYS), "--out", str(out), "--host", "localhost",
                        "--tls", str(tls), "--credentials", str(out / "credentials.txt")]) == 0
    endpoint = f"tls/localhost:{free_port()}"
    model = FaultServer("ok")
    opened: list[zenoh.Session] = []

    def login(user: str) -> zenoh.Session:
        opened.append(zenoh.open(zenoh_config(out / f"{user}.json5", connect=[endpoint])))
        return opened[-1]

    try:
        with zenoh.open(zenoh_config(out / "router.json5", listen=[endpoint])):
            def start(name: str):  # noqa: ANN202
                config = tmp_path / f"{name}.toml"
                config.write_text(f'[gateway]\nbackend_id = "{name}-model"\nmax_concurrent = 4\nkeep_warm = ""\nown_server = []\n')
                return spawn("gateway", "--zenoh-config", str(out / f"{name}.json5"), "--connect", endpoint, "--robot-id", name,
                             "--endpoint", model.endpoint, "--config", str(config))

            gateways = {name: start(name) for name in sorted(GATEWAYS)}
            for gateway in gateways.values():
                gateway.wait_stderr("gateway serving", timeout=240)  # the checker's model loads first: slow under load
            wait_for(lambda: all("joined" in "".join(g.stderr) for g in gateways.values()), timeout=10,
                     what="each gateway to see the other's serving token")
            robot = login(ROBOTS[0])
            wait_for(lambda: serving(robot) == GATEWAYS, timeout=10, what="a robot to see both gateways serving")

            # Nobody else declares a serving token: a robot (for itself or a gateway's id), the laptop, a gateway for another id.
            forged = [(robot, ROBOTS[0]), (robot, "gpu-c"), (login("laptop"), "gpu-d"), (login("gpu-a"), "gpu-e")]
            tokens = [session.liveliness().declare_token(topics.serving_key(name)) for session, name in forged]
            seen = login(ROBOTS[1])
            time.sleep(1.0)  # a token the router let through would be seen by now
            assert serving(seen) == GATEWAYS
            assert not any(f"gateway {name} joined" in line for g in gateways.values() for line in g.stderr for _, name in forged)
            for token in tokens:
                token.undeclare()

            # Each trigger once, by its robot's owner.
            inbox: Inbox[Received[m.LLMResponse]] = Inbox(1000)
            buses = {r: Bus(login(r), "engagement", r, alive=False) for r in ROBOTS}
            for bus in buses.values():
                bus.subscribe(topics.RESPONSE, inbox.put)
            publishers = {r: bus.publisher(topics.TRIGGER) for r, bus in buses.items()}
            for publisher in publishers.values():
                assert publisher.wait_for_subscribers(10)
            finals: dict[str, list[m.LLMResponse]] = collections.defaultdict(list)

            def collect(seconds: float, until: object = None) -> None:
                end = time.monotonic() + seconds
                while not (until and until()) and (item := inbox.get(max(0.0, end - time.monotonic()))) is not None:  # type: ignore[operator]
                    if not item.msg.partial:
                        finals[item.msg.trigger_id].append(item.msg)

            sent = {f"t-once-{r}": r for r in ROBOTS}
            for trigger_id, r in sent.items():
                publishers[r].put(trigger("head_turned", id=trigger_id, robot_id=r, t=time.time()))
            collect(4.0, until=lambda: all(finals[t] for t in sent))
            for trigger_id, r in sent.items():
                assert [f.backend_id for f in finals[trigger_id]] == [f"{owner_of(r, GATEWAYS)}-model"], (trigger_id, finals[trigger_id])

            # gpu-a dies within those triggers' deadline: gpu-b heard gpu-a's answers, so it answers none again.
            gateways["gpu-a"].proc.send_signal(signal.SIGKILL)
            gateways["gpu-b"].wait_stderr("gateway gpu-a left", timeout=3)
            collect(2.0)
            for trigger_id in sent:
                assert len(finals[trigger_id]) == 1, f"{trigger_id} answered {len(finals[trigger_id])} times"
            assert not any("taking over" in line for line in gateways["gpu-b"].stderr), gateways["gpu-b"].stderr[-5:]

            # Drained with its own login: gpu-b hands over and stops.
            drainer = spawn("gateway", "--drain", "--zenoh-config", str(out / "gpu-b.json5"), "--connect", endpoint, "--robot-id", "gpu-b")
            assert drainer.proc.wait(60) == 0, drainer.stderr[-5:]
            assert gateways["gpu-b"].proc.wait(10) == 0, gateways["gpu-b"].stderr[-10:]
            for session in opened:
                session.close()
    finally:
        model.close()
