"""Sensing benchmark (not a test): MediaPipe's cost at 640x480 on one core, and
what the schedule saves against a bare loop.

    ./run bench sensing [--frames N] [--seconds S] [--rounds R]

First the per-frame cost (frames per second, p50 and p95 latency) of the face
model alone, the pose model alone and both, on a real photograph moving
slightly from frame to frame (so the trackers work as on a camera).

Then CPU seconds per camera-second at 30 camera frames per second, side by
side in one run on the same frames: a bare loop that decodes every frame of a
30 fps video and runs both models on it, against the service's path (the
schedule picks the frames, the rest are never decoded, and the pose model
rests while nobody is there). Two clips: the child
there all along, and the child leaving halfway. CPU time is the process's
(MediaPipe's threads included) so other load on the machine changes it less
than wall time; the rounds alternate bare and scheduled and the median counts.
The process is pinned to one core.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from heedful.services.sensing import sources  # noqa: E402
from heedful.services.sensing.config import SensingConfig  # noqa: E402
from heedful.services.sensing.detector import Detector, pose_model_path  # noqa: E402
from heedful.services.sensing.schedule import Schedule  # noqa: E402
from tests import images  # noqa: E402

CAMERA_FPS = 30


def child(i: int) -> np.ndarray:
    """The child at frame ``i``: the photograph at 640x480, shifting and turning slightly."""
    base = cv2.resize(cv2.copyMakeBorder(images.astronaut(), 0, 0, 64, 64, cv2.BORDER_REPLICATE), (640, 480))
    return images.shifted(base, int(6 * np.sin(i / 5)), angle=2 * np.sin(i / 7))


def frames(n: int) -> list[np.ndarray]:
    return [child(i) for i in range(n)]


def measure(name: str, detector: Detector, clip: list[np.ndarray]) -> None:
    for i, frame in enumerate(clip[:10]):  # warm up
        detector.process(frame, i / 30)
    times = []
    start = time.perf_counter()
    for i, frame in enumerate(clip):
        t0 = time.perf_counter()
        detector.process(frame, 1 + i / 30)
        times.append(time.perf_counter() - t0)
    total = time.perf_counter() - start
    q = statistics.quantiles(times, n=100)
    print(f"  {name:10} {len(clip) / total:7.1f} fps   p50 {q[49] * 1000:6.1f} ms   p95 {q[94] * 1000:6.1f} ms")


def video(path: Path, seconds: float, leaves_at: float | None) -> Path:
    """A 30 fps MJPG video of the child, who leaves the chair at ``leaves_at`` (if given)."""
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), CAMERA_FPS, (640, 480))
    empty = images.blank((480, 640, 3))
    for i in range(int(seconds * CAMERA_FPS)):
        there = leaves_at is None or i / CAMERA_FPS < leaves_at
        writer.write(cv2.cvtColor(child(i) if there else empty, cv2.COLOR_RGB2BGR))
    writer.release()
    return path


def cpu_per_camera_second(path: Path, seconds: float, pose: str, scheduled: bool) -> tuple[float, int]:
    """(CPU seconds per camera-second, frames the models looked at) for one pass over the video."""
    config = SensingConfig(source="video", path=str(path), realtime=False, pose_model=pose)  # type: ignore[arg-type]
    plan = Schedule(config.process_fps, config.idle_after_sec)
    wanted: Callable[[float], bool] = plan.wants if scheduled else (lambda _t: True)
    looked = 0
    with Detector(pose_model=pose) as detector:
        detector.process(child(0), 0.0)  # graphs built and warm before the clock starts
        start = time.process_time()
        for rgb, t in sources.frames(config, wanted):
            frame = detector.process(rgb, 1.0 + t, pose=plan.pose(t) if scheduled else True)
            plan.saw(t, frame.face or frame.body)
            looked += 1
        used = time.process_time() - start
    return used / seconds, looked


def compare(seconds: float, rounds: int, pose: str) -> None:
    print(f"CPU seconds per camera-second at {CAMERA_FPS} fps, {seconds:g} s clips, median of {rounds} rounds (bare, then scheduled):")
    with tempfile.TemporaryDirectory() as tmp:
        for label, leaves_at in (("child there all along", None), ("child leaves halfway", seconds / 2)):
            path = video(Path(tmp) / "clip.avi", seconds, leaves_at)
            bare, scheduled = [], []
            for _ in range(rounds):
                bare.append(cpu_per_camera_second(path, seconds, pose, scheduled=False))
                scheduled.append(cpu_per_camera_second(path, seconds, pose, scheduled=True))
            b = statistics.median(c for c, _ in bare)
            s = statistics.median(c for c, _ in scheduled)
            print(f"  {label:22} bare {b:5.2f} ({bare[0][1]} frames)   scheduled {s:5.2f} ({scheduled[0][1]} frames)   ratio {s / b:4.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300, help="frames for the per-model table")
    parser.add_argument("--seconds", type=float, default=10.0, help="length of each clip for the comparison")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--pose", choices=["lite", "full"], default="lite")
    args = parser.parse_args()
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    clip = frames(args.frames)
    print(f"640x480, {args.frames} frames, pinned to one core (cores available to MediaPipe: {len(os.sched_getaffinity(0))}), "
          f"pose model {pose_model_path(args.pose).name}")
    for name, kw in (("face", dict(face=True, pose=False)), ("pose", dict(face=False, pose=True)), ("both", dict(face=True, pose=True))):
        with Detector(pose_model=args.pose, **kw) as detector:
            measure(name, detector, clip)
    del clip
    compare(args.seconds, args.rounds, args.pose)
    print(f"  peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB (resident, whole process)")


if __name__ == "__main__":
    main()
