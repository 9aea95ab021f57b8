"""Edge benchmark (not a test): every service a robot's Pi runs, together, for a minute.

    ./run bench edge [--seconds S] [--cores N]

Starts the edge services as the Pi would, each its own process: sensing on a
camera-like video (a real photograph, fidgeting, 640x480 MJPG played at 30
frames per second and looped), engagement, the quiz, speech-in hearing a WAV
of a child's answers as a Pi without Vosk's English model does (Silero VAD,
Smart Turn, and faster-whisper tiny.en from the registry), speech-out speaking with Piper into WAV
files, Marty simulated, and the logger. The host's side is a local router
(no gateway: the robot says its fallbacks, which costs the Pi the same).
All are pinned to at most ``--cores`` cores (a Pi 5 has 4). After every
service is up, it measures for ``--seconds`` and prints, per service, the
share of one core it used and its peak resident memory, and the totals.

While the edge still runs, a fresh process built as speech-out is measures
what its last guard's meaning layer costs (``services/speech_out/guard.py``):
the PSS that loading the reply checker adds beside Piper, and the time each
say's check takes, on replies it has not seen (model outputs, labelled).

Stand-in where this machine has no Pi's model: the pose model is the full
one (a Pi with internet gets the lighter lite one), so this is an upper
bound. Measured on this machine (x86), not on a Pi.
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
import wave
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

import cv2  # noqa: E402
import numpy as np  # noqa: E402
import zenoh  # noqa: E402

from heedful.services.tools.demo.__main__ import ROBOT, Fleet, wait_alive  # noqa: E402
from heedful.shared import topics  # noqa: E402
from heedful.shared.bus import free_port, zenoh_config  # noqa: E402
from tests import images  # noqa: E402

CAMERA_FPS = 30
#: Service name on the command line -> its liveliness name.
EDGE = {"logger": "logger", "engagement": "engagement", "speech-out": "speech_out", "marty": "marty",
        "sensing": "sensing", "speech-in": "speech_in", "quiz": "quiz"}
TICK = os.sysconf("SC_CLK_TCK")
ANSWERS = ["Fifty six.", "I think it is twelve.", "Seven.", "Um, forty two?", "I don't know.", "Nine!"]


def child_video(path: Path, seconds: float) -> Path:
    """A 640x480 clip of the child fidgeting in their seat, at 30 fps."""
    base = cv2.resize(cv2.copyMakeBorder(images.astronaut(), 0, 0, 64, 64, cv2.BORDER_REPLICATE), (640, 480))
    writer = cv2.VideoWriter(str(path), cv2.VideoWriter_fourcc(*"MJPG"), CAMERA_FPS, (640, 480))
    for i in range(int(seconds * CAMERA_FPS)):
        phase = math.sin(2 * math.pi * i / CAMERA_FPS / 3.0)
        writer.write(cv2.cvtColor(images.shifted(base, int(20 * phase), angle=3 * phase), cv2.COLOR_RGB2BGR))
    writer.release()
    return path


def child_answers(path: Path, seconds: float) -> Path:
    """A 16-bit WAV of a child's answers, one every few seconds, for ``seconds``."""
    from heedful.services.speech_out.synth import PiperSynth

    piper = PiperSynth("en_US-joe-medium")
    rate = piper.sample_rate
    audio = np.zeros(int(seconds * rate), np.float32)
    at, i = 2.0, 0
    while at < seconds - 3:
        said = np.concatenate(list(piper.chunks(ANSWERS[i % len(ANSWERS)])))[: int(3 * rate)]
        start = int(at * rate)
        audio[start:start + len(said)] = said[: len(audio) - start]
        at, i = at + 7.0, i + 1
    with wave.open(str(path), "wb") as wav:
        wav.setnchannels(1)
        wav.setsampwidth(2)
        wav.setframerate(rate)
        wav.writeframes((np.clip(audio, -1, 1) * 32767).astype("<i2").tobytes())
    return path


RECOGNIZER = "faster-whisper-tiny.en"
# VmHWM, not ru_maxrss: the latter keeps the forking parent's peak across exec.
_MODEL_WEIGHT = """
import sys
from heedful.services.speech_in.config import SpeechInConfig
from heedful.services.speech_in.recognizers import WhisperRecognizer
from heedful.services.speech_in.turns import segmenter_for
import heedful.services.speech_in.__main__  # everything speech-in imports
def peak():
    return next(int(l.split()[1]) for l in open("/proc/self/status") if l.startswith("VmHWM"))
before = peak()
recognizer = WhisperRecognizer(sys.argv[1], "en")
segmenter_for(SpeechInConfig(), recognizer)
print(before, peak() - before)
"""


def model_weight(model: str) -> tuple[int, int]:
    """(peak RSS of speech-in's imports, what loading ``model`` adds to it), in kB, in a fresh process."""
    out = subprocess.run([sys.executable, "-c", _MODEL_WEIGHT, model], capture_output=True, text=True, check=True, timeout=120)
    before, added = out.stdout.split()
    return int(before), int(added)


_GUARD_COST = """
import sys, time, statistics
from pathlib import Path
import heedful.services.speech_out.__main__  # everything speech-out imports
from heedful.services.speech_out.synth import PiperSynth
from heedful.services.speech_out.guard import SayGuard
from heedful.shared import messages as m
from heedful.shared.fallbacks import Fallbacks
from heedful.shared.voice import chosen
def pss():
    return next(int(l.split()[1]) for l in open("/proc/self/smaps_rollup") if l.startswith("Pss:"))
PiperSynth("en_US-joe-medium")
before = pss()
guard = SayGuard(fallbacks=Fallbacks(chosen().fallbacks()), robot_id="marty-1")
added = pss() - before
quiz = m.QuizContext(session_id="s-bench", state="waiting", question="What is 7 times 8?", accepted_answers=["56"], t=time.time())
guard.on_context(quiz)
texts = [line for line in Path(sys.argv[1]).read_text().splitlines() if line.strip() and not line.startswith(("#", "["))]
took = []
for i, text in enumerate(texts):
    request = m.SayRequest(id=f"say-bench-{i}", text=text, priority="engagement", t=time.time())
    started = time.perf_counter()
    guard.check(request, "engagement")
    took.append((time.perf_counter() - started) * 1000)
took.sort()
refused = guard.refused
again = []  # the same replies again: as a prepared reply is, read ahead while the speaker was idle
for i, text in enumerate(texts):
    request = m.SayRequest(id=f"say-again-{i}", text=text, priority="engagement", t=time.time())
    started = time.perf_counter()
    guard.check(request, "engagement")
    again.append((time.perf_counter() - started) * 1000)
print(before, added, len(took), statistics.median(took), took[int(0.95 * (len(took) - 1))], took[-1], refused,
      statistics.median(again))
"""


def guard_cost() -> tuple[int, int, int, float, float, float, int, float]:
    """(speech-out's PSS with Piper, what its reply checker adds, in kB; says checked, p50, p95 and max ms of a check; refused;
    p50 ms of a check of a reply read before, as a prepared one is)."""
    outputs = Path(__file__).resolve().parents[2] / "services" / "tools" / "eval" / "data" / "outputs.txt"
    out = subprocess.run([sys.executable, "-c", _GUARD_COST, str(outputs)], capture_output=True, text=True, check=True, timeout=300)
    before, added, n, p50, p95, worst, refused, again = out.stdout.split()
    return int(before), int(added), int(n), float(p50), float(p95), float(worst), int(refused), float(again)


def cpu_seconds(pid: int) -> float:
    """User and system CPU seconds of a process so far (its threads included)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / TICK


def memory(pid: int) -> dict[str, int]:
    """VmRSS and VmHWM (the peak) in kB, and PSS (shared pages split between processes) in kB."""
    out = {}
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        key, _, value = line.partition(":")
        if key in ("VmRSS", "VmHWM"):
            out[key] = int(value.split()[0])
    for line in Path(f"/proc/{pid}/smaps_rollup").read_text().splitlines():
        if line.startswith("Pss:"):
            out["Pss"] = int(line.split()[1])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0)
    parser.add_argument("--cores", type=int, default=4, help="pin everything to at most this many cores")
    args = parser.parse_args()
    cores = set(sorted(os.sched_getaffinity(0))[: args.cores])
    os.sched_setaffinity(0, cores)  # the services inherit it
    tmp = Path(tempfile.mkdtemp(prefix="heedful-bench-edge-"))
    print(f"preparing a {CAMERA_FPS} fps camera clip and a WAV of answers in {tmp}", flush=True)
    video = child_video(tmp / "camera.avi", 20.0)
    answers = child_answers(tmp / "child.wav", args.seconds + 120)
    (tmp / "heedful.toml").write_text(f'[speech_in]\nengine = "whisper"\nwhisper_model = "{RECOGNIZER}"\n')
    env = dict(os.environ, HEEDFUL_DATA=str(tmp / "data"), HEEDFUL_CONFIG=str(tmp / "heedful.toml"), HEEDFUL_LOG_LEVEL="WARNING")
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    fleet = Fleet(endpoint, env, tmp)
    fleet.start("router", "--listen", endpoint)
    rates: list[float] = []
    conf = zenoh_config(None, mode="peer", connect=[endpoint], listen=["tcp/127.0.0.1:0"])
    with zenoh.open(conf) as session:
        session.declare_subscriber(topics.OBSERVATION.key(ROBOT),
                                   lambda s: rates.append(topics.OBSERVATION.decoder.decode(s.payload.to_bytes()).fps))
        try:
            fleet.start("logger")
            fleet.start("engagement")
            fleet.start("speech-out", "--wav-dir", str(tmp / "voice"))
            fleet.start("marty", "--sim")
            fleet.start("sensing", "--video", str(video), "--loop")
            fleet.start("speech-in", "--wav", str(answers))
            wait_alive(session, [topics.alive_key(ROBOT, EDGE[name]) for name, _ in fleet.procs if name in EDGE], 180, fleet)
            fleet.start("quiz", "--questions", "100", "--seed", "1")
            wait_alive(session, [topics.alive_key(ROBOT, "quiz")], 60, fleet)
            pids = {name: proc.pid for name, proc in fleet.procs}
            print(f"all up; measuring {args.seconds:g} s on {len(cores)} core(s)", flush=True)
            before = {name: cpu_seconds(pid) for name, pid in pids.items()}
            start = time.monotonic()
            together: list[tuple[int, int]] = []  # (sum of RSS, sum of PSS) of the edge, each second
            while time.monotonic() - start < args.seconds:
                time.sleep(1.0)
                if fleet.dead():
                    raise RuntimeError(f"{', '.join(fleet.dead())} stopped during the run; see {tmp}")
                now = [memory(pid) for name, pid in pids.items() if name in EDGE]
                together.append((sum(m["VmRSS"] for m in now), sum(m["Pss"] for m in now)))
            wall = time.monotonic() - start
            used = {name: (cpu_seconds(pid) - before[name]) / wall for name, pid in pids.items()}
            peaks = {name: memory(pid)["VmHWM"] for name, pid in pids.items()}
            print("measuring speech-out's guard while the edge runs", flush=True)
            guard = guard_cost()
            guard_load = os.getloadavg()[0]
        finally:
            fleet.stop()
    print(f"\n{'service':12} {'CPU (cores)':>12} {'peak RSS':>10}")
    for name in EDGE:
        print(f"{name:12} {used[name]:12.2f} {peaks[name] / 1024:7.0f} MiB")
    cpu_total = sum(used[name] for name in EDGE)
    print(f"{'edge total':12} {cpu_total:12.2f} {sum(peaks[n] for n in EDGE) / 1024:7.0f} MiB  (sum of each service's peak)")
    print(f"{'':12} {'':12} {max(r for r, _ in together) / 1024:7.0f} MiB  (peak of the summed RSS, sampled each second)")
    print(f"{'':12} {'':12} {max(p for _, p in together) / 1024:7.0f} MiB  (peak of the summed PSS: shared pages counted once)")
    print(f"{'router':12} {used['router']:12.2f} {peaks['router'] / 1024:7.0f} MiB  (the host's side, not counted)")
    imports, model = model_weight(RECOGNIZER)
    print(f"speech-in's own imports peak at {imports / 1024:.0f} MiB;"
          f" loading {RECOGNIZER}, Silero VAD and Smart Turn adds {model / 1024:.0f} MiB")
    before, added, n, p50, p95, worst, refused, again = guard
    print(f"speech-out with Piper: {before / 1024:.0f} MiB PSS; its reply checker's meaning layer adds {added / 1024:.0f} MiB;"
          f" a say's check took p50 {p50:.1f} ms, p95 {p95:.1f} ms, max {worst:.1f} ms over {n} model replies"
          f" ({refused} refused), p50 {again:.1f} ms for one read before (a prepared reply); one core, edge running,"
          f" load {guard_load:.1f}")
    if rates:
        print(f"sensing looked at {statistics.median(rates):.1f} frames a second (median of its observations) of a {CAMERA_FPS} fps camera")
    pss = max(p for _, p in together) / 1024
    print(f"goals: edge total PSS <= 1024 MiB: {pss:.0f} MiB, {'met' if pss <= 1024 else 'MISSED'}; CPU <= 2 cores at 30 fps input:"
          f" {cpu_total:.2f}, {'met' if cpu_total <= 2 else 'MISSED'}; measured on x86, not on a Pi; load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
