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
from dataclasses import dataclass
from typing import Sequence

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


def head_moved(a: Frame, b: Frame, degrees: float, shift: float) -> bool:
    """Whether the head turned or shifted between two frames with a face."""
    if not (a.face and b.face):
        return False
    if max(abs(a.yaw_deg - b.yaw_deg), abs(a.pitch_deg - b.pitch_deg), abs(a.roll_deg - b.roll_deg)) > degrees:
        return True
    if a.nose and b.nose and a.face_width > 0:
        return math.hypot(a.nose.x - b.nose.x, a.nose.y - b.nose.y) > shift * a.face_width
    return False


def smoothed_pose(frames: Sequence[Frame], min_visibility: float) -> dict[int, Point]:
    """The median position of each confidently seen body point over ``frames``."""
    out: dict[int, Point] = {}
    for index in BODY_POINTS:
        points = [f.pose[index] for f in frames if f.pose and index in f.pose and f.pose[index].visibility >= min_visibility]
        if len(points) * 2 > len(frames):
            xs, ys = sorted(p.x for p in points), sorted(p.y for p in points)
            out[index] = Point(xs[len(xs) // 2], ys[len(ys) // 2], min(p.visibility for p in points))
    return out


def body_moved(rest: dict[int, Point], now: dict[int, Point], shift: float) -> bool:
    """Whether any body point seen in both poses is ``shift`` shoulder widths from where it rested."""
    ls, rs = rest.get(LEFT_SHOULDER), rest.get(RIGHT_SHOULDER)
    if not (ls and rs):
        return False
    scale = math.hypot(ls.x - rs.x, ls.y - rs.y)
    if scale <= 0:
        return False
    return any(math.hypot(p.x - now[i].x, p.y - now[i].y) > shift * scale for i, p in rest.items() if i in now)
