"""Expression cues on real video over real Zenoh with real MediaPipe (issue 31), made
the way the trigger clips are (tests/test_triggers.py).

No photograph of a child frowning is available offline, so the clip cuts from a
resting face (Grace Hopper's portrait, which MediaPipe scores with its brows at
rest) to a face it scores with both brows down (face 23 of scikit-image's LFW
subset). With a quiz context that says the child got two wrong in a row, the
frown is what makes ``struggling`` fire; before the cut nothing does.
"""

from __future__ import annotations

import time

import msgspec
import pytest
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Inbox

from . import images
from .clips import Clip, Scene, held

pytestmark = pytest.mark.slow

FROWN_AT, END_AT = 14.0, 20.0


def frown_clip() -> Clip:
    return Clip([Scene(0.0, held(images.grace_hopper()), "resting"), Scene(FROWN_AT, held(images.lfw_face(23)), "brows down")], END_AT)


@pytest.mark.parametrize("fps", [5, 15])
def test_a_frown_after_two_wrong_answers_fires_struggling(fps, tmp_path, router, open_peer, spawn, heedful_env) -> None:
    video = frown_clip().write(tmp_path / f"frown-{fps}.avi", fps)
    host = tmp_path / "host.toml"
    # Only the frown may fire it here: the quiet and no_answer clocks are far away, stillness is off.
    host.write_text('[engagement]\nresponse_timeout_sec = 1.0\nno_answer_sec = 300\noff = ["no_movement"]\n'
                    '[engagement.struggling]\nquiet_sec = 300\n')
    env = dict(heedful_env, HEEDFUL_CONFIG=str(host))
    watcher = open_peer()
    fired: Inbox[m.Trigger] = Inbox()
    seen: Inbox[m.Observation] = Inbox()
    watcher.declare_subscriber(topics.TRIGGER.key("marty-1"), lambda s: fired.put(topics.TRIGGER.decoder.decode(s.payload.to_bytes())))
    watcher.declare_subscriber(topics.OBSERVATION.key("marty-1"),
                               lambda s: seen.put(topics.OBSERVATION.decoder.decode(s.payload.to_bytes())))
    alive: Inbox[zenoh.Sample] = Inbox()
    watcher.liveliness().declare_subscriber(topics.alive_key("marty-1", "engagement"), alive.put, history=True)
    spawn("engagement", "--connect", router, "--robot-id", "marty-1", env=env)
    assert alive.get(20) is not None, "engagement did not come up"
    quiz = watcher.declare_publisher(topics.QUIZ_CONTEXT.key("marty-1"))
    sensing = spawn("sensing", "--connect", router, "--robot-id", "marty-1", "--video", str(video), env=env)
    sensing.wait_stderr("sensing from", timeout=60)
    zero = time.time()  # the video starts playing as sensing logs this line
    stuck = m.QuizContext(session_id="s-c11d", state="waiting", question_id="q-1", question="What is 7 + 5?", topic="addition",
                          spoken_at=zero, wrong_streak=2, accepted_answers=["12"], t=zero)
    quiz.put(msgspec.msgpack.encode(stuck))
    assert sensing.proc.wait(timeout=END_AT + 60) == 0, sensing.stderr[-20:]
    triggers = []
    while (trigger := fired.get(1.0)) is not None:
        triggers.append(trigger)
    observations = []
    while (obs := seen.get(0.1)) is not None:
        observations.append(obs)
    struggling = [t for t in triggers if t.type == "struggling"]
    print(f"\n{fps} fps: triggers {[(t.type, round(t.t - zero, 2), t.cues) for t in triggers]}")
    resting = [o for o in observations if o.window_end - zero < FROWN_AT - 0.5]
    assert resting and max(o.frowning for o in resting) == 0.0, [o.frowning for o in resting]
    assert all(o.eyes_closed_sec == 0.0 and not o.yawning for o in observations)
    assert struggling, f"struggling never fired at {fps} fps: {[(t.type, round(t.t - zero, 2)) for t in triggers]}"
    # Measured on the video's clock (the observation's source_sec), so a loaded machine does not move it:
    # the scores settle within a few frames, then the frown must fill half the 5 s window.
    delay = struggling[0].observation.source_sec - FROWN_AT
    print(f"{fps} fps: struggling {delay:.2f} s of video after the frown ({struggling[0].t - zero - FROWN_AT:.2f} s by the wall clock)")
    assert 2.0 <= delay <= 4.0, f"struggling fired {delay:.2f} s of video after the frown at {fps} fps"
    assert struggling[0].cues == ["wrong_streak", "frowning"] and struggling[0].observation.frowning >= 0.5
