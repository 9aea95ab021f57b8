"""Expression cues (issue 31): blendshape scores into frowning, eyes_closed_sec and
yawning, on scripted frames and on real photographs through real MediaPipe."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from heedful.services.sensing.config import SensingConfig
from heedful.services.sensing.detector import Detector
from heedful.services.sensing.geometry import Frame, expression
from heedful.services.sensing.window import Window

from . import images

CFG = SensingConfig()
FPS = 10


def test_a_frown_needs_both_brows_or_both_mouth_corners_and_a_wink_is_not_closed_eyes() -> None:
    assert expression({"browDownLeft": 0.8, "browDownRight": 0.7})[0] == pytest.approx(0.75)
    assert expression({"mouthFrownLeft": 0.6, "mouthFrownRight": 0.6, "browDownLeft": 0.1, "browDownRight": 0.1})[0] == pytest.approx(0.6)
    assert expression({"browDownLeft": 0.9})[0] == pytest.approx(0.45), "one brow down is not a frown"
    assert expression({"eyeBlinkLeft": 0.95, "eyeBlinkRight": 0.1})[1] == pytest.approx(0.1), "a wink"
    assert expression({"eyeBlinkLeft": 0.9, "eyeBlinkRight": 0.8, "jawOpen": 0.7})[1:] == pytest.approx((0.8, 0.7))
    assert expression({}) == (0.0, 0.0, 0.0)


def play(window: Window, start: float, end: float, **scores: float) -> float:
    """Face frames at FPS from ``start`` to ``end`` with the given expression scores; returns ``end``."""
    k = 0
    while start + k / FPS < end - 1e-9:
        window.add(Frame(t=start + k / FPS, face=True, **scores))
        k += 1
    return end


def test_frowning_is_the_share_of_the_window_that_frowns_against_the_childs_resting_face() -> None:
    window = Window(CFG)
    t = play(window, 0, 20, frown=0.05)
    assert window.observation(t).frowning == 0.0
    t = play(window, t, 22.5, frown=0.7)
    assert window.observation(t).frowning == pytest.approx(0.5, abs=0.03)
    t = play(window, t, 26, frown=0.7)
    assert window.observation(t).frowning == pytest.approx(1.0)
    t = play(window, t, 32, frown=0.05)
    assert window.observation(t).frowning == 0.0


def test_low_heavy_brows_that_always_score_high_are_a_resting_face_not_a_frown() -> None:
    window = Window(CFG)
    t = play(window, 0, 30, frown=0.72)
    assert window.observation(t).frowning == 0.0
    # The same child frowning does stand out from their own resting score.
    t = play(window, t, 35, frown=0.98)
    assert window.observation(t).frowning == pytest.approx(1.0)


def test_narrow_eyes_that_always_score_half_closed_are_open_and_closing_them_counts() -> None:
    window = Window(CFG)
    t = play(window, 0, 20, eyes_closed=0.62)
    assert window.observation(t).eyes_closed_sec == 0.0
    t = play(window, t, 22, eyes_closed=0.95)
    assert window.observation(t).eyes_closed_sec == pytest.approx(1.9, abs=0.11)


def test_no_frame_frowns_before_the_resting_face_is_known() -> None:
    window = Window(CFG)
    t = play(window, 0, CFG.resting_min_sec - 1, frown=0.9)
    assert window.observation(t).frowning == 0.0


def test_eyes_closed_counts_from_when_they_closed_and_a_blink_stays_short() -> None:
    window = Window(CFG)
    t = play(window, 0, 12, eyes_closed=0.1)
    t = play(window, t, 12.2, eyes_closed=0.9)  # a blink
    t = play(window, t, 13, eyes_closed=0.1)
    assert window.observation(t).eyes_closed_sec == 0.0
    t = play(window, t, 15.5, eyes_closed=0.85)
    assert window.observation(t).eyes_closed_sec == pytest.approx(2.4, abs=0.11)
    window.add(Frame(t=t, face=False))  # no face: nothing can be said about the eyes
    assert window.observation(t).eyes_closed_sec == 0.0


def test_a_yawn_is_the_jaw_held_open_and_speech_is_not() -> None:
    window = Window(CFG)
    t = 0.0
    for _ in range(8):  # talking: the jaw opens for a moment at a time
        t = play(window, t, t + 0.3, jaw_open=0.6)
        t = play(window, t, t + 0.3, jaw_open=0.1)
    assert window.observation(t).yawning is False
    t = play(window, t, t + 2.0, jaw_open=0.8)
    assert window.observation(t).yawning is True
    t = play(window, t, t + CFG.window_sec + 0.5, jaw_open=0.05)
    assert window.observation(t).yawning is False, "the yawn has left the window"


# real photographs through real MediaPipe ---------------------------------------

@pytest.fixture(scope="module")
def detector() -> Iterator[Detector]:
    with Detector(pose=False) as d:  # video mode: each test's times come after the last's
        yield d


RESTING = {"astronaut": images.astronaut, "grace_hopper": images.grace_hopper}


@pytest.mark.parametrize("name", sorted(RESTING))
def test_real_resting_faces_score_no_frown_open_eyes_and_a_closed_jaw(name: str, detector) -> None:
    # Video mode tracks the last face: after a cut the first frame or two find none, and the scores settle.
    frames = [detector.process(RESTING[name](), 100 + k / FPS) for k in range(8)][3:]
    assert all(f.face for f in frames)
    assert max(f.frown for f in frames) < 0.2, frames[-1]
    assert max(f.eyes_closed for f in frames) < 0.2 and max(f.jaw_open for f in frames) < 0.1, frames[-1]


def test_a_real_resting_face_held_gives_no_cue_and_a_face_scored_brows_down_then_frowns(detector) -> None:
    # No photograph of a frowning child is available offline; face 23 of scikit-image's
    # LFW subset is one MediaPipe scores with both brows down (0.84), after a resting face.
    window, t0 = Window(CFG), 200.0
    for k in range(15 * FPS):
        window.add(detector.process(images.grace_hopper(), t0 + k / FPS))
    rested = window.observation(t0 + 15 - 1 / FPS)
    assert (rested.frowning, rested.eyes_closed_sec, rested.yawning) == (0.0, 0.0, False)
    for k in range(4 * FPS):
        window.add(detector.process(images.lfw_face(23), t0 + 15 + k / FPS))
    assert window.observation(t0 + 19 - 1 / FPS).frowning >= 0.5
