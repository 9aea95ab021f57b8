"""Test videos from real photographs, with known event times.

A clip is a list of scenes, each a photograph (or a motion of one) held for a
stretch of seconds; it is rendered at any frame rate by sampling the same
timeline, so one "recorded" motion can be played at 5, 10, 15 or 30 fps.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from . import images


@dataclass(frozen=True)
class Scene:
    """From ``start`` seconds on, the frame at time ``t`` is ``render(t - start)``."""

    start: float
    render: Callable[[float], np.ndarray]
    what: str = ""


def held(image: np.ndarray) -> Callable[[float], np.ndarray]:
    """A photograph that does not move."""
    return lambda _t: image


def fidgeting(image: np.ndarray, px_per_sec: float = 60.0, period_sec: float = 1.0) -> Callable[[float], np.ndarray]:
    """The photograph shifting from side to side and tilting, as a child fidgeting in their seat."""

    def render(t: float) -> np.ndarray:
        phase = math.sin(2 * math.pi * t / period_sec)
        return images.shifted(image, int(round(phase * px_per_sec * period_sec / 4)), angle=3.0 * phase)

    return render


def drifting(image: np.ndarray, px_per_sec: float, deg_per_sec: float, duration_sec: float) -> Callable[[float], np.ndarray]:
    """A slow, steady shift and tilt for ``duration_sec``, then held where it ended."""

    def render(t: float) -> np.ndarray:
        t = min(t, duration_sec)
        return images.shifted(image, px_per_sec * t, angle=deg_per_sec * t)

    return render


@dataclass(frozen=True)
class Clip:
    scenes: list[Scene]
    length_sec: float

    def at(self, t: float) -> np.ndarray:
        """The RGB frame at ``t`` seconds."""
        scene = self.scenes[0]
        for candidate in self.scenes:
            if candidate.start <= t + 1e-9:
                scene = candidate
        return scene.render(t - scene.start)

    def frames(self, fps: float) -> list[tuple[float, np.ndarray]]:
        """(time, frame) at ``fps``."""
        return [(i / fps, self.at(i / fps)) for i in range(int(round(self.length_sec * fps)))]

    def write(self, path: Path, fps: float) -> Path:
        """An MJPG video of the clip at ``fps``."""
        writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), fps, (512, 512))
        for _t, rgb in self.frames(fps):
            writer.write(cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
        writer.release()
        return path
