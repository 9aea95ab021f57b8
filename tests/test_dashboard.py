"""The teacher's classroom page: live cards, controls, sessions, the login and its limits."""

from __future__ import annotations

import asyncio
import contextlib
import os
import ssl
import threading
import time
from pathlib import Path

import httpx
import msgspec
import pytest
from starlette.applications import Starlette
from starlette.routing import Route

from heedful.services.logger.recorder import Recorder
from heedful.services.tools.classroom import Alive, Classroom, Seen
from heedful.services.tools.dashboard import app as web_app
from heedful.services.tools.dashboard.__main__ import DashboardConfig, password_for
from heedful.services.tools.dashboard.guard import LoginLimiter, Logins
from heedful.services.tools.dashboard.views import Words, card, changes
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received, free_port
from heedful.shared.errors import ConfigError
from heedful.shared.fallbacks import PHRASES
from heedful.shared.sessions import SessionStore

from .browser import Browser
from .conftest import REPO, need_tool, wait_for
from .samples import context, observation, trigger
from .test_deploy import make_certificates

ROBOTS = ("room-a", "room-b")
#: Screenshots for a person to look at (ignored by git): the pytest tmp dirs are rotated away.
OUTPUT = REPO / "tests" / "output"


def record_session(store: SessionStore, session_id: str, robot: str, started_at: float, *, right: int, wrong: int) -> None:
    """A finished session on disk, written by the logger's own recorder."""
    recorder = Recorder(store, voice_dir=store.root.parent / "speech-out")
    encoder = msgspec.json.Encoder()
    messages: list[tuple[str, m.Message]] = [("session/started", m.SessionStarted(session_id=session_id, bank="maths-7-14", t=started_at)),
                                             ("sensing/observation", observation()), ("engagement/trigger", trigger(robot_id=robot)),
                                             ("engagement/trigger", trigger("hand_raised", robot_id=robot))]
    for i in range(right + wrong):
        messages.append(("quiz/result", m.AnswerResult(session_id=session_id, question_id=f"q-{i}", correct=i < right, given="12",
                                                       expected="12", feedback="Well done!", response_sec=2.0, t=started_at + 10 * i)))
    messages.append(("session/ended", m.SessionEnded(session_id=session_id, reason="finished", t=started_at + 95)))
    for i, (key, msg) in enumerate(messages):
        full, at = f"heedful/{robot}/{key}", started_at + (95 if key == "session/ended" else i)
        recorder.record(full, at, encoder.encode({"key": full, "at": at, "msg": msg}), msg)


# the state, without a bus ------------------------------------------------------

def test_a_card_says_connected_gone_down_and_marks_a_fallback() -> None:
    room = Classroom()
    for service in ("sensing", "engagement", "quiz"):
        room.apply(Alive("room-a", service, True))
    room.apply(Alive("room-a", "tester", True))  # a watching tool is not part of the robot
    room.apply(Seen("room-a", observation(gaze_on_robot=0.2)))
    fired = trigger(robot_id="room-a")
    room.apply(Seen("room-a", fired))
    room.apply(Seen("room-a", m.SayRequest(id="say-1", text=PHRASES["head_turned"][0], priority="engagement", about=fired.id, t=fired.t)))
    room.apply(Seen("room-a", context(paused=True)))
    room.apply(Alive("room-a", "engagement", False))
    view = card("room-a", room.robots["room-a"])
    assert view["connected"] and view["services"] == ["sensing", "quiz"] and view["down"] == ["engagement"]
    assert view["now"]["gaze"] == 0.2 and len(view["strip"]) == 1
    assert view["trigger"]["id"] == fired.id and view["quiz"]["paused"] and view["quiz"]["question"] == "What is 7 + 5?"
    assert view["quiz"]["number"] is None, "a context without a number shows none"
    assert view["said"] == {"text": PHRASES["head_turned"][0], "fallback": True, "reason": "no valid response in time",
                            "trigger_id": fired.id, "t": fired.t}
    # A validated response is not a fallback; the gateway's own fallback says why.
    response = m.LLMResponse(id="r-1", trigger_id=fired.id, robot_id="room-a", trigger_type="head_turned", mode="grounded",
                             text="Look over here, friend!", fallback_used=False, attempts=[], prompt=[], backend_id="b",
                             model="x", received_at=fired.t, total_sec=0.5, backend_sec=0.4, t=fired.t + 0.5)
    room.apply(Seen("room-a", response))
    room.apply(Seen("room-a", m.SayRequest(id="say-2", text=response.text, priority="engagement", about=fired.id, t=fired.t + 1)))
    assert card("room-a", room.robots["room-a"])["said"]["fallback"] is False
    for service in ("sensing", "quiz"):
        room.apply(Alive("room-a", service, False))
    assert not card("room-a", room.robots["room-a"])["connected"]


def test_a_card_flags_expected_services_that_never_started_and_shows_the_childs_words() -> None:
    room = Classroom()
    for service in ("sensing", "engagement", "quiz"):
        room.apply(Alive("room-a", service, True))
    room.apply(Seen("room-a", context(session_id="s-00aa0001")))
    robot = room.robots["room-a"]
    said = Words(text="twelve", kind="answer (speech)", session_id="s-00aa0001", t=5.0)
    view = card("room-a", robot, first_seen=1.0, words=said)
    assert view["missing"] == ["speech_out", "speech_in", "marty", "logger"] and view["down"] == []
    assert view["first_seen"] == 1.0 and view["grace_sec"] > 0
    assert view["words"] == {"text": "twelve", "kind": "answer (speech)", "t": 5.0}
    # A robot configured to run three services misses none; another session's words are not shown.
    other = Words(text="nine", kind="question", session_id="s-00bb0002", t=6.0)
    view = card("room-a", robot, expected=("sensing", "engagement", "quiz"), words=other)
    assert view["missing"] == [] and view["words"] is None


def degraded(gateway_id: str = "gpu-host", t: float = 1_760_000_000.0) -> m.GatewayStatus:
    """A gateway whose model server is down."""
    return m.GatewayStatus(gateway_id=gateway_id, state="degraded", t=t, backends=[
        m.BackendHealth(backend_id="llama.cpp@127.0.0.1", model="gemma-3-270m", up=False, detail="connection refused", since=t)])


def test_a_gateways_health_is_shown_while_it_is_up_and_makes_no_card_of_its_own() -> None:
    room = Classroom()
    room.apply(Alive("gpu-host", "gateway", True))
    room.apply(Seen("gpu-host", degraded()))
    view = changes(room, -1, now=0.0)
    assert view["robots"] == [], "a gateway's status made a robot card"
    (status,) = view["gateway_status"]
    assert status["id"] == "gpu-host" and status["state"] == "degraded"
    assert status["backends"] == [{"id": "llama.cpp@127.0.0.1", "model": "gemma-3-270m", "up": False, "detail": "connection refused",
                                   "since": 1_760_000_000.0, "busy": 0, "waiting": 0}]
    room.apply(Alive("gpu-host", "gateway", False))
    assert changes(room, -1, now=0.0)["gateway_status"] == [], "a gone gateway's last status is still shown"


def test_the_services_a_robot_is_expected_to_run_are_its_deploy_profiles() -> None:
    """The default expectation is what deploy/systemd/heedful-pi.target starts on a robot's Pi."""
    from heedful.services.tools.classroom import SERVICES

    wants = next(line for line in (REPO / "deploy" / "systemd" / "heedful-pi.target").read_text().splitlines() if line.startswith("Wants="))
    started = [unit.removeprefix("heedful@").removesuffix(".service").replace("-", "_") for unit in wants.removeprefix("Wants=").split()]
    assert sorted(started) == sorted(SERVICES) == sorted(DashboardConfig().expect)


# each handler alone, on the state it reads ----------------------------------------

def alone(handler, path: str = "/", methods: tuple[str, ...] = ("GET",), **state: object) -> Starlette:
    """An app with one route to ``handler`` and only ``state``: what the handler reads and nothing else."""
    app = Starlette(routes=[Route(path, handler, methods=list(methods))], exception_handlers=web_app.ERRORS)
    for name, value in state.items():
        setattr(app.state, name, value)
    return app


async def call(app: Starlette, method: str, path: str, *, json: object = None, many: int = 1) -> list[httpx.Response]:
    """``many`` requests at once through the ASGI app (one event loop: they really overlap)."""
    transport = httpx.ASGITransport(app=app)
    async with httpx.AsyncClient(transport=transport, base_url="http://127.0.0.1") as client:
        return list(await asyncio.gather(*(client.request(method, path, json=json) for _ in range(many))))


def test_the_sessions_handler_runs_on_a_store_alone(tmp_path: Path) -> None:
    store = SessionStore(tmp_path / "sessions")
    record_session(store, "s-00aa0001", "room-a", time.time() - 60, right=2, wrong=1)
    (response,) = asyncio.run(call(alone(web_app.sessions, store=store), "GET", "/"))
    assert [(s["session_id"], s["robot_id"], s["correct"], s["answered"]) for s in response.json()] == [("s-00aa0001", "room-a", 2, 3)]


def test_the_robots_handler_runs_on_the_live_classroom_alone() -> None:
    async def run() -> httpx.Response:
        live = web_app.Live(expected=("sensing", "quiz"))  # its wake event needs a running loop
        live.apply(Alive("room-a", "quiz", True), now=100.0)
        live.apply(Seen("room-a", context()), now=101.0)
        live.apply(Seen("room-a", m.AnswerHeard(session_id=context().session_id, question_id="q-1", text="it is 12", source="typed",
                                                kind="number", value=12.0, t=102.0)))
        (response,) = await call(alone(web_app.robots, live=live), "GET", "/")
        return response

    (robot,) = asyncio.run(run()).json()["robots"]
    assert robot["id"] == "room-a" and robot["missing"] == ["sensing"] and robot["first_seen"] == 100.0
    assert robot["words"] == {"text": "it is 12", "kind": "answer (typed)", "t": 102.0}


def test_wrong_passwords_are_checked_one_at_a_time_then_locked_out_even_for_the_right_one() -> None:
    clock = [1000.0]
    limiter = LoginLimiter(delay_sec=0.01, clock=lambda: clock[0])
    app = alone(web_app.login, methods=("POST",), logins=Logins("a long classroom passphrase"), limiter=limiter, secure_cookie=True)
    # Twenty guesses at once from one address: one is checked, the others wait for its answer.
    statuses = sorted(r.status_code for r in asyncio.run(call(app, "POST", "/", json={"password": "guess"}, many=20)))
    assert statuses == [401] + [429] * 19, statuses
    for _ in range(LoginLimiter.FREE_FAILURES - 1):
        (wrong,) = asyncio.run(call(app, "POST", "/", json={"password": "guess"}))
        assert wrong.status_code == 401
    (locked,) = asyncio.run(call(app, "POST", "/", json={"password": "a long classroom passphrase"}))
    assert locked.status_code == 429 and int(locked.headers["retry-after"]) == LoginLimiter.LOCK_SEC, "the lock let a password through"
    clock[0] += LoginLimiter.LOCK_SEC + 1
    (right,) = asyncio.run(call(app, "POST", "/", json={"password": "a long classroom passphrase"}))
    assert right.status_code == 200 and "secure" in right.headers["set-cookie"].lower()
    # The count starts again after the right password; a new streak of failures locks for longer each time.
    for _ in range(LoginLimiter.FREE_FAILURES):
        assert asyncio.run(call(app, "POST", "/", json={"password": "guess"}))[0].status_code == 401
    assert limiter.wait("127.0.0.1") == pytest.approx(LoginLimiter.LOCK_SEC)
    clock[0] += LoginLimiter.LOCK_SEC + 1
    assert asyncio.run(call(app, "POST", "/", json={"password": "guess"}))[0].status_code == 401
    assert limiter.wait("127.0.0.1") == pytest.approx(2 * LoginLimiter.LOCK_SEC)


def test_guesses_from_many_addresses_lock_the_login_for_everyone() -> None:
    clock = [1000.0]
    limiter = LoginLimiter(delay_sec=0.0, clock=lambda: clock[0])
    for i in range(LoginLimiter.ROOM_FAILURES):
        assert limiter.admit(f"192.0.2.{i}") == 0
        limiter.failed(f"192.0.2.{i}")
    assert limiter.admit("198.51.100.7") > 0, "a fresh address could still guess after a spread-out attack"
    clock[0] += LoginLimiter.LOCK_SEC + 1
    assert limiter.admit("198.51.100.7") == 0


@pytest.mark.parametrize("host, password, mode, extra, field", [
    ("0.0.0.0", "short-one", 0o600, {"tls_cert": "c.pem", "tls_key": "k.pem"}, "dashboard.password_file"),
    ("0.0.0.0", "changeme-changeme", 0o600, {"tls_cert": "c.pem", "tls_key": "k.pem"}, "dashboard.password_file"),
    ("0.0.0.0", "password1234567", 0o600, {"tls_cert": "c.pem", "tls_key": "k.pem"}, "dashboard.password_file"),
    ("0.0.0.0", "1", 0o600, {"tls_cert": "c.pem", "tls_key": "k.pem"}, "dashboard.password_file"),
    ("0.0.0.0", "a long classroom passphrase", 0o644, {"tls_cert": "c.pem", "tls_key": "k.pem"}, "dashboard.password_file"),
    ("0.0.0.0", "a long classroom passphrase", 0o600, {}, "dashboard.tls_cert"),
    ("127.0.0.1", "changeme", 0o600, {"behind_proxy": True}, "dashboard.password_file"),
    ("0.0.0.0", "a long classroom passphrase", 0o600, {"tls_cert": "c.pem", "tls_key": "k.pem"}, None),
    ("10.0.0.5", "a long classroom passphrase", 0o600, {"behind_proxy": True}, None),
    ("127.0.0.1", "1", 0o644, {}, None),  # on loopback any password is the owner's choice
])
def test_beyond_loopback_the_password_is_long_secret_private_and_the_cookie_secure(tmp_path: Path, host, password, mode, extra,
                                                                                 field) -> None:
    secret = tmp_path / "password"
    secret.write_text(password + "\n")
    secret.chmod(mode)
    config = DashboardConfig(host=host, password_file=str(secret), **extra)
    if field is None:
        assert password_for(config) == password
    else:
        with pytest.raises(ConfigError) as refused:
            password_for(config)
        assert refused.value.field == field, refused.value


def test_beyond_loopback_the_environment_password_is_refused(monkeypatch) -> None:
    monkeypatch.setenv("HEEDFUL_DASHBOARD_PASSWORD", "a long classroom passphrase")
    with pytest.raises(ConfigError, match="0600"):
        password_for(DashboardConfig(host="0.0.0.0", tls_cert="c.pem", tls_key="k.pem"))
    assert password_for(DashboardConfig()) == "a long classroom passphrase"


def test_controls_go_through_the_typed_bus_path(router, open_peer) -> None:
    watcher = Bus(open_peer(), "tester", "room-a")
    paused: Inbox[Received] = Inbox()
    watcher.subscribe(topics.QUIZ_PAUSE, paused.put)
    bus = Bus(open_peer(), "dashboard", web_app.BUS_ID, alive=False)
    controls = web_app.Controls(bus)
    time.sleep(0.5)
    controls.pause("room-a", True)
    got = paused.get(5)
    assert got is not None and got.robot_id == "room-a" and got.msg.paused and got.msg.reason == "teacher's dashboard"
    with pytest.raises(TypeError, match="carries EmergencyStop"):
        controls._put(topics.ESTOP, "room-a", m.QuizPause(paused=True, reason="x", t=time.time()))  # noqa: SLF001 - the check is the point
    with pytest.raises(ConfigError):
        controls.pause("room-a/../*", True)
    assert bus.counters.get("published.pause") == 1 and "published.estop" not in bus.counters
    bus.close()


# the server ----------------------------------------------------------------------

def test_a_huge_body_is_refused_before_it_is_read(router, spawn, tmp_path: Path) -> None:
    (tmp_path / "password").write_text("correct horse")
    port = free_port()
    dashboard = spawn("dashboard", "--connect", router, "--port", str(port), "--password-file", str(tmp_path / "password"))
    dashboard.wait_stderr("dashboard on http://127.0.0.1", timeout=30)
    change = {"X-Heedful": "1", "Content-Type": "application/json"}
    big = b'{"password": "' + b"x" * 300_000 + b'"}'
    with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=30) as web:
        stated = web.post("/login", content=big, headers=change)
        assert stated.status_code == 413, stated.text
        chunked = web.post("/login", content=iter([big[i:i + 10_000] for i in range(0, len(big), 10_000)]), headers=change)
        assert chunked.status_code == 413 and "content-length" not in chunked.request.headers, chunked.text
        assert web.post("/login", json={"password": "correct horse"}, headers=change).status_code == 200
    assert dashboard.proc.poll() is None


def test_behind_a_tls_proxy_the_page_asks_a_login_and_sends_a_secure_cookie(router, spawn, tmp_path: Path) -> None:
    secret = tmp_path / "password"
    secret.write_text("a long classroom passphrase\n")
    port = free_port()
    refused = spawn("dashboard", "--connect", router, "--port", str(port), "--password-file", str(secret), "--behind-proxy")
    assert refused.proc.wait(timeout=30) == 2 and any("chmod 600" in line for line in refused.stderr), refused.stderr
    os.chmod(secret, 0o600)
    dashboard = spawn("dashboard", "--connect", router, "--port", str(port), "--password-file", str(secret), "--behind-proxy")
    dashboard.wait_stderr(f"dashboard on http://127.0.0.1:{port}", timeout=30)
    with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=30) as web:
        assert web.get("/api/robots", headers={"Host": "classroom.example"}).status_code == 401
        login = web.post("/login", json={"password": "a long classroom passphrase"}, headers={"X-Heedful": "1"})
        assert login.status_code == 200 and "secure" in login.headers["set-cookie"].lower()


def test_beyond_loopback_the_dashboard_refuses_to_start_without_a_password(spawn) -> None:
    dashboard = spawn("dashboard", "--host", "0.0.0.0", "--port", str(free_port()))
    assert dashboard.proc.wait(timeout=30) == 2
    assert any("dashboard.password_file" in line for line in dashboard.stderr), dashboard.stderr


def test_sessions_behind_a_login_list_report_export_and_delete_with_confirmation(router, spawn, heedful_env, tmp_path: Path) -> None:
    store = SessionStore(Path(heedful_env["HEEDFUL_DATA"]) / "sessions")
    record_session(store, "s-00aa0001", "room-a", time.time() - 3600, right=3, wrong=1)
    record_session(store, "s-00bb0002", "room-b", time.time() - 60, right=1, wrong=2)
    (tmp_path / "password").write_text("correct horse\n")
    port = free_port()
    dashboard = spawn("dashboard", "--connect", router, "--port", str(port), "--password-file", str(tmp_path / "password"))
    dashboard.wait_stderr("dashboard on http://127.0.0.1", timeout=30)
    change = {"X-Heedful": "1"}
    with httpx.Client(base_url=f"http://127.0.0.1:{port}", timeout=60) as web:
        assert web.get("/api/sessions").status_code == 401
        assert web.get("/").headers["location"] == "/login"
        assert web.post("/login", json={"password": "wrong"}, headers=change).status_code == 401
        assert web.post("/login", json={"password": "correct horse"}).status_code == 403, "a change without the header went through"
        assert web.post("/login", json={"password": "correct horse"}, headers=change).status_code == 200
        lines = web.get("/api/sessions").json()
        assert [(s["session_id"], s["robot_id"], s["triggers"], s["correct"], s["answered"], s["finished"]) for s in lines] == [
            ("s-00bb0002", "room-b", 2, 1, 3, True), ("s-00aa0001", "room-a", 2, 3, 4, True)]
        assert lines[0]["length_sec"] == pytest.approx(95.0)
        report = web.get("/sessions/s-00aa0001/report")
        assert report.status_code == 200 and "<img" in report.text and "4 questions: 3 right, 1 wrong" in report.text
        exported = web.get("/sessions/s-00aa0001/export")
        assert "attachment" in exported.headers["content-disposition"] and exported.json()["session_id"] == "s-00aa0001"
        assert web.get("/sessions/s-0000dead/export").status_code == 404
        assert web.get("/sessions/not-an-id/report").status_code == 400
        assert web.request("DELETE", "/api/sessions/s-00aa0001", json={"confirm": "s-00aa0001"}).status_code == 403
        assert web.request("DELETE", "/api/sessions/s-00aa0001", json={"confirm": "s-00bb0002"}, headers=change).status_code == 400
        assert store.ids() == ["s-00aa0001", "s-00bb0002"]
        assert web.request("DELETE", "/api/sessions/s-00aa0001", json={"confirm": "s-00aa0001"}, headers=change).status_code == 200
        assert store.ids() == ["s-00bb0002"] and [s["session_id"] for s in web.get("/api/sessions").json()] == ["s-00bb0002"]
        assert web.post("/api/robots/room-a/pause", json={"paused": True}, headers=change).status_code == 404, "a robot never seen"
    assert dashboard.stop() == 0


def test_over_https_the_page_asks_a_login_and_its_cookie_is_secure(router, spawn, tmp_path: Path) -> None:
    need_tool("openssl")
    make_certificates(tmp_path)
    (tmp_path / "password").write_text("correct horse")
    port = free_port()
    dashboard = spawn("dashboard", "--connect", router, "--port", str(port), "--password-file", str(tmp_path / "password"),
                      "--tls-cert", str(tmp_path / "router.pem"), "--tls-key", str(tmp_path / "router-key.pem"))
    dashboard.wait_stderr(f"dashboard on https://127.0.0.1:{port}", timeout=30)
    with httpx.Client(
        base_url=f"https://127.0.0.1:{port}", verify=ssl.create_default_context(cafile=str(tmp_path / "ca.pem")), timeout=30
    ) as web:
        assert web.get("/api/robots").status_code == 401
        login = web.post("/login", json={"password": "correct horse"}, headers={"X-Heedful": "1"})
        cookie = login.headers["set-cookie"].lower()
        assert login.status_code == 200 and "secure" in cookie and "httponly" in cookie and "samesite=strict" in cookie
        assert web.get("/api/robots").json()["robots"] == []


# the done-when test: two robots, a browser -------------------------------------

def card_js(robot: str, expression: str) -> str:
    """A JavaScript expression on one robot's card (``c``), ``null`` while there is none.

    ``shown(selector)``: whether that part of the card is on screen (laid out, not hidden).
    """
    return (f"(() => {{ const c = document.querySelector('[data-robot=\"{robot}\"]'); "
            f"const shown = (s) => c.querySelector(s).getClientRects().length > 0; return c ? {expression} : null; }})()")


def test_two_robots_live_in_chromium_trigger_within_two_seconds_and_pause_only_one(router, open_peer, spawn, heedful_env,
                                                                                  tmp_path: Path) -> None:
    need_tool("chromium", "chromium-browser")
    store = SessionStore(Path(heedful_env["HEEDFUL_DATA"]) / "sessions")
    record_session(store, "s-00cc0003", "room-a", time.time() - 7200, right=4, wrong=1)
    procs = {}
    # No no-answer trigger while the page is checked: on a slow machine it would come first and keep the robot busy.
    (tmp_path / "host.toml").write_text("[engagement]\nno_answer_sec = 600.0\n")
    for robot in ROBOTS:
        for service in ("quiz", "engagement", "marty"):
            extra = ("--questions", "5", "--seed", "3") if service == "quiz" else ("--sim",) if service == "marty" else (
                "--config", str(tmp_path / "host.toml"))
            procs[robot, service] = spawn(service, "--connect", router, "--robot-id", robot, *extra)
    port = free_port()
    dashboard = spawn("dashboard", "--connect", router, "--port", str(port))
    watcher = Bus(open_peer(), "tester", "room-a")
    seen: dict[str, Inbox[Received]] = {name: Inbox() for name in ("trigger", "context", "result", "estop")}
    for name, topic in (("trigger", topics.TRIGGER), ("context", topics.QUIZ_CONTEXT), ("result", topics.RESULT), ("estop", topics.ESTOP)):
        watcher.subscribe(topic, seen[name].put, every_robot=True)
    cameras = {robot: Bus(open_peer(), "sensing", robot).publisher(topics.OBSERVATION) for robot in ROBOTS}
    typed = {robot: Bus(open_peer(), "tester", robot).publisher(topics.TYPED_ANSWER) for robot in ROBOTS}
    for (robot, service), proc in procs.items():
        proc.wait_stderr(f"{service} ready for robot {robot}", timeout=60)
    dashboard.wait_stderr("dashboard on http://127.0.0.1", timeout=30)
    looking_away = {robot: False for robot in ROBOTS}
    filming = threading.Event()

    def film() -> None:
        """Each child's observations, at a camera's pace, until the test ends."""
        while not filming.wait(0.25):
            for robot, camera in cameras.items():
                away = looking_away[robot]
                camera.put(observation(gaze_on_robot=0.1 if away else 0.9, head_yaw_deg=50.0 if away else 3.0, window_end=time.time()))

    threading.Thread(target=film, daemon=True).start()
    latest: dict[str, m.QuizContext] = {}

    def drain_contexts() -> None:
        while (item := seen["context"].get(0)) is not None:
            latest[item.robot_id] = item.msg

    with Browser(tmp_path / "chromium") as page, contextlib.ExitStack() as cleanup:
        cleanup.callback(filming.set)
        page.open(f"http://127.0.0.1:{port}/")
        # 1. Both cards appear, connected, each with its quiz.
        wait_for(lambda: page.js("[...document.querySelectorAll('[data-robot]')].filter(c => "
                                           "c.querySelector('.link').textContent === 'connected' && "
                                           "c.querySelector('.question').textContent).length") == 2,
                 timeout=30, what="both robots' cards, connected, with a question")
        assert page.js("[...document.querySelectorAll('[data-robot]')].map(c => c.dataset.robot)") == list(ROBOTS)
        # A gateway whose model server is down says so on the page (and makes no card); gone, the page says that.
        gateway = Bus(open_peer(), "gateway", "gpu-host")
        gateway.ready()  # a gateway holds its liveliness token; the page counts gateways by their tokens
        status = gateway.publisher(topics.GATEWAY_STATUS)
        # Put again while waiting, as a gateway repeats its status: the first put of a session just
        # opened can go before the router has its route to the dashboard (lost in 2 of 4 runs under load).
        wait_for(lambda: status.put(degraded(t=time.time())) or page.js("document.getElementById('gateway').textContent").startswith(
            "The model server behind gateway gpu-host is down (connection refused)"), timeout=15,
            what="the gateway's health on the page")
        assert page.js("document.querySelectorAll('[data-robot]').length") == 2
        gateway.close()
        wait_for(lambda: page.js("document.getElementById('gateway').textContent").startswith("The model server (gateway) is not running"),
                 timeout=10, what="the page saying the gateway is gone")
        assert page.js(card_js("room-a", "c.querySelector('.quiz-where').textContent")).startswith("Question 1 · level 1")

        # 2. A trigger on room-a shows on room-a's card within 2 s of reaching the bus.
        while seen["trigger"].get(0) is not None:
            pass  # triggers before now (none expected) are not the one measured
        looking_away["room-a"] = True
        fired = wait_for(lambda: (lambda i: i if i and i.robot_id == "room-a" and i.msg.type == "head_turned" else None)(
            seen["trigger"].get(0.2)), timeout=20, what="room-a's head_turned trigger on the bus")
        on_bus = time.monotonic()
        wait_for(lambda: page.js(card_js("room-a", "c.querySelector('.trigger').dataset.triggerId")) == fired.msg.id,
                 timeout=2.0, what="the trigger on room-a's card")
        shown_after = time.monotonic() - on_bus
        print(f"trigger on the card {shown_after:.2f} s after it reached the test's subscriber")
        assert page.js(card_js("room-b", "c.querySelector('.trigger').dataset.triggerId")) != fired.msg.id
        # No gateway runs: the robot says a pre-written phrase, and the card marks it.
        wait_for(lambda: page.js(card_js("room-a", "shown('.fallback-badge')")), timeout=15,
                 what="the fallback mark on room-a's card")
        looking_away["room-a"] = False
        said = page.js(card_js("room-a", "c.querySelector('.said').textContent"))
        assert said.strip("“”") in PHRASES["head_turned"]

        # 3. Pause on room-a pauses room-a's quiz only.
        page.js(card_js("room-a", "c.querySelector('button.pause').click()"))
        wait_for(lambda: drain_contexts() or (latest.get("room-a") and latest["room-a"].paused), timeout=10, what="room-a's quiz paused")
        wait_for(lambda: page.js(card_js("room-a", "shown('.paused-badge') && "
                                                   "c.querySelector('button.pause').textContent === 'Resume quiz'")),
                 timeout=5, what="room-a's card saying paused")
        wait_for(lambda: drain_contexts() or all(latest.get(r) and latest[r].state == "waiting" for r in ROBOTS), timeout=20,
                 what="both quizzes waiting for an answer")
        assert latest["room-a"].spoken_at is None, "a paused quiz still runs the no-answer clock"
        assert not latest["room-b"].paused and page.js(card_js("room-b", "!shown('.paused-badge')"))
        for robot in ROBOTS:
            typed[robot].put(m.TypedAnswer(text=latest[robot].accepted_answers[0], t=time.time()))
        result = wait_for(lambda: seen["result"].get(0.2), timeout=15, what="an answer judged")
        assert result.robot_id == "room-b", "the paused robot judged an answer"
        # The child's words on room-b's card, while its session runs.
        answer = latest["room-b"].accepted_answers[0]
        wait_for(lambda: page.js(card_js("room-b", "shown('.words-line') && c.querySelector('.words').textContent")) == f"“{answer}”",
                 timeout=5, what="the child's words on room-b's card")
        assert page.js(card_js("room-b", "c.querySelector('.words-kind').textContent")).startswith("answer (typed)")
        assert seen["result"].get(1.5) is None, "the paused robot judged an answer"

        # 4. The emergency stop reaches room-b's motors and only them.
        page.js(card_js("room-b", "c.querySelector('button.estop').click()"))
        stop = wait_for(lambda: seen["estop"].get(0.2), timeout=10, what="the emergency stop on the bus")
        assert stop.robot_id == "room-b" and stop.msg.engaged
        procs["room-b", "marty"].wait_stderr("emergency stop: teacher's dashboard", timeout=10)
        assert not any("emergency stop" in line for line in procs["room-a", "marty"].stderr)
        wait_for(
            lambda: page.js(card_js("room-b", "shown('.stopped-note') && c.querySelector('button.estop').textContent")) == "Release motors",
            timeout=5,
            what="room-b's card saying its motors are stopped",
        )

        # 5. A service of room-b stops: its card warns.
        procs["room-b", "engagement"].stop()
        wait_for(
            lambda: (
                page.js(card_js("room-b", "shown('.down-warning') && c.querySelector('.down-warning').textContent"))
                == "Not running: engagement"
            ),
            timeout=10,
            what="the warning on room-b's card",
        )
        # Services the robot should run and never started are flagged too, once the others had time to start.
        wait_for(lambda: page.js(card_js("room-b", "shown('.missing-warning') && c.querySelector('.missing-warning').textContent"))
                 == "Never started: voice (speech-out), listening (speech-in), recording (logger)", timeout=20,
                 what="the never-started warning on room-b's card")
        OUTPUT.mkdir(exist_ok=True)
        shot = page.screenshot(OUTPUT / "dashboard.png")
        print(f"screenshot: {shot}")
        assert shot.stat().st_size > 30_000

        # 6. Resume: room-a's quiz carries on and judges the answer.
        page.js(card_js("room-a", "c.querySelector('button.pause').click()"))
        wait_for(lambda: drain_contexts() or (latest.get("room-a") and not latest["room-a"].paused and latest["room-a"].spoken_at),
                 timeout=10, what="room-a resumed, its clock running again")
        typed["room-a"].put(m.TypedAnswer(text=latest["room-a"].accepted_answers[0], t=time.time()))
        result = wait_for(lambda: seen["result"].get(0.2), timeout=15, what="room-a's answer judged after resume")
        assert result.robot_id == "room-a" and result.msg.correct

        # 7. The sessions tab: the list, then a delete that asks first.
        page.js("window.location.hash = '#sessions'")
        wait_for(lambda: page.js("document.querySelectorAll('#session-rows tr').length") == 1, timeout=10, what="the sessions list")
        row = page.js("[...document.querySelectorAll('#session-rows tr td')].map(td => td.textContent)")
        assert row[0] == "s-00cc0003" and row[1] == "room-a" and row[3] == "1:35" and row[4] == "2" and row[5] == "4 of 5", row
        page.screenshot(OUTPUT / "dashboard-sessions.png")
        page.js("document.querySelector('#session-rows button.delete').click()")
        assert store.ids() == ["s-00cc0003"], "deleted without asking"
        assert "for good?" in page.js("document.querySelector('#session-rows td.actions').textContent")
        page.js("document.querySelector('#session-rows button.confirm-delete').click()")
        wait_for(lambda: not store.ids() and page.js("document.querySelectorAll('#session-rows tr').length") == 0, timeout=10,
                 what="the session deleted")
    assert dashboard.stop() == 0
