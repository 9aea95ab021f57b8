"""Dashboard benchmark (not a test): how long a trigger takes from the bus to
the page's live feed with a classroom of robots, and how much the feed sends.

    ./run bench dashboard [--robots N] [--triggers N]

Starts a Zenoh router here and ``heedful dashboard`` as its own process; every
robot publishes observations at the sensing service's pace (2 Hz), triggers
go to robots in turn, and a reader of ``/api/events`` (the page's feed) notes
when each trigger's card arrives. Absolute times are noisy on a shared
machine; the issue's target is under a second.
"""

from __future__ import annotations

import argparse
import json
import os
import queue
import statistics
import subprocess
import sys
import threading
import time
from pathlib import Path

import httpx
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, free_port

REPO = Path(__file__).resolve().parent.parent.parent


def session_config(mode: str, *, listen: list[str] = (), connect: list[str] = ()) -> zenoh.Config:
    conf = zenoh.Config()
    conf.insert_json5("mode", f'"{mode}"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("listen/endpoints", json.dumps(list(listen)))
    conf.insert_json5("connect/endpoints", json.dumps(list(connect)))
    return conf


def observation(t: float) -> m.Observation:
    return m.Observation(face_detected=True, gaze_on_robot=0.8, head_yaw_deg=2.0, head_pitch_deg=0.0, head_moving=False,
                         body_detected=True, hand_raised=False, no_movement_sec=1.0, window_start=t - 5, window_end=t, frames=150)


def read_feed(url: str, arrivals: queue.Queue[tuple[float, dict]], sizes: list[int], stop: threading.Event) -> None:
    """The page's side: every pushed view, with the time it arrived (until the server stops)."""
    try:
        with httpx.Client(timeout=None) as client, client.stream("GET", url) as response:
            for line in response.iter_lines():
                if stop.is_set():
                    return
                if line.startswith("data: "):
                    sizes.append(len(line))
                    arrivals.put((time.time(), json.loads(line[6:])))
    except httpx.HTTPError:
        return


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=10)
    parser.add_argument("--triggers", type=int, default=40)
    args = parser.parse_args()
    endpoint, port = f"tcp/127.0.0.1:{free_port()}", free_port()
    robots = [f"room-{i:02d}" for i in range(1, args.robots + 1)]
    env = dict(os.environ, HEEDFUL_ZENOH_CONFIG=str(REPO / "zenoh.json5"))
    with zenoh.open(session_config("router", listen=[endpoint])), \
            zenoh.open(session_config("peer", connect=[endpoint], listen=["tcp/127.0.0.1:0"])) as session:
        dashboard = subprocess.Popen([sys.executable, "-m", "heedful.services.cli", "dashboard", "--connect", endpoint,
                                      "--port", str(port), "--log-level", "WARNING"], env=env, cwd=REPO)
        try:
            deadline = time.monotonic() + 30
            while True:
                try:
                    httpx.get(f"http://127.0.0.1:{port}/api/robots", timeout=1)
                    break
                except httpx.HTTPError:
                    if time.monotonic() > deadline:
                        raise SystemExit("the dashboard did not start in 30 s") from None
                    time.sleep(0.2)
            cameras = {robot: Bus(session, "sensing", robot).publisher(topics.OBSERVATION) for robot in robots}
            engagement = {robot: Bus(session, "engagement", robot).publisher(topics.TRIGGER) for robot in robots}
            arrivals: queue.Queue[tuple[float, dict]] = queue.Queue()
            sizes: list[int] = []
            stop = threading.Event()
            threading.Thread(target=read_feed, args=(f"http://127.0.0.1:{port}/api/events", arrivals, sizes, stop), daemon=True).start()

            def film() -> None:
                while not stop.wait(0.5):
                    for camera in cameras.values():
                        camera.put(observation(time.time()))

            threading.Thread(target=film, daemon=True).start()
            time.sleep(2.0)  # the cards appear and the feed settles before the figures start
            started, sent = time.time(), {}
            delays: list[float] = []
            for i in range(args.triggers):
                robot = robots[i % len(robots)]
                trigger_id = f"t-bench{i:04d}"
                sent[trigger_id] = time.time()
                engagement[robot].put(m.Trigger(id=trigger_id, robot_id=robot, type="head_turned", priority=4,
                                                observation=observation(time.time()), t=time.time()))
                deadline = time.monotonic() + 5
                while trigger_id in sent and time.monotonic() < deadline:
                    try:
                        at, view = arrivals.get(timeout=0.1)
                    except queue.Empty:
                        continue
                    for card in view["robots"]:
                        if card["trigger"] and card["trigger"]["id"] in sent:
                            delays.append(at - sent.pop(card["trigger"]["id"]))
                time.sleep(0.2)
            elapsed = time.time() - started
            stop.set()
        finally:
            dashboard.terminate()
            dashboard.wait(timeout=10)
    print(f"{args.robots} robots at 2 Hz, {args.triggers} triggers, one page reading the feed:")
    if len(delays) >= 2:
        q = statistics.quantiles(delays, n=20)
        print(
            f"  bus to feed   p50 {statistics.median(delays) * 1000:6.0f} ms   p95 {q[18] * 1000:6.0f} ms   "
            f"max {max(delays) * 1000:6.0f} ms"
        )
    print(f"  arrived       {len(delays)} of {args.triggers} within 5 s")
    print(f"  feed          {sum(sizes) / elapsed / 1000:6.1f} kB/s, {len(sizes) / elapsed:5.1f} pushes/s")


if __name__ == "__main__":
    main()
