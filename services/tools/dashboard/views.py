"""What the page shows of the classroom, as plain data: a card per robot.

Pure functions of the classroom's state, so a test can check what a teacher
would read without a browser. The page puts every string in with
``textContent``: nothing here is markup.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..classroom import SERVICES, Classroom, Robot

#: A robot's services start within seconds of each other: one still missing after this has not started.
EXPECT_GRACE_SEC = 15.0


@dataclass(frozen=True)
class Words:
    """The child's last words a robot heard: an answer the quiz understood, or a question."""

    text: str
    #: "answer (speech)", "answer (typed)" or "question".
    kind: str
    session_id: str
    t: float


def _words(words: Words | None, session_id: str | None) -> dict[str, Any] | None:
    # Only the running session's words: a card never shows the last child's.
    if words is None or session_id is None or words.session_id != session_id:
        return None
    return {"text": words.text, "kind": words.kind, "t": words.t}


def card(robot_id: str, robot: Robot, *, stopped: bool | None = None, expected: Sequence[str] = SERVICES,
         first_seen: float | None = None, words: Words | None = None) -> dict[str, Any]:
    """One robot's card.

    ``stopped``: the last emergency stop this page sent it (None: none);
    ``expected``: the services it should run, each listed in ``missing``
    while it has never been up (the page warns once the robot has been seen
    for :data:`EXPECT_GRACE_SEC`, from ``first_seen``); ``words``: the child's
    last words, shown while their session runs.
    """
    obs = robot.observation
    ctx = robot.context
    return {
        "id": robot_id,
        "connected": robot.connected,
        "services": [s for s in SERVICES if s in robot.alive] + sorted(robot.alive - set(SERVICES)),
        "down": robot.down,
        "missing": [s for s in expected if s not in robot.seen],
        "first_seen": first_seen,
        "grace_sec": EXPECT_GRACE_SEC,
        "words": _words(words, ctx.session_id if ctx is not None else None),
        "now": None if obs is None else {
            "t": obs.window_end, "face": obs.face_detected, "gaze": round(obs.gaze_on_robot, 3),
            "hand": obs.hand_raised, "hand_side": obs.hand_raise_side, "still_sec": round(obs.no_movement_sec, 1),
        },
        # Oldest first: [time, gaze, face seen, hand up, seconds without moving].
        "strip": [[round(o.window_end, 2), round(o.gaze_on_robot, 3), o.face_detected, o.hand_raised, round(o.no_movement_sec, 1)]
                  for o in robot.strip],
        "quiz": None if ctx is None else {
            "state": ctx.state, "paused": ctx.paused, "question": ctx.question, "level": ctx.level,
            "number": ctx.number or None,
            "correct": ctx.correct, "answered": ctx.answered, "session_id": ctx.session_id,
        },
        "trigger": None if robot.trigger is None else {
            "id": robot.trigger.id, "type": robot.trigger.type, "t": robot.trigger.t,
        },
        "said": None if robot.said is None else {
            "text": robot.said.text, "fallback": robot.said.fallback, "reason": robot.said.reason,
            "trigger_id": robot.said.trigger_id, "t": robot.said.t,
        },
        "robot": None if robot.status is None else {
            "connection": robot.status.connection, "battery": robot.status.battery,
        },
        "stopped": stopped,
        # What the child spoke of, never their words (those are in the session record).
        "alerts": [{"id": a.id, "concern": a.concern, "raised_at": a.raised_at}
                   for a in sorted(robot.alerts.values(), key=lambda a: a.raised_at)],
        "errors": robot.errors,
    }


def _gateway(gateway_id: str, status: Any) -> dict[str, Any]:
    """One gateway's health as the page shows it."""
    return {
        "id": gateway_id, "state": status.state, "t": status.t,
        "backends": [{"id": b.backend_id, "model": b.model, "up": b.up, "detail": b.detail, "since": b.since,
                      "busy": b.busy, "waiting": b.waiting} for b in status.backends],
    }


def changes(room: Classroom, since: int, *, now: float, stopped: dict[str, bool] | None = None,
            first_seen: dict[str, float] | None = None, words: dict[str, Words] | None = None,
            expected: Sequence[str] = SERVICES, expected_by_robot: dict[str, Sequence[str]] | None = None) -> dict[str, Any]:
    """The cards that changed after version ``since`` (every card for ``since < 0``)."""
    stopped, first_seen, words, by_robot = stopped or {}, first_seen or {}, words or {}, expected_by_robot or {}
    return {
        "version": room.version,
        "now": now,
        "gateways": sorted(room.gateways),
        # The health of each gateway that is up: "serving", "starting", "degraded" (its model server is down) or "draining".
        "gateway_status": [_gateway(gid, room.gateway_status[gid]) for gid in sorted(room.gateways) if gid in room.gateway_status],
        "robots": [card(rid, robot, stopped=stopped.get(rid), expected=by_robot.get(rid, expected), first_seen=first_seen.get(rid),
                        words=words.get(rid))
                   for rid, robot in sorted(room.robots.items()) if since < 0 or robot.version > since],
    }

