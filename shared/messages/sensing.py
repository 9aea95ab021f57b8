"""What the sensing service sees, as the paper's observation dictionary (Section III-A).

No frame or sound is ever part of a message: only these derived numbers.
"""

from __future__ import annotations

from typing import Annotated, Literal

from msgspec import Meta

from ._base import Count, Message, Seconds, Stamp, Unit

HandSide = Literal["none", "left", "right", "both"]
Degrees = Annotated[float, Meta(ge=-180.0, le=180.0)]


class Observation(Message, frozen=True, kw_only=True, tag="sensing.observation"):
    """Sensor readings averaged over a sliding window (default 5 s), for the prompt,
    and the child's current state (``face_now`` and after), for the triggers.

    Head yaw is positive when the child turns to their left (the camera's
    right); pitch is positive when they look up. ``gaze_on_robot`` is the
    paper's proxy from head yaw, not eye tracking.
    """

    face_detected: bool
    gaze_on_robot: Unit
    head_yaw_deg: Degrees
    head_pitch_deg: Degrees
    head_moving: bool
    body_detected: bool
    hand_raised: bool
    hand_raise_side: HandSide = "none"
    no_movement_sec: Seconds
    speech_energy: Unit = 0.0
    window_start: Stamp
    window_end: Stamp
    frames: Count
    # The child's current state, which the triggers use (the fields above
    # describe the window, for the prompt). None from a sender that predates them.
    #: Whether the face is there now (a change counts once it has held for a moment).
    face_now: bool | None = None
    #: The current gaze score (0 without a face now).
    gaze_now: Unit | None = None
    #: How long the face has been gone, while it is gone (else 0).
    face_absent_sec: Seconds = 0.0
    #: The frame rate the observation was computed at (frames per second in the window).
    fps: Annotated[float, Meta(ge=0, le=1000)] = 0.0
    #: The observation's time on the source's clock: seconds into a video, or since the camera opened.
    source_sec: Seconds = 0.0
    # Expression cues from MediaPipe's face blendshapes (issue 31): derived scores only.
    #: The share of the window's frames with a face that show a frown (brows down or mouth corners down).
    frowning: Unit = 0.0
    #: How long the eyes have been closed, now (0 while they are open or no face is seen; a blink is a tenth or two).
    eyes_closed_sec: Annotated[float, Meta(ge=0, le=3600)] = 0.0
    #: A yawn (the jaw held wide open) was seen in the window.
    yawning: bool = False


#: The observation's sensor fields, in the paper's order. The gateway's
#: validator refuses any response that names one of them.
SENSOR_FIELDS: tuple[str, ...] = (
    "face_detected",
    "gaze_on_robot",
    "head_yaw_deg",
    "head_pitch_deg",
    "head_moving",
    "body_detected",
    "hand_raised",
    "hand_raise_side",
    "no_movement_sec",
    "speech_energy",
    "frowning",
    "eyes_closed_sec",
    "yawning",
)
