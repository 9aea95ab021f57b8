"""Where frames come from: a webcam, a video file, or a folder of images.

Frames are RGB arrays that live only in memory: nothing here writes a frame
anywhere, and nothing downstream publishes one.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import cv2
import numpy as np

from heedful.shared.errors import ConfigError, SensingError

from .config import SensingConfig

log = logging.getLogger(__name__)

IMAGE_SUFFIXES = {".png", ".jpg", ".jpeg", ".bmp", ".webp"}


def _fit(rgb: np.ndarray, width: int, height: int) -> np.ndarray:
    """Shrink frames larger than the configured size, keeping their shape."""
    h, w = rgb.shape[:2]
    scale = min(width / w, height / h, 1.0)
    return rgb if scale >= 1.0 else cv2.resize(rgb, (int(w * scale), int(h * scale)), interpolation=cv2.INTER_AREA)


#: Told each frame's time before it is decoded; a frame it does not want is skipped.
Wanted = Callable[[float], bool]


def _everything(_t: float) -> bool:
    return True


def frames(config: SensingConfig, wanted: Wanted = _everything) -> Iterator[tuple[np.ndarray, float]]:
    """(RGB frame, seconds since the source started) pairs from the configured source.

    Frames come at the source's own pace; those ``wanted`` refuses are read
    past (to keep the time) but not decoded, which is most of their cost.
    """
    if config.source == "images":
        yield from _images(config, wanted)
    else:
        yield from _capture(config, wanted)


def _images(config: SensingConfig, wanted: Wanted) -> Iterator[tuple[np.ndarray, float]]:
    folder = Path(config.path)
    paths = sorted(p for p in folder.iterdir() if p.suffix.lower() in IMAGE_SUFFIXES) if folder.is_dir() else []
    if not paths:
        raise ConfigError("sensing.path", f"{folder} is not a folder of images")
    start = time.monotonic()
    i = 0
    while True:
        for path in paths:
            t = i / config.fps
            if config.realtime:
                time.sleep(max(0.0, start + t - time.monotonic()))
            if not wanted(t):
                i += 1
                continue
            bgr = cv2.imread(str(path), cv2.IMREAD_COLOR)
            if bgr is None:
                log.warning("skipping %s: not an image", path.name)
                continue
            yield _fit(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), config.width, config.height), t
            i += 1
        if not config.loop:
            return


#: How often a camera that stopped giving frames is tried again.
REOPEN_EVERY_SEC = 0.5


def camera_frames(open_capture: Callable[[], cv2.VideoCapture], config: SensingConfig,
                  wanted: Wanted = _everything) -> Iterator[tuple[np.ndarray, float]]:
    """Frames from a live camera, reopened when it stops giving them (unplugged, driver reset).

    A live camera never just ends: after ``camera_reopen_sec`` of failed
    reopening it raises ``SensingError``, so the service exits non-zero and
    systemd restarts it.
    """
    start = time.monotonic()
    capture = open_capture()
    if not capture.isOpened():
        raise ConfigError("sensing.camera", f"cannot open camera {config.camera}")
    capture.set(cv2.CAP_PROP_FRAME_WIDTH, config.width)
    capture.set(cv2.CAP_PROP_FRAME_HEIGHT, config.height)
    lost_at: float | None = None
    try:
        while True:
            # grab() takes the frame off the camera; only retrieve() decodes it.
            if capture.isOpened() and capture.grab():
                lost_at = None
                t = time.monotonic() - start
                if not wanted(t):
                    continue
                ok, bgr = capture.retrieve()
                if ok:
                    yield _fit(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), config.width, config.height), t
                continue
            now = time.monotonic()
            if lost_at is None:
                lost_at = now
                log.warning("camera %s gave no frame; reopening it", config.camera)
            elif now - lost_at > config.camera_reopen_sec:
                raise SensingError(f"camera {config.camera} gave no frame for {config.camera_reopen_sec:g} s and could not be reopened")
            capture.release()
            time.sleep(REOPEN_EVERY_SEC)
            capture = open_capture()
    finally:
        capture.release()


def _capture(config: SensingConfig, wanted: Wanted) -> Iterator[tuple[np.ndarray, float]]:
    if config.source == "camera":
        yield from camera_frames(lambda: cv2.VideoCapture(config.camera), config, wanted)
        return
    target: int | str = config.path
    if config.source == "video" and not Path(config.path).is_file():
        raise ConfigError("sensing.path", f"{config.path} is not a video file")
    capture = cv2.VideoCapture(target)
    if not capture.isOpened():
        raise ConfigError("sensing.path", f"cannot open {target!r}")
    fps = capture.get(cv2.CAP_PROP_FPS) or config.fps
    start = time.monotonic()
    i = 0
    try:
        while True:
            # grab() takes the frame off the camera; only retrieve() decodes it.
            if not capture.grab():
                if config.source == "video" and config.loop:
                    capture.set(cv2.CAP_PROP_POS_FRAMES, 0)
                    continue
                return
            t = i / fps
            if config.realtime:
                time.sleep(max(0.0, start + t - time.monotonic()))
            i += 1
            if not wanted(t):
                continue
            ok, bgr = capture.retrieve()
            if not ok:
                continue
            yield _fit(cv2.cvtColor(bgr, cv2.COLOR_BGR2RGB), config.width, config.height), t
    finally:
        capture.release()
