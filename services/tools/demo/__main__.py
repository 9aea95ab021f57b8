"""``heedful demo``: a whole tutoring session on embedded defaults.

Starts a Zenoh router and every service as its own process on this machine:
the logger, the gateway (llama.cpp's server on gemma-3-270m), engagement,
speech-out (Piper into WAV files, or the sound device), Marty simulated, the
quiz, and a simulated child from a scenario file (``--camera 0`` or
``--video FILE`` sees a real one instead). Prints the session as it goes and,
at the end, where its log and report are. No camera, robot, GPU or internet
is needed.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TextIO

import zenoh

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Inbox, decode_sample, free_port, zenoh_config
from heedful.shared.paths import data_dir
from heedful.shared.service import setup_logging
from heedful.shared.sessions import private_append, private_dir

log = logging.getLogger(__name__)
ROBOT = "marty-1"
HOST = "demo-host"


class Progress:
    """Prints the session as it happens, one line per event."""

    def __init__(self, out: TextIO, started: float) -> None:
        self.out = out
        self.started = started
        self.session_id = ""
        self.ended = threading.Event()
        self.triggers: dict[str, int] = {}
        self.responses = {"validated": 0, "fallback": 0}
        self.results = {"right": 0, "wrong": 0}
        self.lines: Inbox[str] = Inbox()
        #: After the child talked (not answered): print what the quiz says until it asks again.
        self.after_talk = False
        self.talk = {"questions": 0, "requests": 0}

    def say(self, text: str) -> None:
        self.lines.put(f"[{time.time() - self.started:6.1f}s] {text}")

    def on_sample(self, sample: zenoh.Sample) -> None:
        """Zenoh callback: decode and queue a line (printing happens on the main thread)."""
        msg = decode_sample(sample).msg
        match msg:
            case m.SessionStarted():
                self.session_id = msg.session_id
                self.say(f"session {msg.session_id} started ({msg.bank})")
            case m.QuestionAsked():
                self.after_talk = False
                self.say(f"Q{msg.number} (level {msg.level}, {msg.topic}): {msg.text}")
            case m.AnswerResult():
                self.after_talk = False
                self.results["right" if msg.correct else "wrong"] += 1
                self.say(f"   child: {msg.given} -> {'right' if msg.correct else 'wrong, it was ' + msg.expected}")
            case m.AnswerHeard() if msg.kind != "number":
                self.talk["questions" if msg.kind == "question" else "requests"] += 1
                self.after_talk = True
                self.say(f"   child says: {msg.text!r} -> {msg.kind.replace('_', ' ')}")
            case m.QuestionReply():
                how = f"{msg.model}, attempt {len(msg.attempts)}" if msg.source == "model" else f"{msg.source}: {msg.fallback_reason}"
                self.say(f"   robot answers the question ({how}, {msg.total_sec:.1f} s): {msg.text}")
            case m.SayRequest() if self.after_talk and str(sample.key_expr).endswith("/quiz/say"):
                self.say(f"   robot: {msg.text}")
                self.after_talk = msg.priority != "question"
            case m.QuizContext() if msg.state == "conversing" and not self.after_talk:
                self.after_talk = True
                self.say("   (the quiz waits: the child wants to talk)")
            case m.LevelChange():
                self.say(f"   level {msg.old} -> {msg.new}")
            case m.Trigger():
                self.triggers[msg.type] = self.triggers.get(msg.type, 0) + 1
                cues = f", {' and '.join(c.replace('_', ' ') for c in msg.cues)}" if msg.cues else ""
                self.say(
                    f"!! {msg.type} (gaze {msg.observation.gaze_on_robot:.2f}, "
                    f"face {'yes' if msg.observation.face_detected else 'no'}{cues})"
                )
            case m.LLMResponse(partial=True):
                self.say(f"   robot (first sentence, {msg.total_sec:.1f} s): {msg.text}")
            case m.LLMResponse():
                kind = "fallback" if msg.fallback_used else "validated"
                self.responses[kind] += 1
                how = f"fallback: {msg.fallback_reason}" if msg.fallback_used else f"{msg.model}, attempt {len(msg.attempts)}"
                how += ", prepared ahead" if msg.prepared else ""
                self.say(f"   robot ({how}, {msg.total_sec:.1f} s): {msg.text}")
            case m.SessionEnded():
                self.say(f"session ended ({msg.reason})")
                self.ended.set()

    def drain(self) -> None:
        while (line := self.lines.get(timeout=0)) is not None:
            self.out.write(line + "\n")
        self.out.flush()


class Fleet:
    """The demo's processes, started in order and stopped in reverse."""

    def __init__(self, endpoint: str, env: dict[str, str], logs: Path) -> None:
        self.endpoint = endpoint
        self.env = env
        self.logs = logs
        self.procs: list[tuple[str, subprocess.Popen[bytes]]] = []
        #: A stop (SIGTERM, Ctrl-C) that came while a process was being started: honoured once it is on the list.
        self._starting = False
        self._stop_asked = ""

    def start(self, name: str, *args: str, robot: str = ROBOT, nice: int = 0) -> None:
        """Start ``heedful <name>``; ``nice`` lowers its CPU priority (Unix)."""
        command = [sys.executable, "-m", "heedful.services.cli", name, *args]
        if name != "router":
            command += ["--connect", self.endpoint, "--robot-id", robot]
        log_file = private_append(self.logs / f"{name}.log")  # may hold what the child said
        lower = (lambda: os.nice(nice)) if nice and hasattr(os, "nice") else None
        self._starting = True
        try:
            self.procs.append((name, subprocess.Popen(command, stdout=log_file, stderr=subprocess.STDOUT, env=self.env, preexec_fn=lower)))
        finally:
            self._starting = False
        if self._stop_asked:
            raise KeyboardInterrupt(self._stop_asked)

    def interrupt(self, why: str) -> None:
        """Stop the demo, but never between starting a process and listing it (it would outlive the demo)."""
        if self._starting:
            self._stop_asked = why
            return
        raise KeyboardInterrupt(why)

    def dead(self) -> list[str]:
        return [name for name, proc in self.procs if proc.poll() is not None]

    def stop(self) -> None:
        for _name, proc in reversed(self.procs):
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        deadline = time.monotonic() + 15
        for name, proc in reversed(self.procs):
            try:
                proc.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                log.warning("%s did not stop; killing it", name)
                proc.kill()


def keep_logs_with_session(run_dir: Path, folder: Path) -> Path:
    """Move the services' logs into the session's folder, so that deleting or purging
    the session removes them too (they may hold what the child said)."""
    logs = private_dir(folder / "logs")
    for path in run_dir.glob("*.log"):
        os.replace(path, logs / path.name)
    try:
        run_dir.rmdir()
    except OSError:
        log.warning("%s is not empty; left in place", run_dir)
    return logs


def wait_alive(session: zenoh.Session, keys: list[str], timeout: float, fleet: Fleet) -> None:
    """Wait for the services' liveliness tokens (no sleeping and hoping)."""
    deadline = time.monotonic() + timeout
    missing = set(keys)
    while missing and time.monotonic() < deadline:
        for key in list(missing):
            if any(r.ok is not None for r in session.liveliness().get(key, timeout=0.5)):
                missing.discard(key)
        if fleet.dead():
            raise RuntimeError(f"{', '.join(fleet.dead())} exited during start-up; see {fleet.logs}")
    if missing:
        raise RuntimeError(f"not up after {timeout:.0f} s: {', '.join(sorted(missing))}; see {fleet.logs}")


def wait_final(session_id: str, fleet: Fleet, timeout: float) -> None:
    """Let the logger write the session's document before the fleet stops: it may still be reading the end."""
    from heedful.shared.sessions import SessionStore

    store = SessionStore()
    deadline = time.monotonic() + timeout
    while session_id and not store.is_final(session_id):
        if time.monotonic() > deadline or "logger" in fleet.dead():
            log.warning("the logger has not finished session %s; its document may be missing", session_id)
            return
        time.sleep(0.1)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """The demo's options."""
    parser = argparse.ArgumentParser(prog="heedful demo", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", default="default", help="the simulated child's scenario (a file or a shipped name)")
    parser.add_argument("--questions", type=int, help="questions in the session (default: the scenario's)")
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--camera", type=int, metavar="INDEX", help="see a real child through this camera")
    source.add_argument("--video", metavar="FILE", help="see the child in this video")
    parser.add_argument("--timeout", type=float, default=600.0, help="give up after this many seconds")
    parser.add_argument("--no-report", action="store_true", help="skip the HTML report")
    parser.add_argument("--log-level", default="WARNING")
    return parser.parse_args(argv)


def start_services(fleet: Fleet, session: zenoh.Session, args: argparse.Namespace, voice: Path, started: float) -> None:
    """Start every service but the quiz and the child, and wait until each is up."""
    watching = args.camera is not None or bool(args.video)
    fleet.start("logger")
    fleet.start("gateway", robot=HOST)
    fleet.start("engagement")
    fleet.start("speech-out", "--wav-dir", str(voice))
    fleet.start("marty", "--sim")
    if watching:
        # A video replays for as long as the session lasts.
        # Sensing can lose a frame; the model must not lose its deadline: on
        # two cores, MediaPipe gives way to the gateway and speech.
        fleet.start("sensing", *(["--camera", str(args.camera)] if args.camera is not None else ["--video", args.video, "--loop"]),
                    nice=10)
    services = ["logger", "engagement", "speech_out", "marty"] + (["sensing"] if watching else [])
    wait_alive(session, [topics.alive_key(ROBOT, s) for s in services] + [topics.alive_key(HOST, "gateway")], 180, fleet)
    print(f"[{time.time() - started:6.1f}s] all services up; the quiz begins", flush=True)


def follow(progress: Progress, fleet: Fleet, timeout: float) -> None:
    """Print the session until it ends and its document is written; ``RuntimeError`` if it cannot."""
    deadline = time.monotonic() + timeout
    while not progress.ended.is_set():
        progress.drain()
        if fleet.dead():
            raise RuntimeError(f"{', '.join(fleet.dead())} stopped during the session; see {fleet.logs}")
        if time.monotonic() > deadline:
            raise RuntimeError(f"the session did not finish within {timeout:.0f} s")
        progress.ended.wait(0.2)
    progress.drain()
    wait_final(progress.session_id, fleet, timeout=20.0)


def summarise(progress: Progress, run_dir: Path, voice: Path, *, report: bool) -> None:
    """The session's figures and where its log, document, report and voice are."""
    from heedful.shared.sessions import SessionStore

    store = SessionStore()
    folder = store.folder(progress.session_id)
    logs = keep_logs_with_session(run_dir, folder)
    print()
    print(f"triggers: {', '.join(f'{k} {v}' for k, v in sorted(progress.triggers.items())) or 'none'}")
    print(f"responses: {progress.responses['validated']} validated, {progress.responses['fallback']} fallbacks;"
          f" answers: {progress.results['right']} right, {progress.results['wrong']} wrong;"
          f" the child asked {progress.talk['questions']} question(s) and made {progress.talk['requests']} request(s)")
    print(f"session log: {folder / 'log.jsonl'} (the services' own logs: {logs})")
    if (folder / "session.json").exists():
        print(f"session document: {folder / 'session.json'}")
    if report:
        from heedful.services.tools.report.render import render

        print(f"report: {render(progress.session_id, store)}")
    print(f"the robot's voice: {voice}")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful demo``."""
    args = parse_args(argv)
    setup_logging(args.log_level)
    from heedful.services.tools.student.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    started = time.time()
    run_dir = data_dir() / "demo" / time.strftime("%Y%m%d-%H%M%S")
    private_dir(run_dir)
    voice = data_dir() / "speech-out"
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    fleet = Fleet(endpoint, dict(os.environ), run_dir)

    def stopped(signum: int, _frame: object) -> None:
        for each in (signal.SIGTERM, signal.SIGINT):
            signal.signal(each, signal.SIG_IGN)  # once: a second one must not cut the stopping short
        fleet.interrupt(f"stopped by {signal.Signals(signum).name}")

    # A stop from outside (kill, a CI timeout, Ctrl-C) must stop the services too, not leave them running.
    signal.signal(signal.SIGTERM, stopped)
    signal.signal(signal.SIGINT, stopped)
    progress = Progress(sys.stdout, started)
    print(f"heedful demo: starting the services (logs in {run_dir})", flush=True)
    fleet.start("router", "--listen", endpoint)
    conf = zenoh_config(None, mode="peer", connect=[endpoint], listen=["tcp/127.0.0.1:0"])
    code = 0
    with zenoh.open(conf) as session:
        session.declare_subscriber(topics.robot_keys(ROBOT), progress.on_sample)
        try:
            start_services(fleet, session, args, voice, started)
            fleet.start("quiz", "--questions", str(args.questions or scenario.questions), "--seed", str(scenario.seed))
            fleet.start("student", "--scenario", args.scenario, *(["--no-observations"] if args.camera is not None or args.video else []))
            follow(progress, fleet, args.timeout)
        except (RuntimeError, KeyboardInterrupt) as exc:
            print(f"heedful demo: {exc}", file=sys.stderr, flush=True)
            code = 1
        finally:
            fleet.stop()
    if not progress.session_id:
        return code or 1
    summarise(progress, run_dir, voice, report=not args.no_report)
    return code
