"""Gestures as actions, the ROS 2 way: goal, feedback per step, result, cancel
checked between steps (and while a step runs), and an emergency stop."""

from __future__ import annotations

import logging
import queue
import threading
import time
from typing import Any, Callable

from heedful.shared import messages as m

from .config import WALKING

log = logging.getLogger(__name__)


class GestureServer:
    """Runs one gesture at a time on its own thread."""

    def __init__(self, driver: Any, gestures: dict[str, list[dict[str, Any]]], *, allow_walking: bool,
                 feedback: Callable[[m.GestureFeedback], None], result: Callable[[m.GestureResult], None]) -> None:
        self.driver = driver
        self.gestures = gestures
        self.allow_walking = allow_walking
        self.feedback = feedback
        self.result = result
        self.estopped = False
        self._goals: queue.Queue[m.GestureGoal | None] = queue.Queue()
        self._cancel: set[str] = set()
        self._cancel_running = threading.Event()
        self._thread = threading.Thread(target=self._run, name="gestures", daemon=True)
        self._thread.start()

    def submit(self, goal: m.GestureGoal) -> None:
        """Queue a goal; refused at once if unknown or while stopped."""
        if self.estopped:
            self.result(m.GestureResult(goal_id=goal.id, outcome="rejected", detail="emergency stop engaged", t=time.time()))
        elif goal.gesture not in self.gestures:
            self.result(m.GestureResult(goal_id=goal.id, outcome="rejected", detail=f"no gesture {goal.gesture!r}", t=time.time()))
        else:
            self._goals.put(goal)

    def cancel(self, request: m.GestureCancel) -> None:
        """Cancel one goal, or (empty id) every queued and running one."""
        if request.goal_id:
            self._cancel.add(request.goal_id)
        else:
            self._cancel_everything()

    def emergency_stop(self, request: m.EmergencyStop) -> None:
        """Stop now and refuse goals until released (``engaged=False``)."""
        self.estopped = request.engaged
        if request.engaged:
            log.warning("emergency stop: %s", request.reason or "no reason given")
            self._cancel_everything()
            self.driver.stop()

    def _cancel_everything(self) -> None:
        self._cancel_running.set()
        while True:
            try:
                goal = self._goals.get_nowait()
            except queue.Empty:
                return
            if goal is None:
                self._goals.put(None)
                return
            self.result(m.GestureResult(goal_id=goal.id, outcome="cancelled", detail="cancelled before it started", t=time.time()))

    def _stopped(self, goal_id: str) -> bool:
        return self.estopped or self._cancel_running.is_set() or goal_id in self._cancel

    def _run(self) -> None:
        while True:
            goal = self._goals.get()
            if goal is None:
                return
            self._cancel_running.clear()
            self._execute(goal)

    def _execute(self, goal: m.GestureGoal) -> None:
        steps = self.gestures[goal.gesture]
        outcome, detail = "succeeded", ""
        for number, step in enumerate(steps, start=1):
            if self._stopped(goal.id):
                outcome = "cancelled"
                break
            command, args = step["do"], dict(step.get("args", {}))
            if command in WALKING and not self.allow_walking:
                outcome, detail = "rejected", f"{command} is walking, and walking is off"
                break
            if not self.driver.send(command, args):
                outcome, detail = "failed", "no robot connected"
                break
            self.feedback(m.GestureFeedback(goal_id=goal.id, step=number, steps=len(steps), command=command, t=time.time()))
            deadline = time.monotonic() + step.get("ms", 0) / 1000
            while time.monotonic() < deadline and not self._stopped(goal.id):
                time.sleep(min(0.02, max(0.0, deadline - time.monotonic())))
        if outcome == "succeeded" and self._stopped(goal.id):
            outcome = "cancelled"
        if outcome == "cancelled":
            self.driver.stop()
        self._cancel.discard(goal.id)
        self.result(m.GestureResult(goal_id=goal.id, outcome=outcome, detail=detail, t=time.time()))  # type: ignore[arg-type]

    def close(self) -> None:
        self._cancel_running.set()
        self._goals.put(None)
        self._thread.join(timeout=2)
