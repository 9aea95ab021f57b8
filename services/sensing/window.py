"""Frames into observations: the child's current state, and the sliding window (the paper's 5 s).

An observation holds two things:

- what the prompt describes, over the paper's 5 s window: booleans true in
  at least ``presence_fraction`` of its frames, angles and gaze averaged over
  its frames with a face;
- the child's current state, which the triggers use: whether the face is
  there now (debounced over ``current_sec``) and since when it has been gone,
  the current gaze, a raised hand, the seconds since the last movement, and
  how long the eyes have been closed. A window majority would hold a change
  back by half the window.

Expression cues (issue 31) come from each frame's blendshape scores
(:func:`.geometry.expression`): ``frowning`` is the share of the window's face
frames that frown (against the child's own resting score, since brows that sit
low score as a frown on a resting face), ``yawning`` whether the window holds a
yawn (the jaw wide open for ``yawn_sec``), ``eyes_closed_sec`` the current state.

Movement is a speed over a fixed span of time (degrees per second for the
head, face widths per second for its shift, shoulder widths per second for
the body), measured between the medians of two consecutive spans, so the
same motion gives the same verdict at 5 or at 30 frames per second.

A new observation can be taken at any time (the service takes one twice a
second), so a change shows within half a second.
"""

from __future__ import annotations

import collections
from dataclasses import dataclass, field

from heedful.shared import messages as m

from .config import SensingConfig
from .geometry import Frame, body_speed, gaze_on_robot, head_over, head_speed, raised_hands, smoothed_pose, within


@dataclass
class Presence:
    """Whether the face is there now, debounced: a change counts once it has held for ``hold`` seconds.

    A face missed for a frame or two is still there; a face glimpsed for a
    frame in an empty seat has not come back, and the absence still counts
    from its first frame.
    """

    hold: float
    present: bool = False
    #: The first frame of the current run of frames with (or without) a face.
    run_start: float = 0.0
    run_face: bool | None = None
    #: The first frame without the face since it was last there for ``hold`` seconds.
    gone_from: float | None = None

    def add(self, t: float, face: bool) -> None:
        if face != self.run_face:
            self.run_start, self.run_face = t, face
        held = t - self.run_start >= self.hold - 1e-6
        if face and held:
            self.present, self.gone_from = True, None
        elif not face:
            self.gone_from = t if self.gone_from is None else self.gone_from
            self.present = self.present and not held

    @property
    def missing_since(self) -> float | None:
        """When the face went, while it is gone."""
        return None if self.present else self.gone_from


@dataclass
class Resting:
    """One face score's resting level for this child: the lowest quarter of their
    face frames' scores over ``span`` seconds, known once the face has been seen ``min_sec``."""

    span: float
    min_sec: float
    scores: collections.deque[tuple[float, float]] = field(default_factory=collections.deque)

    def add(self, t: float, score: float) -> None:
        self.scores.append((t, score))
        while self.scores[0][0] < t - self.span:
            self.scores.popleft()

    def stands_out(self, score: float, at: float, rise: float) -> bool:
        """Whether ``score`` (of the latest frame) reaches ``at`` and stands ``rise`` above the resting level."""
        if score < at or not self.scores or self.scores[-1][0] - self.scores[0][0] < self.min_sec - 1e-6:
            return False
        resting = sorted(s for _, s in self.scores)[len(self.scores) // 4]
        return score - resting >= rise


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
    #: The first frame of the current run of face frames with the eyes closed.
    eyes_closed_from: float | None = None
    #: Times of the face frames that frowned, over the window.
    frowned: collections.deque[float] = field(default_factory=collections.deque)
    presence: Presence = field(init=False)
    #: The child's own resting frown and eyes-closed scores.
    resting_frown: Resting = field(init=False)
    resting_eyes: Resting = field(init=False)

    def __post_init__(self) -> None:
        cfg = self.config
        self.presence = Presence(cfg.current_sec)
        self.resting_frown = Resting(cfg.resting_sec, cfg.resting_min_sec)
        self.resting_eyes = Resting(cfg.resting_sec, cfg.resting_min_sec)

    def add(self, frame: Frame) -> None:
        """Take one frame's features."""
        cfg = self.config
        if self.started_at is None:
            self.started_at = frame.t
        self.frames.append(frame)
        keep = max(cfg.window_sec, 2 * cfg.head_span_sec, 2 * cfg.body_span_sec)
        while self.frames and self.frames[0].t < frame.t - keep:
            self.frames.popleft()
        self.presence.add(frame.t, frame.face)
        if frame.face:
            self._frown(frame)
            self.resting_eyes.add(frame.t, frame.eyes_closed)
        if frame.face and self.resting_eyes.stands_out(frame.eyes_closed, cfg.eyes_closed_at, cfg.eyes_closed_rise):
            self.eyes_closed_from = frame.t if self.eyes_closed_from is None else self.eyes_closed_from
        else:
            self.eyes_closed_from = None
        # A speed measured over two spans belongs to the motion a span ago,
        # not to this frame: stillness is counted from there.
        moved = []
        if self._head_moving(frame.t):
            self.head_moved_at = frame.t - cfg.head_span_sec
            moved.append(self.head_moved_at)
        if self._body_moving(frame.t):
            moved.append(frame.t - cfg.body_span_sec)
        if moved:
            self.last_moved_at = max(self.started_at, *moved, self.last_moved_at or self.started_at)
        side = raised_hands(frame.pose, cfg.min_visibility)
        self.hand_run = self.hand_run + 1 if side != "none" else 0
        self.hand_up = side if self.hand_run >= cfg.hand_frames else "none"

    def _frown(self, frame: Frame) -> None:
        """Whether this face frame frowns, against the child's resting score."""
        cfg = self.config
        self.resting_frown.add(frame.t, frame.frown)
        while self.frowned and self.frowned[0] < frame.t - cfg.window_sec:
            self.frowned.popleft()
        if self.resting_frown.stands_out(frame.frown, cfg.frown_at, cfg.frown_rise):
            self.frowned.append(frame.t)

    def _spans(self, t: float, span: float) -> tuple[list[Frame], list[Frame]] | None:
        """The frames of the span before ``t - span`` and of the span up to ``t`` (None until both exist)."""
        if self.started_at is None or t - self.started_at < 2 * span - 1e-6:
            return None
        return within(self.frames, t - span, span), within(self.frames, t, span)

    def _head_moving(self, t: float) -> bool:
        cfg = self.config
        spans = self._spans(t, cfg.head_span_sec)
        before, now = (head_over(frames) for frames in spans) if spans else (None, None)
        if not (before and now):
            return False
        degrees, widths = head_speed(before, now, cfg.head_span_sec)
        return degrees >= cfg.head_moving_deg_per_sec or widths >= cfg.head_shift_per_sec

    def _body_moving(self, t: float) -> bool:
        cfg = self.config
        spans = self._spans(t, cfg.body_span_sec)
        # Only frames with a pose: the pose model may run on fewer frames than the face model.
        posed = [[f for f in frames if f.body and f.pose] for frames in spans] if spans else []
        if not posed or not all(posed):
            return False
        before, now = (smoothed_pose(frames, cfg.move_visibility) for frames in posed)
        speed = body_speed(before, now, cfg.body_span_sec)
        return speed is not None and speed >= cfg.body_moving_per_sec

    def speech(self, energy: float, t: float) -> None:
        """The latest speech energy from speech-in."""
        self.energy, self.energy_at = energy, t

    def observation(self, now: float, wall_offset: float = 0.0) -> m.Observation:
        """The observation at ``now`` (frame time); ``wall_offset`` turns frame time into wall-clock time."""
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
        present, gone_since = self.presence.present, self.presence.missing_since
        gaze_now = 0.0
        if present:  # over the last moment with a face (a frame or two may have missed it)
            last_face = next((f for f in reversed(self.frames) if f.face), None)
            latest = head_over(within(self.frames, last_face.t, cfg.current_sec)) if last_face else None
            gaze_now = gaze_on_robot(latest.yaw_deg, cfg.gaze_zero_yaw_deg) if latest else 0.0
        frowns = sum(1 for t in self.frowned if now - cfg.window_sec <= t <= now)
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
            face_now=present,
            gaze_now=min(1.0, gaze_now),
            face_absent_sec=max(0.0, now - gone_since) if not present and gone_since is not None else 0.0,
            fps=min(1000.0, (n - 1) / (frames[-1].t - frames[0].t)) if n > 1 and frames[-1].t > frames[0].t else 0.0,
            source_sec=max(0.0, now),
            frowning=min(1.0, frowns / len(faces)) if faces else 0.0,
            eyes_closed_sec=min(3600.0, max(0.0, now - self.eyes_closed_from)) if self.eyes_closed_from is not None else 0.0,
            yawning=_yawned(frames, cfg.yawn_jaw_open, cfg.yawn_sec),
        )


def _yawned(frames: list[Frame], jaw_open: float, hold_sec: float) -> bool:
    """Whether the frames hold a run of faces with the jaw open at least ``jaw_open`` for ``hold_sec``."""
    start: float | None = None
    for f in frames:
        if f.face and f.jaw_open >= jaw_open:
            start = f.t if start is None else start
            if f.t - start >= hold_sec - 1e-6:
                return True
        else:
            start = None
    return False
