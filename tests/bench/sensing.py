"""Sensing benchmark (not a test): MediaPipe per-frame cost at 640x480 on one core.

    ./run bench sensing [--frames N]

Prints frames per second and per-frame latency (p50, p95) for the face model
alone, the pose model alone and both, on a real photograph moving slightly
from frame to frame (so the trackers work as on a camera), and the process's
peak memory. The process is pinned to one core.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from heedful.services.sensing.detector import Detector  # noqa: E402
from tests import images  # noqa: E402


def frames(n: int) -> list[np.ndarray]:
    base = cv2.copyMakeBorder(images.astronaut(), 0, 0, 64, 64, cv2.BORDER_REPLICATE)  # 640 wide
    base = cv2.resize(base, (640, 480))
    return [images.shifted(base, int(6 * np.sin(i / 5)), angle=2 * np.sin(i / 7)) for i in range(n)]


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=300)
    parser.add_argument("--pose", choices=["lite", "full"], default="lite")
    args = parser.parse_args()
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    clip = frames(args.frames)
    print(f"640x480, {args.frames} frames, pinned to one core (cores available to MediaPipe: {len(os.sched_getaffinity(0))})")
    for name, kw in (("face", dict(face=True, pose=False)), ("pose", dict(face=False, pose=True)), ("both", dict(face=True, pose=True))):
        with Detector(pose_model=args.pose, **kw) as detector:
            measure(name, detector, clip)
    print(f"  peak memory {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB (resident, whole process)")


if __name__ == "__main__":
    main()
