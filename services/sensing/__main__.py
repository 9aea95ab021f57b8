"""``heedful sensing``: camera (or video, or images) in, observations out.

A reader thread takes the frames the schedule wants from the source into a
one-slot ring (when processing falls behind, the newest frame wins); a
worker thread runs MediaPipe on them (the pose model only where the schedule
says) and tells the schedule what it saw; the
service thread publishes an observation of the sliding window twice a
second. Frames never leave memory.
"""

from __future__ import annotations

import argparse
import logging
import threading
import time
from collections.abc import Sequence

import numpy as np

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Latest, Received
from heedful.shared.config import override
from heedful.shared.errors import HeedfulError, SensingError
from heedful.shared.service import Service
from heedful.shared.service import main as run_service

from . import sources
from .config import SensingConfig
from .detector import Detector
from .schedule import Schedule
from .window import Window

log = logging.getLogger(__name__)


class Sensing:
    """Reader, worker and window; the service thread calls :meth:`observation`."""

    def __init__(self, config: SensingConfig, detector: Detector) -> None:
        self.config = config
        self.detector = detector
        self.window = Window(config)
        self.schedule = Schedule(config.process_fps, config.idle_after_sec)
        self.ring: Latest[tuple[np.ndarray, float]] = Latest(1)
        self.lock = threading.Lock()
        self.done = threading.Event()
        self.processed = 0
        self.error: Exception | None = None
        #: Wall-clock time of the source's time zero.
        self.zero = time.time()
        self.clock_offset = 0.0

    def read(self, stop: threading.Event) -> None:
        """Reader thread: frames into the ring."""
        try:
            self.zero = time.time()
            for frame in sources.frames(self.config, self.wants):
                if stop.is_set():
                    break
                self.ring.put(frame)
        except Exception as exc:  # noqa: BLE001 - any source failure ends sensing non-zero
            self.error = exc
        finally:
            self.done.set()

    def wants(self, t: float) -> bool:
        """Whether the models look at the frame taken at ``t`` (the reader asks before decoding it)."""
        with self.lock:
            return self.schedule.wants(t)

    def work(self, stop: threading.Event) -> None:
        """Worker thread: MediaPipe on the newest frame."""
        while not stop.is_set():
            item = self.ring.get(timeout=0.1)
            if item is None:
                if self.done.is_set():
                    return
                continue
            rgb, t = item
            with self.lock:
                pose = self.schedule.pose(t)
            try:
                features = self.detector.process(rgb, t, pose=pose)
            except Exception as exc:  # noqa: BLE001 - a failing detector ends sensing non-zero, for systemd to restart
                self.error = exc
                return
            finally:
                del rgb, item  # the frame goes no further than this
            with self.lock:
                self.window.add(features)
                self.schedule.saw(t, features.face or features.body)
                self.processed += 1

    def speech(self, item: Received[m.SpeechEnergy]) -> None:
        with self.lock:
            self.window.speech(item.msg.energy, item.msg.t)

    def observation(self) -> m.Observation:
        with self.lock:
            now = time.time() - self.zero
            return self.window.observation(now, wall_offset=self.zero)


def run(config: SensingConfig, bus: Bus, stop: threading.Event) -> None:
    """Publish observations until ``stop`` (or until a file source ends)."""
    with Detector(pose_model=config.pose_model, expressions=config.expressions) as detector:
        sensing = Sensing(config, detector)
        bus.subscribe(topics.SPEECH_ENERGY, sensing.speech)
        publish = bus.publisher(topics.OBSERVATION).put
        threads = [threading.Thread(target=sensing.read, args=(stop,), name="sensing-reader", daemon=True),
                   threading.Thread(target=sensing.work, args=(stop,), name="sensing-worker", daemon=True)]
        for thread in threads:
            thread.start()
        log.info("sensing from %s %s", config.source, config.path or config.camera)
        bus.ready()
        next_at = time.monotonic()
        while not stop.is_set():
            next_at += config.publish_every_sec
            stop.wait(max(0.0, next_at - time.monotonic()))
            if sensing.processed:
                publish(sensing.observation())
            if sensing.error is not None:
                error = sensing.error
                raise error if isinstance(error, HeedfulError) else SensingError(f"{type(error).__name__}: {error}") from error
            if not threads[1].is_alive():
                if config.source == "camera":  # a live camera never just ends
                    raise SensingError(f"the camera source stopped after {sensing.processed} frames")
                log.info("source ended after %d frames (%d skipped by the schedule, %d dropped while busy)", sensing.processed,
                         sensing.schedule.offered - sensing.schedule.wanted, sensing.ring.dropped)
                break
        bus.count("frames", sensing.processed)
        bus.count("frames_dropped", sensing.ring.dropped)
        bus.count("frames_skipped", sensing.schedule.offered - sensing.schedule.wanted)
        bus.count("frames_without_pose", sensing.schedule.rested)
        for thread in threads:
            thread.join(timeout=2)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--camera", type=int, metavar="INDEX", help="OpenCV camera index (default 0)")
    source.add_argument("--video", metavar="FILE")
    source.add_argument("--images", metavar="DIR")
    parser.add_argument("--fps", type=float, help="frame rate of an image folder")
    parser.add_argument("--loop", action="store_true", help="replay a file source forever")
    parser.add_argument("--pose", choices=["lite", "full"], help="pose model")
    parser.add_argument("--process-fps", type=float, metavar="FPS", help="frames per second MediaPipe looks at (default 10)")


def apply(config: SensingConfig, args: argparse.Namespace) -> SensingConfig:
    source = "camera" if args.camera is not None else "video" if args.video else "images" if args.images else None
    return override(config, source=source, camera=args.camera, path=args.video or args.images or None,
                    fps=args.fps or None, loop=True if args.loop else None, pose_model=args.pose or None,
                    process_fps=args.process_fps or None)


SERVICE = Service(name="sensing", summary="Turn camera frames into engagement observations.", config_type=SensingConfig,
                  run=run, add_arguments=add_arguments, apply=apply, announces_ready=True)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful sensing``."""
    return run_service(SERVICE, argv)
