"""Frames into observations over a sliding window (the paper's 5 s).

A new observation can be taken at any time (the service takes one twice a
second), so a change shows within half a second instead of at the end of a
fixed block. Booleans are true when true in at least ``presence_fraction``
of the window's frames; angles and gaze average over frames with a face; a
hand is raised while the debounced raise lasts.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field

from heedful.shared import messages as m

from .config import SensingConfig
from .geometry import Frame, Point, body_moved, gaze_on_robot, head_moved, raised_hands, smoothed_pose

#: Frames the body pose is smoothed over before comparing it with its resting pose.
SMOOTH_FRAMES = 5


@dataclass
class Window:
    """The last ``window_sec`` seconds of frames and the state derived from them."""

    config: SensingConfig
    frames: collections.deque[Frame] = field(default_factory=collections.deque)
    started_at: float | None = None
    last_moved_at: float | None = None
    head_moved_at: float | None = None
    hand_run: int = 0
    hand_up: str = "none"
    energy: float = 0.0
    energy_at: float = 0.0
    #: Where the body last came to rest; movement is measured from here.
    rest: dict[int, Point] | None = None

    def add(self, frame: Frame) -> None:
        """Take one frame's features."""
        cfg = self.config
        previous = self.frames[-1] if self.frames else None
        if self.started_at is None:
            self.started_at = frame.t
        moved = False
        if previous is not None and head_moved(previous, frame, cfg.head_moving_deg, cfg.shift_fraction):
            self.head_moved_at = frame.t
            moved = True
        recent = [*list(self.frames)[-(SMOOTH_FRAMES - 1):], frame]
        if len(recent) == SMOOTH_FRAMES and all(f.body for f in recent):
            pose = smoothed_pose(recent, cfg.move_visibility)
            if self.rest is None or not self.rest:
                self.rest = pose
            elif body_moved(self.rest, pose, cfg.body_shift_fraction):
                self.rest = pose
                moved = True
        if moved:
            self.last_moved_at = frame.t
        side = raised_hands(frame.pose, cfg.min_visibility)
        self.hand_run = self.hand_run + 1 if side != "none" else 0
        self.hand_up = side if self.hand_run >= cfg.hand_frames else "none"
        self.frames.append(frame)
        while self.frames and self.frames[0].t < frame.t - cfg.window_sec:
            self.frames.popleft()

    def speech(self, energy: float, t: float) -> None:
        """The latest speech energy from speech-in."""
        self.energy, self.energy_at = energy, t

    def observation(self, now: float, wall_offset: float = 0.0) -> m.Observation:
        """The observation for the window ending at ``now`` (frame time)."""
        cfg = self.config
        frames = [f for f in self.frames if f.t >= now - cfg.window_sec]
        n = len(frames)
        faces = [f for f in frames if f.face]
        face_detected = n > 0 and len(faces) >= cfg.presence_fraction * n
        body_detected = n > 0 and sum(f.body for f in frames) >= cfg.presence_fraction * n
        yaw = sum(f.yaw_deg for f in faces) / len(faces) if faces else 0.0
        pitch = sum(f.pitch_deg for f in faces) / len(faces) if faces else 0.0
        gaze = sum(gaze_on_robot(f.yaw_deg, cfg.gaze_zero_yaw_deg) for f in faces) / len(faces) if face_detected else 0.0
        since = self.last_moved_at if self.last_moved_at is not None else self.started_at
        still = max(0.0, now - since) if since is not None else 0.0
        energy = self.energy if now + wall_offset - self.energy_at <= cfg.energy_stale_sec else 0.0
        return m.Observation(
            face_detected=face_detected,
            gaze_on_robot=min(1.0, gaze),
            head_yaw_deg=max(-180.0, min(180.0, yaw)),
            head_pitch_deg=max(-180.0, min(180.0, pitch)),
            head_moving=self.head_moved_at is not None and now - self.head_moved_at <= cfg.moving_recent_sec,
            body_detected=body_detected,
            hand_raised=self.hand_up != "none",
            hand_raise_side=self.hand_up,  # type: ignore[arg-type]
            no_movement_sec=still,
            speech_energy=min(1.0, max(0.0, energy)),
            window_start=max(0.0, now - cfg.window_sec + wall_offset),
            window_end=max(0.0, now + wall_offset),
            frames=n,
        )
