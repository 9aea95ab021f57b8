"""The ``[marty]`` table of a host config file: the connection and the behaviour map."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from msgspec import Meta

from heedful.shared.config import Settings

#: A gesture is a list of steps: a martypy command, its arguments, and how
#: long to give it before the next step (checked for cancel while waiting).
GESTURES: dict[str, list[dict[str, Any]]] = {
    "attention": [{"do": "eyes", "args": {"pose_or_angle": "wide", "move_time": 400}, "ms": 400},
                  {"do": "arms", "args": {"left_angle": 0, "right_angle": 120, "move_time": 800}, "ms": 900},
                  {"do": "arms", "args": {"left_angle": 0, "right_angle": 0, "move_time": 800}, "ms": 800}],
    "look_around": [{"do": "eyes", "args": {"pose_or_angle": "wiggle", "move_time": 600}, "ms": 600},
                    {"do": "lean", "args": {"direction": "left", "amount": 30, "move_time": 900}, "ms": 1000},
                    {"do": "lean", "args": {"direction": "right", "amount": 30, "move_time": 900}, "ms": 1000},
                    {"do": "stand_straight", "args": {"move_time": 800}, "ms": 800}],
    "nudge": [{"do": "eyes", "args": {"pose_or_angle": "excited", "move_time": 400}, "ms": 400},
              {"do": "lean", "args": {"direction": "forward", "amount": 20, "move_time": 800}, "ms": 900},
              {"do": "stand_straight", "args": {"move_time": 800}, "ms": 800}],
    "wave": [{"do": "wave", "args": {"side": "right"}, "ms": 2500}],
    "wake_up": [{"do": "wiggle", "args": {"move_time": 3000}, "ms": 3000}],
    "celebrate": [{"do": "eyes", "args": {"pose_or_angle": "excited", "move_time": 300}, "ms": 300},
                  {"do": "celebrate", "args": {"move_time": 3000}, "ms": 3000}],
    "encourage": [{"do": "eyes", "args": {"pose_or_angle": "normal", "move_time": 400}, "ms": 400},
                  {"do": "arms", "args": {"left_angle": 40, "right_angle": 40, "move_time": 800}, "ms": 900},
                  {"do": "arms", "args": {"left_angle": 0, "right_angle": 0, "move_time": 800}, "ms": 800}],
    "dance": [{"do": "dance", "args": {"side": "right", "move_time": 3000}, "ms": 3000}],
    "thinking": [{"do": "eyes", "args": {"pose_or_angle": "wiggle", "move_time": 1000}, "ms": 1000},
                 {"do": "eyes", "args": {"pose_or_angle": "normal", "move_time": 500}, "ms": 500}],
    "walk_hello": [{"do": "walk", "args": {"num_steps": 2}, "ms": 3000}],
}

#: Which gesture goes with which trigger or quiz event.
BEHAVIOURS: dict[str, str] = {
    "hand_raised": "attention",
    "face_absent": "look_around",
    "no_answer": "nudge",
    "head_turned": "wave",
    "no_movement": "wake_up",
    "struggling": "encourage",
    "correct": "celebrate",
    "wrong": "encourage",
    "level_up": "dance",
    "level_down": "encourage",
    "thinking": "thinking",
}

#: Commands that make Marty walk off the desk; refused unless walking is allowed.
WALKING = {"walk", "kick", "sidestep", "circle_dance"}
#: Commands a gesture may use.
ALLOWED = {"eyes", "arms", "lean", "stand_straight", "wave", "wiggle", "celebrate", "dance", "get_ready"} | WALKING


class MartyConfig(Settings, frozen=True, kw_only=True):
    """How to reach the robot and what it does when."""

    #: "sim" (no robot), "wifi" (locator: IP), "usb" (locator: serial port),
    #: "exp" (the Pi's expansion serial, /dev/ttyAMA0), or martypy's "test".
    method: Literal["sim", "wifi", "usb", "exp", "test"] = "sim"
    locator: str = ""
    reconnect_sec: Annotated[float, Meta(gt=0, le=300)] = 5.0
    #: Walking is off by default, so the robot cannot walk off a desk.
    allow_walking: bool = False
    gestures: dict[str, list[dict[str, Any]]] = {}
    behaviours: dict[str, str] = {}
    #: A gesture waits this long for its speech to start before going anyway.
    speech_wait_sec: Annotated[float, Meta(gt=0, le=30)] = 3.0

    def gesture_table(self) -> dict[str, list[dict[str, Any]]]:
        return {**GESTURES, **self.gestures}

    def behaviour_table(self) -> dict[str, str]:
        return {**BEHAVIOURS, **self.behaviours}

    def __post_init__(self) -> None:
        from heedful.shared.errors import ConfigError

        gestures = self.gesture_table()
        for event, gesture in self.behaviour_table().items():
            if gesture not in gestures:
                raise ConfigError(f"marty.behaviours.{event}", f"no gesture called {gesture!r}")
        for name, steps in self.gestures.items():
            for i, step in enumerate(steps):
                if step.get("do") not in ALLOWED:
                    raise ConfigError(f"marty.gestures.{name}[{i}].do", f"{step.get('do')!r} is not a Marty command heedful allows")
                if not isinstance(step.get("ms", 0), int) or not 0 <= step.get("ms", 0) <= 20000:
                    raise ConfigError(f"marty.gestures.{name}[{i}].ms", "must be a whole number of milliseconds, 0 to 20000")
        if self.method in ("wifi", "usb", "exp") and not self.locator:
            default = "/dev/ttyAMA0" if self.method == "exp" else ""
            if not default:
                raise ConfigError("marty.locator", f"method {self.method!r} needs a locator (an IP address or a serial port)")
