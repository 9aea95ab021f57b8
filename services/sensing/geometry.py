"""Per-frame geometry from MediaPipe landmarks: head pose, a raised hand, movement.

Conventions (camera not mirrored, as OpenCV delivers it):

- ``yaw_deg`` is positive when the child turns their head to their own left
  (the image's right); ``pitch_deg`` is positive when they look up. Both come
  from the facial transformation matrix; MediaPipe's matrix has the opposite
  signs, which the mirrored-image test pins down.
- Pose landmarks 11/12 are the child's left/right shoulder, 15/16 the wrists;
  image y grows downwards, so a wrist above its shoulder has a smaller y.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

LEFT_SHOULDER, RIGHT_SHOULDER = 11, 12
LEFT_ELBOW, RIGHT_ELBOW = 13, 14
LEFT_WRIST, RIGHT_WRIST = 15, 16
NOSE_TIP, LEFT_EYE_OUTER, RIGHT_EYE_OUTER = 1, 263, 33
BODY_POINTS = (LEFT_SHOULDER, RIGHT_SHOULDER, LEFT_ELBOW, RIGHT_ELBOW, LEFT_WRIST, RIGHT_WRIST)


@dataclass(frozen=True)
class Point:
    """A landmark in normalised image coordinates, with its visibility (1 for face points)."""

    x: float
    y: float
    visibility: float = 1.0


@dataclass(frozen=True)
class Frame:
    """What one frame shows."""

    t: float
    face: bool
    yaw_deg: float = 0.0
    pitch_deg: float = 0.0
    roll_deg: float = 0.0
    #: Nose tip, and the distance between the outer eye corners (for scale).
    nose: Point | None = None
    face_width: float = 0.0
    body: bool = False
    #: Pose landmarks by index; only those in BODY_POINTS are kept.
    pose: dict[int, Point] | None = None
    #: Expression scores from the face's blendshapes, 0..1 (see :func:`expression`).
    frown: float = 0.0
    eyes_closed: float = 0.0
    jaw_open: float = 0.0


#: The blendshapes each expression score is made of (MediaPipe's names; Left and Right are the child's own).
FROWN_BROWS = ("browDownLeft", "browDownRight")
FROWN_MOUTH = ("mouthFrownLeft", "mouthFrownRight")
EYES_CLOSED = ("eyeBlinkLeft", "eyeBlinkRight")
JAW_OPEN = "jawOpen"


def expression(scores: dict[str, float]) -> tuple[float, float, float]:
    """(frown, eyes_closed, jaw_open) from one face's 52 blendshape scores.

    A frown is the brows pulled down or the mouth corners pulled down, both
    sides together (one brow down is a quizzical look or a squint, not a frown):
    the larger of the two pairs' means. The eyes count as closed as much as the
    more open eye is, so a wink is not a closed eye.
    """
    def mean(names: tuple[str, ...]) -> float:
        return sum(scores.get(n, 0.0) for n in names) / len(names)

    frown = max(mean(FROWN_BROWS), mean(FROWN_MOUTH))
    closed = min(scores.get(EYES_CLOSED[0], 0.0), scores.get(EYES_CLOSED[1], 0.0))
    return frown, closed, scores.get(JAW_OPEN, 0.0)


def head_angles(matrix: Sequence[Sequence[float]]) -> tuple[float, float, float]:
    """(yaw, pitch, roll) in degrees from MediaPipe's 4x4 facial transformation matrix."""
    r = matrix
    pitch = math.degrees(math.atan2(r[2][1], r[2][2]))
    yaw = math.degrees(math.atan2(-r[2][0], math.hypot(r[2][1], r[2][2])))
    roll = math.degrees(math.atan2(r[1][0], r[0][0]))
    return -yaw, -pitch, roll


def gaze_on_robot(yaw_deg: float, zero_at_deg: float) -> float:
    """The paper's proxy: 1 facing the camera (which sits at the robot), 0 at ``zero_at_deg`` or more."""
    return max(0.0, 1.0 - abs(yaw_deg) / zero_at_deg)


def raised_hands(pose: dict[int, Point] | None, min_visibility: float) -> str:
    """"none", "left", "right" or "both": which wrists are above their shoulders."""
    if not pose:
        return "none"
    up = []
    for side, wrist, shoulder in (("left", LEFT_WRIST, LEFT_SHOULDER), ("right", RIGHT_WRIST, RIGHT_SHOULDER)):
        w, s = pose.get(wrist), pose.get(shoulder)
        if w and s and w.visibility >= min_visibility and s.visibility >= min_visibility and w.y < s.y:
            up.append(side)
    return "both" if len(up) == 2 else (up[0] if up else "none")


def within(frames: Sequence[Frame], end: float, span: float) -> list[Frame]:
    """The frames taken in the ``span`` seconds up to ``end`` (``end - span`` excluded)."""
    return [f for f in frames if end - span < f.t + 1e-6 and f.t <= end + 1e-6]


def _median(values: Sequence[float]) -> float:
    ordered = sorted(values)
    mid = len(ordered) // 2
    return ordered[mid] if len(ordered) % 2 else (ordered[mid - 1] + ordered[mid]) / 2


@dataclass(frozen=True)
class Head:
    """The head's pose over a short span: medians, so one noisy frame does not move it."""

    yaw_deg: float
    pitch_deg: float
    roll_deg: float
    nose: Point | None
    face_width: float


def head_over(frames: Sequence[Frame]) -> Head | None:
    """The median head pose of the frames with a face (None if none has one)."""
    faces = [f for f in frames if f.face]
    if not faces:
        return None
    noses = [f.nose for f in faces if f.nose]
    return Head(_median([f.yaw_deg for f in faces]), _median([f.pitch_deg for f in faces]), _median([f.roll_deg for f in faces]),
                Point(_median([p.x for p in noses]), _median([p.y for p in noses])) if noses else None,
                _median([f.face_width for f in faces]))


def head_speed(before: Head, now: Head, span: float) -> tuple[float, float]:
    """(degrees per second, face widths per second) from ``before`` to ``now``, ``span`` seconds apart."""
    degrees = max(abs(now.yaw_deg - before.yaw_deg), abs(now.pitch_deg - before.pitch_deg), abs(now.roll_deg - before.roll_deg))
    widths = 0.0
    if before.nose and now.nose and now.face_width > 0:
        widths = math.hypot(now.nose.x - before.nose.x, now.nose.y - before.nose.y) / now.face_width
    return degrees / span, widths / span


def smoothed_pose(frames: Sequence[Frame], min_visibility: float) -> dict[int, Point]:
    """The median position of each body point seen confidently in more than half of ``frames``."""
    out: dict[int, Point] = {}
    for index in BODY_POINTS:
        points = [f.pose[index] for f in frames if f.pose and index in f.pose and f.pose[index].visibility >= min_visibility]
        if points and len(points) * 2 > len(frames):
            out[index] = Point(_median([p.x for p in points]), _median([p.y for p in points]), min(p.visibility for p in points))
    return out


def body_speed(before: dict[int, Point], now: dict[int, Point], span: float) -> float | None:
    """The fastest body point's speed in shoulder widths per second (None without both shoulders)."""
    ls, rs = now.get(LEFT_SHOULDER), now.get(RIGHT_SHOULDER)
    if not (ls and rs):
        return None
    scale = math.hypot(ls.x - rs.x, ls.y - rs.y)
    shared = [i for i in before if i in now]
    if scale <= 0 or not shared:
        return None
    return max(math.hypot(now[i].x - before[i].x, now[i].y - before[i].y) for i in shared) / (scale * span)
