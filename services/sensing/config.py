"""The ``[sensing]`` table of a host config file."""

from __future__ import annotations

from typing import Annotated, Literal

from msgspec import Meta

from heedful.shared.config import Settings

Positive = Annotated[float, Meta(gt=0, le=600)]
Fraction = Annotated[float, Meta(gt=0, le=1)]


class SensingConfig(Settings, frozen=True, kw_only=True):
    """Where frames come from and how features become observations."""

    #: "camera", "video" or "images".
    source: Literal["camera", "video", "images"] = "camera"
    camera: Annotated[int, Meta(ge=0, le=16)] = 0
    path: str = ""
    #: Frame rate for an image folder (and the pacing of a video).
    fps: Annotated[float, Meta(gt=0, le=120)] = 15.0
    #: Play files at their own pace (as a camera would), or as fast as possible.
    realtime: bool = True
    loop: bool = False
    #: A camera that stops giving frames is reopened for this long before sensing gives up (exit 1).
    camera_reopen_sec: Annotated[float, Meta(ge=0, le=600)] = 10.0
    width: Annotated[int, Meta(ge=64, le=4096)] = 640
    height: Annotated[int, Meta(ge=48, le=4096)] = 480
    pose_model: Literal["lite", "full"] = "lite"
    #: Frames per second MediaPipe looks at while someone is there; a camera's
    #: other frames are not even decoded (the window's verdicts do not depend on
    #: the rate, and 10 is a third of the CPU of a 30 fps camera).
    process_fps: Annotated[float, Meta(gt=0, le=120)] = 10.0
    #: Nobody seen (no face, no body) for this long rests the pose model
    #: until a face comes back: no trigger that needs the pose can fire meanwhile.
    idle_after_sec: Positive = 1.0
    #: The sliding window the observation averages over (the paper's 5 s).
    window_sec: Positive = 5.0
    #: How often an observation is published.
    publish_every_sec: Annotated[float, Meta(gt=0, le=0.5)] = 0.5
    #: A boolean is true for the window when true in at least this share of its frames.
    presence_fraction: Fraction = 0.5
    #: |yaw| at which gaze_on_robot reaches 0 (it is 1 when facing the robot).
    gaze_zero_yaw_deg: Annotated[float, Meta(gt=0, le=90)] = 45.0
    #: Movement is a speed over a fixed span of time, whatever the frame rate:
    #: positions are medians over the last span and the span before it. The
    #: body's landmarks jitter more than the head's, so its span is longer.
    head_span_sec: Annotated[float, Meta(gt=0, le=5)] = 0.5
    body_span_sec: Annotated[float, Meta(gt=0, le=5)] = 1.0
    #: Head rotation speed that counts as moving: the paper's 2 degrees, over the 0.5 s span.
    head_moving_deg_per_sec: Annotated[float, Meta(gt=0, le=360)] = 4.0
    #: Head shift speed, in face widths (outer eye corners) per second, that counts as moving.
    head_shift_per_sec: Annotated[float, Meta(gt=0, le=10)] = 0.1
    #: Body speed, in shoulder widths per second, that counts as moving. On a
    #: still photograph an elbow's median jitters by up to 0.06 shoulder widths
    #: per second over the 1 s span at 5 to 15 fps (0.26 over a 0.5 s span at 5 fps).
    body_moving_per_sec: Annotated[float, Meta(gt=0, le=10)] = 0.2
    #: Only landmarks at least this visible count for body movement.
    move_visibility: Fraction = 0.8
    #: head_moving is true if the head moved within this many recent seconds.
    moving_recent_sec: Positive = 1.0
    #: Landmarks less visible than this are ignored.
    min_visibility: Fraction = 0.5
    #: A hand counts as raised after this many frames in a row (one noisy frame raises no hand).
    hand_frames: Annotated[int, Meta(ge=1, le=60)] = 3
    #: Speech energy older than this counts as silence.
    energy_stale_sec: Positive = 1.0
    #: The child's current state, which the triggers use, changes once the
    #: change has held for this long: a face counts as gone after missing
    #: this long (one missed frame is not a child leaving), and the current
    #: gaze is the median over it.
    current_sec: Annotated[float, Meta(gt=0, le=2)] = 0.3
    # Expression cues from the face's blendshapes (issue 31). MediaPipe scores each
    # of 52 blendshapes 0..1; these say when a frame counts as showing one.
    #: Read the blendshapes at all (off: frowning, eyes_closed_sec and yawning stay 0).
    expressions: bool = True
    #: A frame frowns when its brows-down or mouth-frown score (both sides) reaches
    #: ``frown_at`` and stands ``frown_rise`` above the child's own resting score: low,
    #: heavy brows score high on a resting face (0.5 to 0.86 on a fifth of scikit-image's LFW faces).
    frown_at: Fraction = 0.5
    frown_rise: Fraction = 0.25
    #: The eyes count as closed when both eyes' blink scores reach ``eyes_closed_at``
    #: and stand ``eyes_closed_rise`` above the child's resting score (narrow eyes
    #: score 0.5 to 0.69 open, on a tenth of the LFW faces).
    eyes_closed_at: Fraction = 0.5
    eyes_closed_rise: Fraction = 0.25
    #: A child's resting score is the lowest quarter of their face frames' scores over
    #: ``resting_sec``; until the face has been seen ``resting_min_sec`` no frame frowns or closes its eyes.
    resting_sec: Annotated[float, Meta(ge=10, le=3600)] = 120.0
    resting_min_sec: Annotated[float, Meta(ge=0, le=600)] = 10.0
    #: A yawn: the jaw-open score at least this, held for ``yawn_sec`` (speech opens it for a moment only).
    yawn_jaw_open: Fraction = 0.5
    yawn_sec: Annotated[float, Meta(gt=0, le=10)] = 1.5
