"""Sensing with real MediaPipe on real photographs, and the rules on real landmarks."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import cv2
import pytest
import zenoh

from heedful.services.sensing.config import SensingConfig
from heedful.services.sensing.detector import Detector
from heedful.services.sensing.geometry import (
    LEFT_SHOULDER,
    LEFT_WRIST,
    RIGHT_SHOULDER,
    RIGHT_WRIST,
    Frame,
    Point,
    raised_hands,
)
from heedful.services.sensing.window import Window
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Inbox

from . import images

pytestmark = pytest.mark.slow
CFG = SensingConfig()


@pytest.fixture(scope="module")
def detector():
    with Detector(pose_model="lite") as d:
        yield d


class Clock:
    """Frame times at a fixed rate. One clock for the module: the shared
    detector's video mode wants its timestamps to keep increasing."""

    t = 100.0

    def __init__(self, fps: float = 10.0) -> None:
        self.step = 1.0 / fps

    def next(self) -> float:
        Clock.t += self.step
        return Clock.t

    @property
    def now(self) -> float:
        return Clock.t


def still(detector: Detector, image) -> Frame:
    """The frame after a camera has looked at ``image`` for a moment (video mode tracks)."""
    clock = Clock(10)
    for _ in range(3):
        frame = detector.process(image, clock.next())
    return frame


def test_a_real_face_is_frontal_with_shoulders_and_no_raised_hand(detector) -> None:
    frame = still(detector, images.astronaut())
    assert frame.face and frame.body
    assert abs(frame.yaw_deg) < 15 and abs(frame.pitch_deg) < 25
    assert frame.pose[LEFT_SHOULDER].visibility > 0.5 and frame.pose[RIGHT_SHOULDER].visibility > 0.5
    assert raised_hands(frame.pose, CFG.min_visibility) == "none"


def test_the_mirrored_photograph_agrees(detector) -> None:
    straight = still(detector, images.astronaut())
    mirrored = still(detector, images.astronaut()[:, ::-1])
    assert mirrored.face and mirrored.body and raised_hands(mirrored.pose, CFG.min_visibility) == "none"
    assert abs(mirrored.yaw_deg) < 15 and abs(mirrored.pitch_deg - straight.pitch_deg) < 5
    # Mirroring swaps the child's left and right: yaw changes sign, shoulders swap sides.
    assert (mirrored.yaw_deg - straight.yaw_deg) * straight.yaw_deg <= 0 or abs(straight.yaw_deg) < 1
    assert (straight.pose[LEFT_SHOULDER].x - straight.pose[RIGHT_SHOULDER].x) * (
        mirrored.pose[LEFT_SHOULDER].x - mirrored.pose[RIGHT_SHOULDER].x
    ) > 0


@pytest.mark.parametrize("image", [images.blank(), images.noise(1), images.noise(2)], ids=["blank", "noise-1", "noise-2"])
def test_blank_and_noise_frames_have_no_face_and_no_body(detector, image) -> None:
    frame = still(detector, image)
    assert not frame.face and not frame.body


def test_the_window_keeps_the_face_for_half_its_length_but_the_current_state_lets_go_at_once(detector) -> None:
    clock, window = Clock(10), Window(CFG)
    face, empty = images.astronaut(), images.empty_scene()
    for _ in range(50):  # 5 s of the child
        window.add(detector.process(face, clock.next()))
    left_at = clock.next()
    window.add(detector.process(empty, left_at))
    states = []
    for _ in range(40):  # then 4 s of the seat without them
        window.add(detector.process(empty, clock.next()))
        obs = window.observation(clock.now)
        states.append((round(clock.now - left_at, 1), obs.face_detected, obs.face_now, obs.face_absent_sec))
    # The prompt's window: with the paper's 5 s and a half share, the face is gone 2.5 s after it left.
    assert all(window_face for dt, window_face, _, _ in states if dt < 2.45)
    assert not any(window_face for dt, window_face, _, _ in states if dt > 2.55)
    # The current state: gone once missing for current_sec, and counted from when it left.
    assert all(now for dt, _, now, _ in states if dt < CFG.current_sec - 0.05)
    assert not any(now for dt, _, now, _ in states if dt > CFG.current_sec + 0.05)
    assert all(abs(absent - dt) < 1e-6 for dt, _, now, absent in states if not now)


def test_shifted_and_rotated_crops_are_movement_and_stillness_is_counted(detector) -> None:
    clock, window = Clock(10), Window(CFG)
    face = images.astronaut()
    for _ in range(30):  # sitting still for 3 s
        window.add(detector.process(face, clock.next()))
    still = window.observation(clock.now)
    # The trackers settle over the first second after the face appears; allow it.
    assert not still.head_moving and 1.9 <= still.no_movement_sec <= 2.9 + 1e-6
    for dx, angle in [(12, 0), (24, 4), (36, 8), (24, 4)]:  # shifting in the seat
        window.add(detector.process(images.shifted(face, dx, angle=angle), clock.next()))
    stopped_at = clock.now
    moving = window.observation(clock.now)
    # A speed is measured over a span, and belongs to the motion within it.
    assert moving.head_moving and moving.no_movement_sec <= CFG.head_span_sec + 1e-6
    for _ in range(25):  # still again (the last pose held)
        window.add(detector.process(images.shifted(face, 24, angle=4), clock.next()))
    settled = window.observation(clock.now)
    assert not settled.head_moving
    assert abs(settled.no_movement_sec - (clock.now - stopped_at)) <= 0.3, settled.no_movement_sec


# the rules, on landmarks from a real detection ------------------------------

@pytest.fixture(scope="module")
def real_pose(detector) -> dict[int, Point]:
    return still(detector, images.astronaut()).pose


def with_point(pose: dict[int, Point], index: int, **changes: float) -> dict[int, Point]:
    return {**pose, index: dataclasses.replace(pose[index], **changes)}


def test_a_wrist_moved_above_its_shoulder_is_a_raised_hand_on_that_side(real_pose) -> None:
    left_up = with_point(real_pose, LEFT_WRIST, y=real_pose[LEFT_SHOULDER].y - 0.1, visibility=0.9)
    right_up = with_point(real_pose, RIGHT_WRIST, y=real_pose[RIGHT_SHOULDER].y - 0.1, visibility=0.9)
    both = with_point(left_up, RIGHT_WRIST, y=real_pose[RIGHT_SHOULDER].y - 0.1, visibility=0.9)
    assert raised_hands(left_up, 0.5) == "left"
    assert raised_hands(right_up, 0.5) == "right"
    assert raised_hands(both, 0.5) == "both"
    faint = with_point(real_pose, LEFT_WRIST, y=real_pose[LEFT_SHOULDER].y - 0.1, visibility=0.2)
    assert raised_hands(faint, 0.5) == "none", "a barely visible wrist raised a hand"


def test_one_noisy_frame_raises_no_hand_but_a_held_one_does(real_pose) -> None:
    window = Window(CFG)
    up = with_point(real_pose, RIGHT_WRIST, y=real_pose[RIGHT_SHOULDER].y - 0.1, visibility=0.9)
    t = 0.0
    for pose in [real_pose, real_pose, up, real_pose, real_pose]:
        t += 0.1
        window.add(Frame(t=t, face=True, body=True, pose=pose))
        assert not window.observation(t).hand_raised
    for _ in range(CFG.hand_frames):
        t += 0.1
        window.add(Frame(t=t, face=True, body=True, pose=up))
    obs = window.observation(t)
    assert obs.hand_raised and obs.hand_raise_side == "right"


def test_gaze_follows_yaw_and_vanishes_without_a_face() -> None:
    window = Window(CFG)
    for i in range(10):
        window.add(Frame(t=i * 0.1, face=True, yaw_deg=-36.0))
    assert window.observation(0.9).gaze_on_robot == pytest.approx(0.2)
    empty = Window(CFG)
    for i in range(10):
        empty.add(Frame(t=i * 0.1, face=False))
    obs = empty.observation(0.9)
    assert obs.gaze_on_robot == 0.0 and not obs.face_detected


@pytest.mark.parametrize("fps", [5, 10, 30])
def test_one_missed_frame_is_not_a_child_leaving_and_a_glimpse_is_not_a_return(fps) -> None:
    window, step = Window(CFG), 1 / fps
    t = 0.0
    for i in range(int(2 * fps)):  # 2 s facing the robot, one frame missing the face
        t = i * step
        window.add(Frame(t=t, face=i != fps, yaw_deg=-36.0))
        assert window.observation(t).face_now is (i >= CFG.current_sec * fps - 1e-6), (i, t)
    assert window.observation(t).gaze_now == pytest.approx(0.2)
    left = t + step
    for i in range(int(2 * fps)):  # gone for 2 s, with one frame that thinks it saw a face
        t = left + i * step
        window.add(Frame(t=t, face=i == fps // 2, yaw_deg=-36.0))
    obs = window.observation(t)
    assert obs.face_now is False and obs.gaze_now == 0.0
    assert obs.face_absent_sec == pytest.approx(t - left)


# the service ----------------------------------------------------------------

def snapshot(*roots: Path) -> set[str]:
    return {str(p) for root in roots for p in root.rglob("*")}


def test_service_publishes_small_observations_and_writes_no_file(tmp_path: Path, router, open_peer, spawn, heedful_env) -> None:
    frames_dir, home, tmpdir = tmp_path / "frames", tmp_path / "home", tmp_path / "tmp"
    for d in (frames_dir, home, tmpdir):
        d.mkdir()
    face = images.astronaut()
    for i in range(30):
        image = face if i < 20 else images.blank()
        cv2.imwrite(str(frames_dir / f"{i:03d}.png"), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))
    env = dict(heedful_env, HOME=str(home), TMPDIR=str(tmpdir))
    env.setdefault("HEEDFUL_MODELS", str(Path.home() / ".cache" / "heedful" / "models"))
    before = snapshot(home, tmpdir, frames_dir)
    sizes: list[int] = []
    observations: Inbox[m.Observation] = Inbox()
    watcher = open_peer()

    def on_sample(sample: zenoh.Sample) -> None:
        sizes.append(len(sample.payload.to_bytes()))
        if str(sample.key_expr) == topics.OBSERVATION.key("marty-1"):
            observations.put(topics.OBSERVATION.decoder.decode(sample.payload.to_bytes()))

    watcher.declare_subscriber(topics.robot_keys(), on_sample)
    sensing = spawn("sensing", "--connect", router, "--robot-id", "marty-1", "--images", str(frames_dir), "--fps", "10", env=env)
    assert sensing.proc.wait(timeout=90) == 0, sensing.stderr[-20:]
    seen = []
    while (obs := observations.get(0.5)) is not None:
        seen.append(obs)
    assert seen, "no observation was published"
    assert any(o.face_detected and o.body_detected for o in seen)
    assert max(sizes) < 4096, f"a message of {max(sizes)} bytes"
    assert snapshot(home, tmpdir, frames_dir) == before, "the service wrote a file"
    assert not any(
        p
        for p in Path(heedful_env["HEEDFUL_DATA"]).parent.rglob("*")
        if p.suffix in {".png", ".jpg", ".npy", ".raw"} and "frames" not in str(p)
    )


def test_a_video_file_source_yields_its_frames_with_their_times(tmp_path: Path) -> None:
    from heedful.services.sensing import sources

    path = tmp_path / "child.avi"
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), 10, (512, 512))
    for _ in range(12):
        writer.write(cv2.cvtColor(images.astronaut(), cv2.COLOR_RGB2BGR))
    writer.release()
    frames = list(sources.frames(SensingConfig(source="video", path=str(path), realtime=False)))
    assert len(frames) == 12 and frames[0][0].shape == (480, 480, 3)  # shrunk to fit 640x480
    assert [round(t, 2) for _, t in frames[:3]] == [0.0, 0.1, 0.2]


def test_a_missing_video_or_folder_is_a_clear_config_error(tmp_path: Path) -> None:
    from heedful.services.sensing import sources
    from heedful.shared.errors import ConfigError

    for config in (SensingConfig(source="video", path=str(tmp_path / "none.mp4")), SensingConfig(source="images", path=str(tmp_path))):
        with pytest.raises(ConfigError, match="sensing.path"):
            next(sources.frames(config))
