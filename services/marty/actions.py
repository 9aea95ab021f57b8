"""Gestures as actions, the ROS 2 way: goal, feedback per step, result, cancel
checked between steps (and while a step runs), and an emergency stop."""

from __future__ import annotations

import collections
import logging
import queue
import threading
import time
from collections.abc import Callable
from typing import Any

from heedful.shared import messages as m

from .config import WALKING

log = logging.getLogger(__name__)

#: Goals waiting at most; a goal beyond this is rejected (gestures run seconds each).
MAX_QUEUED = 16
#: Cancels remembered for goals not (yet) seen; the oldest are forgotten first.
MAX_CANCELS = 64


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
        self._goals: queue.Queue[m.GestureGoal | None] = queue.Queue(MAX_QUEUED)
        #: Goal ids to cancel, bounded: a flood of cancels for unknown goals cannot grow it.
        self._cancel: collections.OrderedDict[str, None] = collections.OrderedDict()
        self._cancel_lock = threading.Lock()
        self._cancel_running = threading.Event()
        self.thread = threading.Thread(target=self._run, name="gestures", daemon=True)
        self.thread.start()

    def submit(self, goal: m.GestureGoal) -> None:
        """Queue a goal; refused at once if unknown or while stopped."""
        if self.estopped:
            self.result(m.GestureResult(goal_id=goal.id, outcome="rejected", detail="emergency stop engaged", t=time.time()))
        elif goal.gesture not in self.gestures:
            self.result(m.GestureResult(goal_id=goal.id, outcome="rejected", detail=f"no gesture {goal.gesture!r}", t=time.time()))
        else:
            try:
                self._goals.put_nowait(goal)
            except queue.Full:
                self.result(
                    m.GestureResult(goal_id=goal.id, outcome="rejected", detail=f"{MAX_QUEUED} gestures already waiting", t=time.time())
                )

    def cancel(self, request: m.GestureCancel) -> None:
        """Cancel one goal, or (empty id) every queued and running one."""
        if request.goal_id:
            with self._cancel_lock:
                self._cancel[request.goal_id] = None
                while len(self._cancel) > MAX_CANCELS:
                    self._cancel.popitem(last=False)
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
                self._goals.put_nowait(None)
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
            try:
                self._execute(goal)
            except Exception as exc:  # noqa: BLE001 - the gesture thread outlives any one gesture
                log.exception("gesture %s failed", goal.id)
                self.result(m.GestureResult(goal_id=goal.id, outcome="failed", detail=f"{type(exc).__name__}: {exc}"[:300], t=time.time()))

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
        with self._cancel_lock:
            self._cancel.pop(goal.id, None)
        self.result(m.GestureResult(goal_id=goal.id, outcome=outcome, detail=detail, t=time.time()))  # type: ignore[arg-type]

    def close(self) -> None:
        self._cancel_running.set()
        self._cancel_everything()
        self._goals.put(None)
        self.thread.join(timeout=2)
