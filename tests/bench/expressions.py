"""Expression cues benchmark (not a test): blendshape scores on every real face
image available offline, through sensing's own Detector and Window (issue 31).

    .venv/bin/python tests/bench/expressions.py [--lfw N] [--hold SEC]

The faces: scikit-image's astronaut (and mirrored, and turned 50 degrees by
tests/images.py), Matplotlib's Grace Hopper portrait, scikit-image's
cameraman (a small face in profile), and the hundred 25x25 grey face crops of
scikit-image's LFW subset, enlarged to 512x512 (none is a child; none is
labelled with its expression; the LFW crops cut the forehead off at the
brows). Each is held for ``--hold`` seconds (15) at 10 fps in video mode, as
a camera sees a child sitting still; shorter than the resting score's minimum
(10 s), only the per-frame figures are measured.

Printed: per face set the ranges (min, median, 95th percentile, max) of each
frame's frown, eyes-closed and jaw-open scores; the share of faces with a
frame at or above the frown score (``frown_at``, the absolute rule); and the
share of faces whose observations at the end (the window's ``frowning``, with
the child's own resting score) reach the engagement's ``frowning`` share
(the rule in use), with eyes_closed_sec and yawning.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import numpy as np  # noqa: E402
import skimage.data  # noqa: E402

from heedful.services.engagement.config import EngagementConfig  # noqa: E402
from heedful.services.sensing.config import SensingConfig  # noqa: E402
from heedful.services.sensing.detector import Detector  # noqa: E402
from heedful.services.sensing.window import Window  # noqa: E402
from tests import images  # noqa: E402

FPS, HOLD_SEC = 10, 15.0


def faces(lfw: int) -> dict[str, dict[str, np.ndarray]]:
    astronaut = images.astronaut()
    sets = {
        "photographs": {
            "astronaut": astronaut, "astronaut mirrored": np.ascontiguousarray(astronaut[:, ::-1]),
            "astronaut turned": images.turned(-50.0), "grace hopper": images.grace_hopper(),
            "cameraman": np.ascontiguousarray(np.stack([skimage.data.camera()] * 3, axis=-1)),
        },
        "lfw crops": {f"lfw {i}": images.lfw_face(i) for i in range(lfw)},
    }
    return sets


def spread(values: list[float]) -> str:
    if not values:
        return "none"
    xs = sorted(values)
    return f"min {xs[0]:.3f}  p50 {statistics.median(xs):.3f}  p95 {xs[int(0.95 * (len(xs) - 1))]:.3f}  max {xs[-1]:.3f}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lfw", type=int, default=100, help="how many LFW faces (of 100)")
    parser.add_argument("--hold", type=float, default=HOLD_SEC, help="seconds each face is held")
    args = parser.parse_args()
    cfg, engagement = SensingConfig(), EngagementConfig()
    t = 0.0
    with Detector(pose=False) as detector:
        for label, named in faces(args.lfw).items():
            scores: dict[str, list[float]] = {"frown": [], "eyes closed": [], "jaw open": []}
            found, absolute, in_use, closed, yawned = 0, 0, 0, 0, 0
            for image in named.values():
                window, start = Window(cfg), t
                frames = []
                for _ in range(int(args.hold * FPS)):
                    t += 1 / FPS
                    frame = detector.process(image, t)
                    window.add(frame)
                    if frame.face:
                        frames.append(frame)
                if len(frames) < args.hold * FPS / 2:
                    continue
                found += 1
                settled = frames[5:]  # video mode: the first frames after a cut find no face or settle
                scores["frown"] += [f.frown for f in settled]
                scores["eyes closed"] += [f.eyes_closed for f in settled]
                scores["jaw open"] += [f.jaw_open for f in settled]
                absolute += any(f.frown >= cfg.frown_at for f in settled)
                obs = window.observation(t)
                in_use += obs.frowning >= engagement.struggling.frowning
                # Frame-level before the resting score is known, the rule in use once it is.
                closed += (obs.eyes_closed_sec >= engagement.tired_eyes_closed_sec if args.hold >= cfg.resting_min_sec
                           else any(f.eyes_closed >= cfg.eyes_closed_at for f in settled[-10:]))
                yawned += obs.yawning
                del start
            print(f"\n{label}: a face in {found} of {len(named)}")
            for name, values in scores.items():
                print(f"  {name:12s} per frame: {spread(values)}")
            print(f"  faces with a frame at frown score >= {cfg.frown_at} (the absolute rule): {absolute}/{found}")
            if args.hold >= cfg.resting_min_sec:
                print(f"  faces frowning at the end (own resting score, share >= {engagement.struggling.frowning}): {in_use}/{found}")
            else:
                print(f"  the rule in use is not measured: each face is held {args.hold:g} s, less than the resting score needs")
            print(f"  faces with eyes closed >= {engagement.tired_eyes_closed_sec} s: {closed}/{found}; yawning: {yawned}/{found}")


if __name__ == "__main__":
    main()
