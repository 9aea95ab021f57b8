"""Say-stop benchmark (not a test): how long after a stop, a hand raise or an
emergency stop the robot falls silent, on the issue's worst case: a
2000-character say with ``interruptible=False`` (issue 32).

    .venv/bin/python tests/bench/say_stop.py [--repeat N]

Real Piper into the WAV sink (paced as a speaker would play). Prints the time
to the first sound and "say stopped in N s" per kind of stop; give ``uptime``'s
load beside the figures: the machine is shared.
"""

from __future__ import annotations

import argparse
import os
import queue
import statistics
import tempfile
import time
from pathlib import Path

from heedful.services.speech_out.sinks import WavSink
from heedful.services.speech_out.speaker import Speaker
from heedful.services.speech_out.synth import PiperSynth
from heedful.shared import messages as m

LONG = ("Let us count all the way up to one hundred together, slowly and carefully, one number at a time, "
        "and then we will count all the way back down again ") * 16


def once(speaker: Speaker, states: queue.Queue[m.SpeechState], how: str, n: int) -> tuple[float, float]:
    """(seconds to the first sound, seconds from the stop to the end)."""
    request = m.SayRequest(id=f"say-bench-{how}-{n}", text=LONG[:1990], priority="question", interruptible=False, t=time.time())
    asked = time.time()
    speaker.say(request)
    while (state := states.get(timeout=300)).say_id != request.id or state.state != "started":
        pass
    first = time.time() - asked
    time.sleep(0.5)
    stopped = time.time()
    if how == "estop":
        speaker.emergency_stop("bench")
    else:
        speaker.stop(m.StopSpeech(reason=how, t=stopped))
    while (state := states.get(timeout=300)).say_id != request.id or state.state == "started":
        pass
    return first, (state.ended_at or time.time()) - stopped


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    states: queue.Queue[m.SpeechState] = queue.Queue()
    speaker = Speaker(PiperSynth("en_US-joe-medium"), WavSink(Path(tempfile.mkdtemp(prefix="heedful-bench-")), 20), states.put)
    print(f"load {os.getloadavg()[0]:.1f}")
    try:
        for how in ("engagement_stop", "hand_raised", "estop"):
            runs = [once(speaker, states, how, n) for n in range(args.repeat)]
            firsts, stops = [r[0] for r in runs], [r[1] for r in runs]
            print(f"{how:16} first sound after {statistics.median(firsts):.2f} s; say stopped in {statistics.median(stops):.3f} s "
                  f"(max {max(stops):.3f} s, n={len(stops)})")
    finally:
        speaker.close()


if __name__ == "__main__":
    main()
