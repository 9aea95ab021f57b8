"""The dashboard's web application (Starlette): the page, its live feed, the
teacher's controls and the recorded sessions.

Zenoh callbacks hand each event to the event loop (``call_soon_threadsafe``,
which never blocks); the loop applies it to the :class:`Classroom` and wakes
the live feeds, which push what changed as Server-Sent Events.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import threading
import time
from pathlib import Path
from typing import Any, AsyncIterator, Callable

import msgspec
import zenoh
from starlette.applications import Starlette
from starlette.middleware import Middleware
from starlette.middleware.trustedhost import TrustedHostMiddleware
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response, StreamingResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.errors import ConfigError
from heedful.shared.sessions import SessionStore

from ..classroom import Alive, Classroom, Seen, watch
from .guard import COOKIE, SESSION_SEC, Guard, Logins
from .views import changes

log = logging.getLogger(__name__)
STATIC = Path(__file__).parent / "static"
#: A burst of messages (a trigger, its response, the context) goes out as one push.
GATHER_SEC = 0.1
#: A comment line this often keeps proxies and the browser from closing a quiet feed.
KEEPALIVE_SEC = 15.0


class Live:
    """The classroom as the page sees it; used on the event loop only."""

    def __init__(self) -> None:
        self.classroom = Classroom()
        #: The last emergency stop this page sent each robot (engaged or released).
        self.stopped: dict[str, bool] = {}
        self._wake = asyncio.Event()

    def apply(self, event: Seen | Alive) -> None:
        """Take one bus event and wake the feeds."""
        self.classroom.apply(event)
        self._woken()

    def sent_stop(self, robot_id: str, engaged: bool) -> None:
        """Remember an emergency stop sent from this page, for the card."""
        self.stopped[robot_id] = engaged
        self.classroom.touch(robot_id)
        self._woken()

    def _woken(self) -> None:
        # Each waiter holds the event it awaited; a fresh one serves the next wait.
        self._wake.set()
        self._wake = asyncio.Event()

    async def wait(self, since: int, timeout: float) -> bool:
        """Until something changed after version ``since``; ``False`` after ``timeout``."""
        if self.classroom.version > since:
            return True
        try:
            await asyncio.wait_for(self._wake.wait(), timeout)
        except TimeoutError:
            return False
        return True

    def view(self, since: int = -1) -> dict[str, Any]:
        """The cards changed after ``since`` (all of them for ``-1``)."""
        return changes(self.classroom, since, self.stopped, time.time())


class Controls:
    """Sends the teacher's pause, resume and emergency stop as the typed messages the services obey."""

    def __init__(self, session: zenoh.Session) -> None:
        self.session = session
        self._encoder = msgspec.msgpack.Encoder()

    def pause(self, robot_id: str, paused: bool) -> None:
        """Pause (or resume) one robot's quiz."""
        self._put(topics.QUIZ_PAUSE, robot_id, m.QuizPause(paused=paused, reason="teacher's dashboard", t=time.time()))

    def clear_alert(self, robot_id: str, alert_id: str) -> None:
        """A teacher has seen to the child: the robot's safeguarding alert is cleared (issue 27)."""
        self._put(topics.ALERT_CLEAR, robot_id, m.AlertClear(alert_id=alert_id, cleared_by="teacher's dashboard", t=time.time()))

    def estop(self, robot_id: str, engaged: bool) -> None:
        """Stop (or release) one robot's motors."""
        self._put(topics.ESTOP, robot_id, m.EmergencyStop(engaged=engaged, reason="teacher's dashboard", t=time.time()))

    def _put(self, topic: topics.Topic, robot_id: str, msg: m.Message) -> None:
        self.session.put(topic.key(topics.check_robot_id(robot_id)), self._encoder.encode(msg))
        log.info("sent %s to %s", type(msg).__name__, robot_id)


class PauseBody(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    paused: bool


class ClearBody(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    alert_id: str = ""


class StopBody(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    engaged: bool


class LoginBody(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    password: str


class DeleteBody(msgspec.Struct, frozen=True, forbid_unknown_fields=True):
    #: The session id again: a delete happens only when the page asked for it by name.
    confirm: str


def _problem(status: int, text: str) -> JSONResponse:
    return JSONResponse({"error": text}, status_code=status)


async def _body(request: Request, type_: type) -> Any:
    try:
        return msgspec.json.decode(await request.body(), type=type_)
    except (msgspec.ValidationError, msgspec.DecodeError) as exc:
        raise BadRequest(str(exc)) from exc


class BadRequest(Exception):
    """A request body that is not what the endpoint takes."""


def build(session: zenoh.Session, logins: Logins, *, store: SessionStore | None = None, voice_dir: Path | None = None,
          robot: str = "*", allowed_hosts: list[str] | None = None, secure_cookie: bool = False) -> Starlette:
    """The application, subscribed to ``robot`` (``*``: every robot) while it runs."""
    live = Live()
    controls = Controls(session)
    store = store or SessionStore()
    report_lock = threading.Lock()  # matplotlib's pyplot is not thread-safe

    @contextlib.asynccontextmanager
    async def lifespan(_app: Starlette) -> AsyncIterator[None]:
        loop = asyncio.get_running_loop()

        def deliver(event: Seen | Alive) -> None:  # on a Zenoh thread: hand over, never block
            with contextlib.suppress(RuntimeError):  # the loop closed under a last sample at shutdown
                loop.call_soon_threadsafe(live.apply, event)

        subscriptions = watch(session, deliver, robot)
        try:
            yield
        finally:
            for subscription in subscriptions:
                with contextlib.suppress(zenoh.ZError):
                    subscription.undeclare()

    async def page(_request: Request) -> Response:
        return FileResponse(STATIC / "index.html")

    async def login_page(_request: Request) -> Response:
        return FileResponse(STATIC / "login.html")

    async def login(request: Request) -> Response:
        token = logins.open((await _body(request, LoginBody)).password)
        if token is None:
            await asyncio.sleep(1.0)  # slows guessing down
            return _problem(401, "wrong password")
        response = JSONResponse({"ok": True})
        response.set_cookie(COOKIE, token, max_age=SESSION_SEC, httponly=True, samesite="strict", secure=secure_cookie)
        return response

    async def logout(request: Request) -> Response:
        logins.close(request.cookies.get(COOKIE))
        response = JSONResponse({"ok": True})
        response.delete_cookie(COOKIE)
        return response

    async def robots(_request: Request) -> Response:
        return JSONResponse(live.view())

    async def events(request: Request) -> Response:
        async def feed() -> AsyncIterator[str]:
            view = live.view()
            yield "retry: 2000\n\n"
            while True:
                yield f"data: {msgspec.json.encode(view).decode()}\n\n"
                while not await live.wait(view["version"], KEEPALIVE_SEC):
                    yield ": still here\n\n"
                await asyncio.sleep(GATHER_SEC)
                view = live.view(view["version"])

        return StreamingResponse(feed(), media_type="text/event-stream", headers={"X-Accel-Buffering": "no"})

    def control(send: Callable[[str, Any], None], body_type: type) -> Callable[[Request], Any]:
        async def endpoint(request: Request) -> Response:
            robot_id = request.path_params["robot_id"]
            if robot_id not in live.classroom.robots:
                return _problem(404, f"no robot {robot_id!r} on the bus")
            send(robot_id, await _body(request, body_type))
            return JSONResponse({"sent": True}, status_code=202)
        return endpoint

    def send_pause(robot_id: str, body: PauseBody) -> None:
        controls.pause(robot_id, body.paused)

    def send_clear(robot_id: str, body: ClearBody) -> None:
        controls.clear_alert(robot_id, body.alert_id)

    def send_stop(robot_id: str, body: StopBody) -> None:
        controls.estop(robot_id, body.engaged)
        live.sent_stop(robot_id, body.engaged)

    async def sessions(_request: Request) -> Response:
        def lines() -> list[dict[str, Any]]:
            found = [store.summary(session_id) for session_id in store.ids()]
            return [msgspec.to_builtins(s) for s in sorted(found, key=lambda s: -s.started_at)]
        return JSONResponse(await asyncio.to_thread(lines))

    def recorded(request: Request) -> str:
        """The path's session id, if such a session is on disk (a bad id raises ``ValueError``)."""
        session_id = request.path_params["session_id"]
        if not store.folder(session_id).is_dir():
            raise FileNotFoundError(session_id)
        return session_id

    async def report(request: Request) -> Response:
        from ..report.render import render

        session_id = recorded(request)

        def write() -> Path:
            with report_lock:
                return render(session_id, store)
        return FileResponse(await asyncio.to_thread(write), media_type="text/html")

    async def export(request: Request) -> Response:
        session_id = recorded(request)
        document = await asyncio.to_thread(store.document, session_id)
        return Response(msgspec.json.format(msgspec.json.encode(document), indent=1), media_type="application/json",
                        headers={"Content-Disposition": f'attachment; filename="{session_id}.json"'})

    async def delete(request: Request) -> Response:
        session_id = request.path_params["session_id"]
        if (await _body(request, DeleteBody)).confirm != session_id:
            return _problem(400, "the confirmation does not name this session")
        voices = await asyncio.to_thread(store.delete, session_id, voice_dir=voice_dir)
        log.info("deleted session %s and %d voice files", session_id, voices)
        return JSONResponse({"deleted": session_id, "voice_files": voices})

    async def bad_request(_request: Request, exc: Exception) -> Response:
        return _problem(400, str(exc))

    async def not_found(_request: Request, exc: Exception) -> Response:
        return _problem(404, f"no such session: {exc}")

    routes = [
        Route("/", page),
        Route("/login", login_page, methods=["GET"]),
        Route("/login", login, methods=["POST"]),
        Route("/logout", logout, methods=["POST"]),
        Route("/api/robots", robots),
        Route("/api/events", events),
        Route("/api/robots/{robot_id}/pause", control(send_pause, PauseBody), methods=["POST"]),
        Route("/api/robots/{robot_id}/estop", control(send_stop, StopBody), methods=["POST"]),
        Route("/api/robots/{robot_id}/alert/clear", control(send_clear, ClearBody), methods=["POST"]),
        Route("/api/sessions", sessions),
        Route("/api/sessions/{session_id}", delete, methods=["DELETE"]),
        Route("/sessions/{session_id}/report", report),
        Route("/sessions/{session_id}/export", export),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    middleware = [Middleware(TrustedHostMiddleware, allowed_hosts=allowed_hosts or ["*"]), Middleware(Guard, logins=logins)]
    handlers: dict[Any, Callable] = {BadRequest: bad_request, ConfigError: bad_request, ValueError: bad_request,
                                     FileNotFoundError: not_found}
    return Starlette(routes=routes, middleware=middleware, lifespan=lifespan, exception_handlers=handlers)
