"""The teacher's classroom page: live cards, controls, sessions, the login."""

from __future__ import annotations

import contextlib
import shutil
import ssl
import threading
import time
from pathlib import Path

import httpx
import msgspec
import pytest

from heedful.services.logger.recorder import Recorder
from heedful.services.tools.classroom import Alive, Classroom, Seen
from heedful.services.tools.dashboard.views import card
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received, free_port
from heedful.shared.fallbacks import PHRASES
from heedful.shared.sessions import SessionStore

from .browser import Browser, chromium_path
from .conftest import REPO, wait_for
from .test_deploy import make_certificates
from .samples import context, observation, trigger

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


# the server ----------------------------------------------------------------------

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


@pytest.mark.skipif(shutil.which("openssl") is None, reason="openssl is not installed")
def test_over_https_the_page_asks_a_login_and_its_cookie_is_secure(router, spawn, tmp_path: Path) -> None:
    make_certificates(tmp_path)
    (tmp_path / "password").write_text("correct horse")
    port = free_port()
    dashboard = spawn("dashboard", "--connect", router, "--port", str(port), "--password-file", str(tmp_path / "password"),
                      "--tls-cert", str(tmp_path / "router.pem"), "--tls-key", str(tmp_path / "router-key.pem"))
    dashboard.wait_stderr(f"dashboard on https://127.0.0.1:{port}", timeout=30)
    with httpx.Client(base_url=f"https://127.0.0.1:{port}", verify=ssl.create_default_context(cafile=str(tmp_path / "ca.pem")), timeout=30) as web:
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


@pytest.mark.skipif(chromium_path() is None, reason="chromium is not installed (./run setup installs it as root)")
def test_two_robots_live_in_chromium_trigger_within_two_seconds_and_pause_only_one(router, open_peer, spawn, heedful_env,
                                                                                  tmp_path: Path) -> None:
    store = SessionStore(Path(heedful_env["HEEDFUL_DATA"]) / "sessions")
    record_session(store, "s-00cc0003", "room-a", time.time() - 7200, right=4, wrong=1)
    procs = {}
    for robot in ROBOTS:
        for service in ("quiz", "engagement", "marty"):
            extra = ("--questions", "5", "--seed", "3") if service == "quiz" else ("--sim",) if service == "marty" else ()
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
        assert seen["result"].get(1.5) is None, "the paused robot judged an answer"

        # 4. The emergency stop reaches room-b's motors and only them.
        page.js(card_js("room-b", "c.querySelector('button.estop').click()"))
        stop = wait_for(lambda: seen["estop"].get(0.2), timeout=10, what="the emergency stop on the bus")
        assert stop.robot_id == "room-b" and stop.msg.engaged
        procs["room-b", "marty"].wait_stderr("emergency stop: teacher's dashboard", timeout=10)
        assert not any("emergency stop" in line for line in procs["room-a", "marty"].stderr)
        wait_for(lambda: page.js(card_js("room-b", "shown('.stopped-note') && c.querySelector('button.estop').textContent")) == "Release motors", timeout=5,
                 what="room-b's card saying its motors are stopped")

        # 5. A service of room-b stops: its card warns.
        procs["room-b", "engagement"].stop()
        wait_for(lambda: page.js(card_js("room-b", "shown('.down-warning') && c.querySelector('.down-warning').textContent")) == "Not running: engagement",
                 timeout=10, what="the warning on room-b's card")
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
        assert row[0] == "room-a" and row[2] == "1:35" and row[3] == "2" and row[4] == "4 of 5", row
        page.screenshot(OUTPUT / "dashboard-sessions.png")
        page.js("document.querySelector('#session-rows button.delete').click()")
        assert store.ids() == ["s-00cc0003"], "deleted without asking"
        assert "for good?" in page.js("document.querySelector('#session-rows td.actions').textContent")
        page.js("document.querySelector('#session-rows button.confirm-delete').click()")
        wait_for(lambda: not store.ids() and page.js("document.querySelectorAll('#session-rows tr').length") == 0, timeout=10,
                 what="the session deleted")
    assert dashboard.stop() == 0
