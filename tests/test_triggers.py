"""Trigger times on real video over real Zenoh with real MediaPipe, and the
same motion at any frame rate.

The clip is made from real photographs with known event times: the child
fidgets, then sits still, then turns their head away, then leaves. Each
trigger must fire its own duration after the event it measures (the paper's
3 s for face_absent, 10 s for no_movement; head_turned within 1 s).
"""

from __future__ import annotations

import time

import pytest
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Inbox

from . import images
from .clips import Clip, Scene, drifting, fidgeting, held

pytestmark = pytest.mark.slow

#: When each event happens in the clip (seconds into the video).
STILL_AT, TURN_AT, LEAVE_AT, END_AT = 2.0, 14.0, 20.0, 26.0
#: (trigger, event it measures from, expected delay, tolerance)
EXPECTED = {
    "no_movement": (STILL_AT, 10.0, 0.5),
    "head_turned": (TURN_AT, 0.5, 0.5),
    "face_absent": (LEAVE_AT, 3.0, 0.5),
}


def child_clip() -> Clip:
    face = images.astronaut()
    return Clip([
        Scene(0.0, fidgeting(face), "fidgeting"),
        Scene(STILL_AT, held(face), "sitting still"),
        Scene(TURN_AT, held(images.turned()), "head turned away"),
        Scene(LEAVE_AT, held(images.empty_scene()), "gone"),
    ], END_AT)


def run_clip(tmp_path, router, open_peer, spawn, heedful_env, fps: float) -> dict[str, float]:
    """Play the clip to sensing and engagement; the delay of each first trigger from its event."""
    video = child_clip().write(tmp_path / f"child-{fps:g}.avi", fps)
    host = tmp_path / "host.toml"
    # Without a gateway each trigger waits for its fallback; keep that short so
    # one trigger's wait does not hold back the next.
    host.write_text('[engagement]\nresponse_timeout_sec = 1.0\n')
    env = dict(heedful_env, HEEDFUL_CONFIG=str(host))
    watcher = open_peer()
    fired: Inbox[m.Trigger] = Inbox()
    watcher.declare_subscriber(topics.TRIGGER.key("marty-1"), lambda s: fired.put(topics.TRIGGER.decoder.decode(s.payload.to_bytes())))
    alive: Inbox[zenoh.Sample] = Inbox()
    watcher.liveliness().declare_subscriber(topics.alive_key("marty-1", "engagement"), alive.put, history=True)
    spawn("engagement", "--connect", router, "--robot-id", "marty-1", env=env)
    assert alive.get(20) is not None, "engagement did not come up"
    sensing = spawn("sensing", "--connect", router, "--robot-id", "marty-1", "--video", str(video), env=env)
    sensing.wait_stderr("sensing from", timeout=60)
    zero = time.time()  # the video starts playing as sensing logs this line
    assert sensing.proc.wait(timeout=END_AT + 60) == 0, sensing.stderr[-20:]
    first: dict[str, float] = {}
    while (trigger := fired.get(1.0)) is not None:
        first.setdefault(trigger.type, trigger.t - zero)
    delays = {kind: round(first[kind] - at, 2) for kind, (at, _, _) in EXPECTED.items() if kind in first}
    print(f"\n{fps:g} fps: triggers at {sorted((round(t, 2), k) for k, t in first.items())}; delays {delays}")
    return delays


@pytest.mark.parametrize("fps", [5, 15])
def test_each_trigger_fires_its_duration_after_its_event(fps, tmp_path, router, open_peer, spawn, heedful_env) -> None:
    delays = run_clip(tmp_path, router, open_peer, spawn, heedful_env, fps)
    for kind, (_at, expected, tolerance) in EXPECTED.items():
        assert kind in delays, f"{kind} never fired at {fps} fps ({delays})"
        assert abs(delays[kind] - expected) <= tolerance, (
            f"{kind} fired {delays[kind]} s after its event at {fps} fps, wanted {expected} ± {tolerance}"
        )


# the same motion at any frame rate -------------------------------------------

DRIFT_AT, DRIFT_END, MOTION_END = 2.0, 4.0, 7.0


def motion_clip() -> Clip:
    """Still, then a slow steady drift (15 px/s and 2 deg/s, too slow for any one frame to show), then still."""
    face = images.astronaut()
    return Clip([Scene(0.0, held(face)), Scene(DRIFT_AT, drifting(face, 15.0, 2.0, DRIFT_END - DRIFT_AT))], MOTION_END)


def observe(frames: list[tuple[float, object]], fps: float) -> dict[float, m.Observation]:
    """Real MediaPipe on each frame; an observation every half second, as the service takes them."""
    from heedful.services.sensing.config import SensingConfig
    from heedful.services.sensing.detector import Detector
    from heedful.services.sensing.window import Window

    window, out = Window(SensingConfig()), {}
    ticks = [k / 2 for k in range(1, int(MOTION_END * 2))]
    with Detector(pose_model="lite") as detector:
        for i, (t, rgb) in enumerate(frames):
            window.add(detector.process(rgb, t))
            following = frames[i + 1][0] if i + 1 < len(frames) else MOTION_END
            for tick in ticks:
                if t <= tick + 1e-6 < following:
                    out[tick] = window.observation(tick)
    return out


def test_the_same_motion_gives_the_same_verdicts_at_5_10_15_and_30_fps() -> None:
    recorded = motion_clip().frames(30)  # the motion, recorded once at 30 fps
    seen = {fps: observe(recorded[:: 30 // fps], fps) for fps in (5, 10, 15, 30)}
    for fps, observations in seen.items():
        rates = [o.fps for t, o in observations.items() if t >= 1.0]
        assert all(abs(rate - fps) < 0.5 for rate in rates), (fps, rates)
        print(f"\n{fps:2d} fps: head_moving at {[t for t, o in observations.items() if o.head_moving]}, "
              f"no_movement_sec at the end {observations[MOTION_END - 0.5].no_movement_sec:.2f}")
    # Away from the start and end of the drift (a speed needs a span), every rate agrees.
    for t in sorted(seen[30]):
        if t < 1.5 or abs(t - DRIFT_AT) < 0.6 or abs(t - DRIFT_END) < 1.1:
            continue
        verdicts = {fps: observations[t].head_moving for fps, observations in seen.items()}
        assert len(set(verdicts.values())) == 1, f"head_moving at {t} s differs by frame rate: {verdicts}"
        assert verdicts[30] == (DRIFT_AT < t < DRIFT_END + 1.0), (t, verdicts)
    ends = {fps: observations[MOTION_END - 0.5].no_movement_sec for fps, observations in seen.items()}
    still_for = MOTION_END - 0.5 - DRIFT_END
    assert all(abs(v - still_for) <= 0.5 for v in ends.values()), ends
    assert max(ends.values()) - min(ends.values()) <= 0.3, ends
