"""The sensing schedule: which camera frames MediaPipe looks at, on a scripted
clock, and on a real video with real MediaPipe."""

from __future__ import annotations

import random
from collections.abc import Callable
from pathlib import Path

import cv2
import pytest

from heedful.services.sensing import sources
from heedful.services.sensing.config import SensingConfig
from heedful.services.sensing.schedule import Schedule

from . import images


def schedule() -> Schedule:
    config = SensingConfig()
    return Schedule(config.process_fps, config.idle_after_sec)


def camera(seconds: float, fps: float = 30.0, start: float = 0.0, jitter: float = 0.0, seed: int = 0) -> list[float]:
    rng = random.Random(seed)
    return [start + i / fps + rng.uniform(-jitter, jitter) for i in range(int(seconds * fps))]


def look(plan: Schedule, times: list[float], someone: Callable[[float], bool] = lambda _t: True) -> list[float]:
    """The frame times the models look at, telling the schedule what they saw."""
    return [t for t, _pose in plan_of(plan, times, someone)]


def plan_of(plan: Schedule, times: list[float], someone: Callable[[float], bool]) -> list[tuple[float, bool]]:
    """(time, whether the pose model ran) of the frames the models look at."""
    taken = []
    for t in times:
        if plan.wants(t):
            pose = plan.pose(t)
            taken.append((t, pose))
            # The face model alone still sees a face; only the pose model sees a body.
            plan.saw(t, someone(t))
    return taken


def test_a_30_fps_camera_is_looked_at_10_times_a_second_while_someone_is_there() -> None:
    plan = schedule()
    taken = look(plan, camera(6.0))
    assert 59 <= len(taken) <= 61
    gaps = [b - a for a, b in zip(taken, taken[1:], strict=False)]
    assert max(gaps) <= 0.1 + 1 / 30 + 1e-9, "a gap longer than a period and a camera frame"


def test_camera_jitter_does_not_halve_the_rate() -> None:
    plan = schedule()
    taken = look(plan, camera(6.0, jitter=0.008))
    assert 57 <= len(taken) <= 61


def test_a_slower_source_keeps_every_frame() -> None:
    for fps in (5.0, 10.0):
        plan = schedule()
        times = camera(4.0, fps)
        assert look(plan, times) == times


def test_nobody_there_rests_the_pose_model_at_the_same_frame_rate_until_a_face_is_back() -> None:
    plan = schedule()
    leave_at, back_at = 3.0, 8.0
    taken = plan_of(plan, camera(12.0), lambda t: not leave_at <= t < back_at)
    # The frame rate never changes (the window counts frames): 10 a second throughout.
    assert 119 <= len(taken) <= 121
    # Leaving is seen with both models; a second after the child was last seen the pose model rests.
    last_seen = max(t for t, _pose in taken if t < leave_at)
    assert all(pose for t, pose in taken if t < last_seen + 1.0 - 0.05)
    assert not any(pose for t, pose in taken if last_seen + 1.0 - 0.05 < t <= back_at)
    # From the frame after the face is back, both models again.
    assert all(pose for t, pose in taken if t > back_at + 0.1 + 1 / 30)
    assert plan.rested == len([1 for _t, pose in taken if not pose])


def test_no_one_at_all_from_the_start_rests_the_pose_model_after_a_second() -> None:
    plan = schedule()
    taken = plan_of(plan, camera(3.0), lambda _t: False)
    assert [pose for t, pose in taken if t < 0.95] == [True] * 10
    assert not any(pose for t, pose in taken if t > 1.05)


@pytest.mark.slow
def test_a_real_30_fps_video_is_decoded_only_where_the_schedule_wants(tmp_path: Path) -> None:
    from heedful.services.sensing.detector import Detector

    path = tmp_path / "child.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 30, (512, 512))
    for i in range(90):
        image = images.astronaut() if i < 45 else images.blank()
        writer.write(cv2.cvtColor(images.shifted(image, i % 7), cv2.COLOR_RGB2BGR))
    writer.release()
    plan = schedule()
    seen = []
    with Detector(pose_model="lite") as detector:
        for rgb, t in sources.frames(SensingConfig(source="video", path=str(path), realtime=False), plan.wants):
            frame = detector.process(rgb, t, pose=plan.pose(t))
            plan.saw(t, frame.face or frame.body)
            seen.append((round(t, 3), frame.face, frame.body))
    assert plan.offered == 90 and len(seen) == 30
    assert all(face and body for t, face, body in seen if t < 1.5), "the child was not seen with both models"
    assert not any(face or body for t, face, body in seen if t >= 1.5)
    # The empty chair: a second with both models, then the face model alone.
    assert 4 <= plan.rested <= 6
