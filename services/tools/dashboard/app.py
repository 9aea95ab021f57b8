"""The dashboard's web application (Starlette): the page, its live feed, the
teacher's controls and the recorded sessions.

Zenoh callbacks hand each event to the event loop (``call_soon_threadsafe``,
which never blocks); the loop applies it to the :class:`Live` classroom and
wakes the live feeds, which push what changed as Server-Sent Events.

Every handler is a module-level function that reads what it needs from
``request.app.state`` (Starlette's pattern), so a test can build an app with
only that state and call one handler:

=================  =====================================================
``live``           :class:`Live`, the classroom as the page sees it
``controls``       :class:`Controls`, set while the app runs (lifespan)
``store``          the :class:`SessionStore` of recorded sessions
``logins``         :class:`~.guard.Logins`, the password and its cookies
``limiter``        :class:`~.guard.LoginLimiter`, wrong passwords slowed
``secure_cookie``  the login cookie is ``Secure`` (HTTPS or a TLS proxy)
``voice_dir``      speech-out's voice files, deleted with their session
``report_lock``    one report drawn at a time (pyplot is not thread-safe)
``session``        the Zenoh session, ``robot`` the robots watched
=================  =====================================================
"""

from __future__ import annotations

import asyncio
import collections
import contextlib
import logging
import threading
import time
from collections.abc import AsyncIterator, Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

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
from heedful.shared.bus import Bus, Publisher
from heedful.shared.errors import ConfigError
from heedful.shared.sessions import SessionStore

from ..classroom import SERVICES, Alive, Classroom, Seen, watch
from .guard import COOKIE, MAX_BODY, SESSION_SEC, Guard, LoginLimiter, Logins, retry_after
from .views import Words, changes

log = logging.getLogger(__name__)
STATIC = Path(__file__).parent / "static"
#: A burst of messages (a trigger, its response, the context) goes out as one push.
GATHER_SEC = 0.1
#: A comment line this often keeps proxies and the browser from closing a quiet feed.
KEEPALIVE_SEC = 15.0
#: The dashboard's own id on the bus (its info queryable and its counters); it is no robot.
BUS_ID = "dashboard"


class Live:
    """The classroom as the page sees it; used on the event loop only.

    ``expected`` is the services every robot should run (``expected_by_robot``
    overrides it for one robot): a robot missing one is flagged from the
    start, not only once the service was seen and stopped.
    """

    def __init__(self, expected: Iterable[str] = SERVICES, expected_by_robot: dict[str, list[str]] | None = None) -> None:
        self.classroom = Classroom()
        self.expected = tuple(expected)
        self.expected_by_robot = {robot: tuple(services) for robot, services in (expected_by_robot or {}).items()}
        #: The last emergency stop this page sent each robot (engaged or released).
        self.stopped: dict[str, bool] = {}
        #: When each robot was first seen (wall clock), for the grace before "never started".
        self.first_seen: dict[str, float] = {}
        #: The child's last words each robot heard (an answer or a question), with their session.
        self.words: dict[str, Words] = {}
        self._wake = asyncio.Event()

    def apply(self, event: Seen | Alive, now: float | None = None) -> None:
        """Take one bus event and wake the feeds."""
        self.first_seen.setdefault(event.robot_id, time.time() if now is None else now)
        self.classroom.apply(event)
        match event:
            case Seen(robot_id=robot_id, msg=m.AnswerHeard(text=text, session_id=session_id, source=source, t=t)):
                self.words[robot_id] = Words(text=text, kind=f"answer ({source})", session_id=session_id, t=t)
                self.classroom.touch(robot_id)
            case Seen(robot_id=robot_id, msg=m.QuestionRequest(utterance=text, quiz=quiz, t=t)):
                self.words[robot_id] = Words(text=text, kind="question", session_id=quiz.session_id, t=t)
                self.classroom.touch(robot_id)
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
        return changes(self.classroom, since, now=time.time(), stopped=self.stopped, first_seen=self.first_seen,
                       words=self.words, expected=self.expected, expected_by_robot=self.expected_by_robot)


class Controls:
    """Sends the teacher's pause, resume and emergency stop as the typed messages the services obey.

    Each goes through a typed :class:`~heedful.shared.bus.Publisher` (the
    dashboard's :class:`~heedful.shared.bus.Bus`), which refuses a message of
    the wrong type for its key and counts what was sent.
    """

    #: Publishers kept per (key); the oldest robot's is undeclared past this.
    KEPT = 256

    def __init__(self, bus: Bus) -> None:
        self.bus = bus
        self._publishers: collections.OrderedDict[str, Publisher[Any]] = collections.OrderedDict()

    def pause(self, robot_id: str, paused: bool) -> None:
        """Pause (or resume) one robot's quiz."""
        self._put(topics.QUIZ_PAUSE, robot_id, m.QuizPause(paused=paused, reason="teacher's dashboard", t=time.time()))

    def clear_alert(self, robot_id: str, alert_id: str) -> None:
        """A teacher has seen to the child: the robot's safeguarding alert ("" every one) is cleared (issue 27)."""
        self._put(topics.ALERT_CLEAR, robot_id, m.AlertClear(alert_id=alert_id, cleared_by="teacher's dashboard", t=time.time()))

    def estop(self, robot_id: str, engaged: bool) -> None:
        """Stop (or release) one robot's motors."""
        self._put(topics.ESTOP, robot_id, m.EmergencyStop(engaged=engaged, reason="teacher's dashboard", t=time.time()))

    def _put(self, topic: topics.Topic[Any], robot_id: str, msg: m.Message) -> None:
        key = topic.key(topics.check_robot_id(robot_id))
        publisher = self._publishers.pop(key, None) or self.bus.publisher(topic, robot_id)
        self._publishers[key] = publisher
        while len(self._publishers) > self.KEPT:
            self._publishers.popitem(last=False)[1].undeclare()
        publisher.put(msg)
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


class BadRequest(Exception):
    """A request body that is not what the endpoint takes."""


class UnknownRobot(Exception):
    """A control for a robot the page has not seen on the bus."""


def _problem(status: int, text: str, headers: dict[str, str] | None = None) -> JSONResponse:
    return JSONResponse({"error": text}, status_code=status, headers=headers)


async def _body(request: Request, type_: type) -> Any:
    try:
        return msgspec.json.decode(await request.body(), type=type_)
    except (msgspec.ValidationError, msgspec.DecodeError) as exc:
        raise BadRequest(str(exc)) from exc


# the bus, while the app runs ----------------------------------------------------

@contextlib.asynccontextmanager
async def lifespan(app: Starlette) -> AsyncIterator[None]:
    """Subscribe to the classroom and open the controls' bus; undo both at the end."""
    loop = asyncio.get_running_loop()
    state = app.state
    live: Live = state.live

    def deliver(event: Seen | Alive) -> None:  # on a Zenoh thread: hand over, never block
        with contextlib.suppress(RuntimeError):  # the loop closed under a last sample at shutdown
            loop.call_soon_threadsafe(live.apply, event)

    bus = Bus(state.session, "dashboard", BUS_ID, alive=False)
    state.controls = Controls(bus)
    subscriptions = watch(state.session, deliver, state.robot)
    try:
        yield
    finally:
        for subscription in subscriptions:
            with contextlib.suppress(zenoh.ZError):
                subscription.undeclare()
        bus.close()


# pages and the login --------------------------------------------------------------

async def page(_request: Request) -> Response:
    """The classroom page."""
    return FileResponse(STATIC / "index.html")


async def login_page(_request: Request) -> Response:
    """The login form."""
    return FileResponse(STATIC / "login.html")


async def login(request: Request) -> Response:
    """Check a password: a cookie for the right one; wrong ones slowed, then locked out (429)."""
    limiter: LoginLimiter = request.app.state.limiter
    client = request.client.host if request.client else ""
    wait = limiter.admit(client)
    if wait > 0:
        return _problem(429, f"too many wrong passwords: try again in {retry_after(wait)} s", {"Retry-After": retry_after(wait)})
    try:
        password = (await _body(request, LoginBody)).password
    except BadRequest:
        limiter.failed(client)
        raise
    token = request.app.state.logins.open(password)
    if token is None:
        try:
            await asyncio.sleep(limiter.delay_sec)
        finally:  # counted also when the guesser hangs up before the answer
            limiter.failed(client)
        log.warning("wrong dashboard password from %s", client)
        return _problem(401, "wrong password")
    limiter.succeeded(client)
    response = JSONResponse({"ok": True})
    response.set_cookie(COOKIE, token, max_age=SESSION_SEC, httponly=True, samesite="strict", secure=request.app.state.secure_cookie)
    return response


async def logout(request: Request) -> Response:
    """End this browser's login."""
    request.app.state.logins.close(request.cookies.get(COOKIE))
    response = JSONResponse({"ok": True})
    response.delete_cookie(COOKIE)
    return response


# the live classroom ------------------------------------------------------------------

async def robots(request: Request) -> Response:
    """Every card, once."""
    return JSONResponse(request.app.state.live.view())


async def events(request: Request) -> Response:
    """The live feed: every card, then what changed, as Server-Sent Events."""
    live: Live = request.app.state.live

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


def _known_robot(request: Request) -> str:
    robot_id = request.path_params["robot_id"]
    if robot_id not in request.app.state.live.classroom.robots:
        raise UnknownRobot(f"no robot {robot_id!r} on the bus")
    return robot_id


async def pause(request: Request) -> Response:
    """Pause or resume one robot's quiz."""
    robot_id = _known_robot(request)
    body: PauseBody = await _body(request, PauseBody)
    request.app.state.controls.pause(robot_id, body.paused)
    return JSONResponse({"sent": True}, status_code=202)


async def clear_alert(request: Request) -> Response:
    """Clear one robot's safeguarding alert (issue 27)."""
    robot_id = _known_robot(request)
    body: ClearBody = await _body(request, ClearBody)
    request.app.state.controls.clear_alert(robot_id, body.alert_id)
    return JSONResponse({"sent": True}, status_code=202)


async def estop(request: Request) -> Response:
    """Stop or release one robot's motors."""
    robot_id = _known_robot(request)
    body: StopBody = await _body(request, StopBody)
    request.app.state.controls.estop(robot_id, body.engaged)
    request.app.state.live.sent_stop(robot_id, body.engaged)
    return JSONResponse({"sent": True}, status_code=202)


# recorded sessions ---------------------------------------------------------------

async def sessions(request: Request) -> Response:
    """The recorded sessions, newest first."""
    store: SessionStore = request.app.state.store

    def lines() -> list[dict[str, Any]]:
        found = [store.summary(session_id) for session_id in store.ids()]
        return [msgspec.to_builtins(s) for s in sorted(found, key=lambda s: -s.started_at)]

    return JSONResponse(await asyncio.to_thread(lines))


def _recorded(request: Request) -> str:
    """The path's session id, if such a session is on disk (a bad id raises ``ValueError``)."""
    session_id = request.path_params["session_id"]
    if not request.app.state.store.folder(session_id).is_dir():
        raise FileNotFoundError(session_id)
    return session_id


async def report(request: Request) -> Response:
    """One session's HTML report, drawn now."""
    from ..report.render import render

    session_id = _recorded(request)
    state = request.app.state

    def write() -> Path:
        with state.report_lock:
            return render(session_id, state.store)

    return FileResponse(await asyncio.to_thread(write), media_type="text/html")


async def export(request: Request) -> Response:
    """One session's records as a JSON download."""
    session_id = _recorded(request)
    document = await asyncio.to_thread(request.app.state.store.document, session_id)
    return Response(msgspec.json.format(msgspec.json.encode(document), indent=1), media_type="application/json",
                    headers={"Content-Disposition": f'attachment; filename="{session_id}.json"'})


async def delete(request: Request) -> Response:
    """Delete one session (and its voice files) when the body names it again."""
    session_id = request.path_params["session_id"]
    if (await _body(request, DeleteBody)).confirm != session_id:
        return _problem(400, "the confirmation does not name this session")
    state = request.app.state
    voices = await asyncio.to_thread(state.store.delete, session_id, voice_dir=state.voice_dir)
    log.info("deleted session %s and %d voice files", session_id, voices)
    return JSONResponse({"deleted": session_id, "voice_files": voices})


# errors ------------------------------------------------------------------------------

async def bad_request(_request: Request, exc: Exception) -> Response:
    """A body or an id that is not what the endpoint takes."""
    return _problem(400, str(exc))


async def not_found(_request: Request, exc: Exception) -> Response:
    """A session not on disk."""
    return _problem(404, f"no such session: {exc}")


async def unknown_robot(_request: Request, exc: Exception) -> Response:
    """A control for a robot the page has not seen."""
    return _problem(404, str(exc.args[0]) if exc.args else "no such robot")


ROUTES = [
    Route("/", page),
    Route("/login", login_page, methods=["GET"]),
    Route("/login", login, methods=["POST"]),
    Route("/logout", logout, methods=["POST"]),
    Route("/api/robots", robots),
    Route("/api/events", events),
    Route("/api/robots/{robot_id}/pause", pause, methods=["POST"]),
    Route("/api/robots/{robot_id}/estop", estop, methods=["POST"]),
    Route("/api/robots/{robot_id}/alert/clear", clear_alert, methods=["POST"]),
    Route("/api/sessions", sessions),
    Route("/api/sessions/{session_id}", delete, methods=["DELETE"]),
    Route("/sessions/{session_id}/report", report),
    Route("/sessions/{session_id}/export", export),
    Mount("/static", StaticFiles(directory=STATIC), name="static"),
]
ERRORS: dict[Any, Callable[[Request, Exception], Any]] = {
    BadRequest: bad_request, ConfigError: bad_request, ValueError: bad_request, FileNotFoundError: not_found,
    UnknownRobot: unknown_robot,
}


@dataclass(frozen=True)
class Options:
    """How the app is set up (from ``[dashboard]`` and the command line)."""

    robot: str = "*"
    allowed_hosts: tuple[str, ...] = ("*",)
    secure_cookie: bool = False
    voice_dir: Path | None = None
    expected: tuple[str, ...] = SERVICES
    expected_by_robot: dict[str, list[str]] | None = None
    max_body: int = MAX_BODY


def build(session: zenoh.Session, logins: Logins, *, store: SessionStore | None = None, options: Options | None = None) -> Starlette:
    """The application, subscribed to ``options.robot`` (``*``: every robot) while it runs."""
    options = options or Options()
    middleware = [Middleware(TrustedHostMiddleware, allowed_hosts=list(options.allowed_hosts)),
                  Middleware(Guard, logins=logins, max_body=options.max_body)]
    app = Starlette(routes=ROUTES, middleware=middleware, lifespan=lifespan, exception_handlers=ERRORS)
    state = app.state
    state.session, state.robot = session, options.robot
    state.live = Live(options.expected, options.expected_by_robot)
    state.store = store or SessionStore()
    state.logins, state.limiter = logins, LoginLimiter()
    state.secure_cookie, state.voice_dir = options.secure_cookie, options.voice_dir
    state.report_lock = threading.Lock()
    return app
