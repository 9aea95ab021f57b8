"""What the page shows of the classroom, as plain data: a card per robot.

Pure functions of the classroom's state, so a test can check what a teacher
would read without a browser. The page puts every string in with
``textContent``: nothing here is markup.
"""

from __future__ import annotations

from typing import Any

from ..classroom import SERVICES, Classroom, Robot


def card(robot_id: str, robot: Robot, *, stopped: bool | None = None) -> dict[str, Any]:
    """One robot's card. ``stopped``: the last emergency stop this page sent it (None: none)."""
    obs = robot.observation
    ctx = robot.context
    return {
        "id": robot_id,
        "connected": robot.connected,
        "services": [s for s in SERVICES if s in robot.alive] + sorted(robot.alive - set(SERVICES)),
        "down": robot.down,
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
        "alerts": [{"id": a.id, "concern": a.concern, "raised_at": a.raised_at} for a in sorted(robot.alerts.values(), key=lambda a: a.raised_at)],
        "errors": robot.errors,
    }


def changes(room: Classroom, since: int, stopped: dict[str, bool], now: float) -> dict[str, Any]:
    """The cards that changed after version ``since`` (every card for ``since < 0``)."""
    return {
        "version": room.version,
        "now": now,
        "gateways": sorted(room.gateways),
        "robots": [card(rid, robot, stopped=stopped.get(rid)) for rid, robot in sorted(room.robots.items())
                   if since < 0 or robot.version > since],
    }

