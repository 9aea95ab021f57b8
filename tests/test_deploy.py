"""Deployment: systemd units that verify, and access control that holds."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import httpx
import msgspec
import pytest
import zenoh

from heedful.services.tools.access.__main__ import profile
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received

from .conftest import REPO, free_port, login, need_tool, wait_for
from .samples import observation, trigger

UNITS = REPO / "deploy" / "systemd"


def test_units_pass_systemd_analyze_verify(tmp_path: Path) -> None:
    need_tool("systemd-analyze", install="Debian's systemd package")
    heedful = Path(sys.executable).with_name("heedful")
    for unit in UNITS.glob("*.target"):
        shutil.copy(unit, tmp_path / unit.name)
    for name in ("engagement", "gateway", "router"):
        text = (UNITS / "heedful@.service").read_text().replace("/opt/heedful/.venv/bin/heedful", str(heedful))
        # verify checks the user exists; root stands in for the heedful user here.
        text = text.replace("User=heedful", "User=root").replace("Group=heedful", "Group=root")
        (tmp_path / f"heedful@{name}.service").write_text(text)
    result = subprocess.run(["systemd-analyze", "verify", *map(str, sorted(tmp_path.iterdir()))],
                            capture_output=True, text=True, timeout=60, cwd=tmp_path)
    problems = [line for line in (result.stdout + result.stderr).splitlines()
                if line.strip() and "heedful" in line and "Failed to" not in line.split(":")[0]]
    assert result.returncode == 0, result.stderr
    assert not [p for p in problems if "ignoring" in p.lower() or "unknown" in p.lower()], problems


@pytest.fixture
def secured_router(tmp_path: Path):
    credentials = tmp_path / "credentials.txt"
    credentials.write_text("marty-1:pw-1\nmarty-2:pw-2\ngateway:pw-g\nlaptop:pw-l\n")
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    config = profile(["marty-1", "marty-2"], listen=[endpoint], credentials=str(credentials), router_password="pw-r")
    conf = zenoh.Config.from_json5(json.dumps(config))
    with zenoh.open(conf):
        yield endpoint


def test_a_robot_cannot_publish_under_another_robots_id(secured_router) -> None:
    with login(secured_router, "marty-1", "pw-1") as robot1, login(secured_router, "marty-2", "pw-2") as robot2:
        got: Inbox[str] = Inbox()
        robot2.declare_subscriber(topics.robot_keys("marty-2"), lambda s: got.put(str(s.key_expr)))
        own = topics.OBSERVATION.key("marty-2")
        # marty-2's own publication arrives (from a second session of its own) ...
        with login(secured_router, "marty-2", "pw-2") as robot2b:
            wait_for(lambda: robot2b.put(own, msgspec.msgpack.encode(observation())) or got.get(0.2), what="marty-2's own message")
        # ... marty-1's forgery under marty-2's id does not.
        for _ in range(10):
            robot1.put(own, msgspec.msgpack.encode(observation(gaze_on_robot=0.0)))
            robot1.put(topics.ENGAGEMENT_SAY.key("marty-2"), msgspec.msgpack.encode(
                m.SayRequest(id="say-evil", text="I am not your robot, you know.", priority="engagement", t=time.time())))
        assert got.get(1.0) is None


def test_the_laptop_profile_cannot_get_a_say_request_to_a_robot(secured_router) -> None:
    with login(secured_router, "marty-1", "pw-1") as robot, login(secured_router, "laptop", "pw-l") as laptop:
        said: Inbox[str] = Inbox()
        seen: Inbox[str] = Inbox()
        robot.declare_subscriber(topics.ENGAGEMENT_SAY.key("marty-1"), lambda s: said.put(str(s.key_expr)))
        laptop.declare_subscriber(topics.robot_keys(), lambda s: seen.put(str(s.key_expr)))
        # The laptop can watch ...
        wait_for(lambda: robot.put(topics.OBSERVATION.key("marty-1"), msgspec.msgpack.encode(observation())) or seen.get(0.2),
                 what="the laptop to see the robot")
        # ... but not speak through the robot.
        request = msgspec.msgpack.encode(
            m.SayRequest(id="say-x", text="Hello from the laptop, everyone!", priority="engagement", t=time.time())
        )
        for _ in range(10):
            laptop.put(topics.ENGAGEMENT_SAY.key("marty-1"), request)
            laptop.put(topics.QUIZ_SAY.key("marty-1"), request)
        assert said.get(1.0) is None


def test_the_laptop_profile_may_send_the_teachers_pause_and_emergency_stop_and_nothing_else(secured_router) -> None:
    with login(secured_router, "marty-1", "pw-1") as robot, login(secured_router, "laptop", "pw-l") as laptop:
        got: Inbox[str] = Inbox()
        robot.declare_subscriber("heedful/marty-1/**", lambda s: got.put(str(s.key_expr)))
        pause = msgspec.msgpack.encode(m.QuizPause(paused=True, t=time.time()))
        stop = msgspec.msgpack.encode(m.EmergencyStop(reason="teacher", t=time.time()))
        for key, payload in ((topics.QUIZ_PAUSE.key("marty-1"), pause), (topics.ESTOP.key("marty-1"), stop)):
            wait_for(lambda key=key, payload=payload: laptop.put(key, payload) or got.get(0.2) == key,
                     what=f"{key} from the laptop at the robot")
        while got.get(0.3) is not None:
            pass
        for _ in range(10):
            laptop.put(topics.TYPED_ANSWER.key("marty-1"), msgspec.msgpack.encode(m.TypedAnswer(text="12", t=time.time())))
            laptop.put(topics.GESTURE_GOAL.key("marty-1"), msgspec.msgpack.encode(m.GestureGoal(id="g-x", gesture="dance", t=time.time())))
        assert got.get(1.0) is None


def test_the_dashboard_logged_in_as_the_laptop_sees_a_robot_and_pauses_its_quiz(secured_router, spawn, tmp_path: Path) -> None:
    conf = {"mode": "client", "connect": {"endpoints": [secured_router]}, "scouting": {"multicast": {"enabled": False}},
            "transport": {"auth": {"usrpwd": {"user": "laptop", "password": "pw-l"}}}}
    (tmp_path / "laptop.json5").write_text(json.dumps(conf))
    port = free_port()
    with login(secured_router, "marty-1", "pw-1") as robot:
        bus = Bus(robot, "quiz", "marty-1")
        pauses: Inbox[Received] = Inbox()
        bus.subscribe(topics.QUIZ_PAUSE, pauses.put)
        dashboard = spawn("dashboard", "--zenoh-config", str(tmp_path / "laptop.json5"), "--port", str(port))
        dashboard.wait_stderr("dashboard on http://127.0.0.1", timeout=30)
        with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=10) as web:
            wait_for(lambda: any(r["id"] == "marty-1" and r["connected"] for r in web.get("/api/robots").json()["robots"]),
                     timeout=10, what="marty-1's card, from its liveliness token through the router")
            assert web.post("/api/robots/marty-1/pause", json={"paused": True}, headers={"X-Heedful": "1"}).status_code == 202
            got = wait_for(lambda: pauses.get(0.2), timeout=10, what="the pause at the robot")
            assert got.msg.paused
        bus.close()


def test_the_gateway_serves_robots_through_the_secured_router(secured_router) -> None:
    with login(secured_router, "marty-1", "pw-1") as robot, login(secured_router, "gateway", "pw-g") as gateway:
        triggers: Inbox[zenoh.Sample] = Inbox()
        responses: Inbox[zenoh.Sample] = Inbox()
        gateway.declare_subscriber(topics.TRIGGER.every_robot(), triggers.put)
        robot.declare_subscriber(topics.RESPONSE.key("marty-1"), responses.put)
        wait_for(
            lambda: robot.put(topics.TRIGGER.key("marty-1"), msgspec.msgpack.encode(trigger())) or triggers.get(0.2),
            what="the trigger at the gateway",
        )
        wait_for(lambda: gateway.put(topics.RESPONSE.key("marty-1"), b"response") or responses.get(0.2), what="the response at the robot")


def test_a_wrong_password_does_not_connect(secured_router) -> None:
    with pytest.raises(zenoh.ZError):
        login(secured_router, "marty-1", "not-the-password")


def make_certificates(folder: Path) -> None:
    """A test CA and a router certificate for localhost, made with openssl."""
    run = lambda *args: subprocess.run(["openssl", *args], check=True, capture_output=True, cwd=folder, timeout=60)  # noqa: E731
    run(
        "req",
        "-x509",
        "-newkey",
        "rsa:2048",
        "-nodes",
        "-keyout",
        "ca-key.pem",
        "-out",
        "ca.pem",
        "-days",
        "2",
        "-subj",
        "/CN=heedful-test-ca",
    )
    run("req", "-newkey", "rsa:2048", "-nodes", "-keyout", "router-key.pem", "-out", "router.csr", "-subj", "/CN=localhost")
    (folder / "ext.cnf").write_text("subjectAltName=DNS:localhost,IP:127.0.0.1\nbasicConstraints=CA:FALSE\n"
                                    "keyUsage=digitalSignature,keyEncipherment\nextendedKeyUsage=serverAuth\n")
    run("x509", "-req", "-in", "router.csr", "-CA", "ca.pem", "-CAkey", "ca-key.pem", "-CAcreateserial",
        "-out", "router.pem", "-days", "2", "-extfile", "ext.cnf")


def test_the_router_profile_works_over_tls_and_refuses_an_unknown_ca(tmp_path: Path) -> None:
    need_tool("openssl")
    make_certificates(tmp_path)
    (tmp_path / "credentials.txt").write_text("marty-1:pw-1\nlaptop:pw-l\n")
    endpoint = f"tls/localhost:{free_port()}"
    config = profile(
        ["marty-1"], listen=[endpoint], credentials=str(tmp_path / "credentials.txt"), router_password="pw-r", tls_dir=str(tmp_path)
    )

    def tls_login(user: str, password: str, *, ca: bool = True) -> zenoh.Session:
        conf = zenoh.Config()
        conf.insert_json5("mode", '"client"')
        conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
        conf.insert_json5("scouting/multicast/enabled", "false")
        conf.insert_json5("transport/auth/usrpwd", json.dumps({"user": user, "password": password}))
        if ca:
            conf.insert_json5("transport/link/tls/root_ca_certificate", json.dumps(str(tmp_path / "ca.pem")))
        return zenoh.open(conf)

    with zenoh.open(zenoh.Config.from_json5(json.dumps(config))):
        with tls_login("marty-1", "pw-1") as robot, tls_login("laptop", "pw-l") as laptop:
            seen: Inbox[str] = Inbox()
            laptop.declare_subscriber(topics.robot_keys(), lambda s: seen.put(str(s.key_expr)))
            wait_for(lambda: robot.put(topics.OBSERVATION.key("marty-1"), msgspec.msgpack.encode(observation())) or seen.get(0.2),
                     what="a message over TLS")
        with pytest.raises(zenoh.ZError):
            tls_login("laptop", "pw-l", ca=False)
