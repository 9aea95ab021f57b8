"""``heedful``: one console script, one subcommand per service or tool."""

from __future__ import annotations

import importlib
import logging
import os
import sys
from collections.abc import Sequence

from heedful.shared.errors import HeedfulError

#: Subcommand -> (module with ``main(argv) -> int``, one line of help).
COMMANDS: dict[str, tuple[str, str]] = {
    "student": ("heedful.services.tools.student.__main__", "a simulated child from a scenario file (demo, tests)"),
    "tap": ("heedful.services.tools.tap.__main__", "print every message on the bus as JSON lines"),
    "access": ("heedful.services.tools.access.__main__", "write the host router's profile: logins and per-robot access rules"),
    "dashboard": ("heedful.services.tools.dashboard.__main__", "the teacher's classroom page in a browser (laptop)"),
    "demo": ("heedful.services.tools.demo.__main__", "a whole tutoring session on this machine, nothing else needed"),
    "engagement": ("heedful.services.engagement.__main__", "detect engagement triggers (Pi)"),
    "eval": ("heedful.services.tools.eval.__main__", "reproduce the paper's Table I (relevance) and Table II (latency)"),
    "explain": ("heedful.services.tools.explain.__main__", "what the robot says to a child's question: JSON lines in and out, no bus"),
    "foxglove": ("heedful.services.tools.foxglove.__main__", "a live Foxglove view of the bus over WebSocket (laptop)"),
    "gateway": ("heedful.services.gateway.__main__", "answer triggers with validated LLM responses (GPU host)"),
    "listen": ("heedful.services.tools.listen.__main__", "what speech-in hears in WAV files, one JSON line per utterance"),
    "logger": ("heedful.services.logger.__main__", "record sessions, crash-safe (Pi, or a laptop with --all-robots)"),
    "marty": ("heedful.services.marty.__main__", "gestures in step with speech; --sim without a robot (Pi)"),
    "models": ("heedful.services.tools.models.__main__", "fetch, list and verify model files"),
    "sensing": ("heedful.services.sensing.__main__", "camera, video or images into observations (Pi)"),
    "monitor": ("heedful.services.tools.monitor.__main__", "a live terminal dashboard of every robot (laptop)"),
    "quiz": ("heedful.services.quiz.__main__", "run the adaptive quiz (Pi); --typed for a keyboard"),
    "safeguarding": ("heedful.services.tools.safeguarding.__main__", "retrain and measure safeguarding's learned reading of distress"),
    "sessions": ("heedful.services.tools.sessions.__main__", "list, export, delete and purge recorded sessions"),
    "speech-in": ("heedful.services.speech_in.__main__", "microphone or WAV to transcripts, Vosk or Whisper (Pi)"),
    "speech-out": ("heedful.services.speech_out.__main__", "say what the robot says, with Piper (Pi)"),
    "report": ("heedful.services.tools.report.__main__", "a session's story as HTML and CSV: questions, triggers, talk, plots"),
    "replay": ("heedful.services.tools.replay.__main__", "re-run recorded sessions' triggers with other settings; --grid for an ablation"),
    "ros2": ("heedful.services.tools.ros2.__main__", "observation, trigger, response and robot status as ROS 2 topics over rmw_zenoh"),
    "router": ("heedful.services.router.__main__", "run a Zenoh router (the GPU host, or a demo)"),
    "voice": ("heedful.services.tools.voice.__main__", "check replies with the robot's reply checker (JSON lines); retrain it"),
}


#: Where each command runs, in the order ``heedful --help`` shows them. A command
#: in no group is listed last, under "other commands".
GROUPS: dict[str, tuple[str, ...]] = {
    "on the robot (Raspberry Pi 5; systemd starts these)": (
        "sensing", "engagement", "quiz", "speech-in", "speech-out", "marty", "logger"),
    "on the GPU host": ("router", "gateway", "access"),
    "on a laptop or tablet, watching the robots (connect to the host's router)": (
        "dashboard", "monitor", "tap", "foxglove", "ros2"),
    "on any machine, no robot needed (sessions are in $HEEDFUL_DATA/sessions)": (
        "demo", "student", "report", "sessions", "replay", "eval", "models", "voice", "explain", "listen",
        "safeguarding"),
}


def usage() -> str:
    """The subcommands, grouped by where they run."""
    width = max(map(len, COMMANDS))
    lines = ["usage: heedful <command> [options]"]
    groups = [(title, [n for n in names if n in COMMANDS]) for title, names in GROUPS.items()]
    groups.append(("other commands", [n for n in COMMANDS if all(n not in names for names in GROUPS.values())]))
    for title, names in groups:
        if names:
            lines += ["", f"{title}:"] + [f"  {name:<{width}}  {COMMANDS[name][1]}" for name in names]
    lines += ["", "heedful <command> --help shows a command's options."]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Dispatch to a subcommand (imported only when used, so ``tap`` loads no models)."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(usage())
        return 0 if args else 2
    name, rest = args[0], args[1:]
    if name not in COMMANDS:
        print(f"heedful: unknown command {name!r}\n\n{usage()}", file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[name][0])
    try:
        return int(module.main(rest) or 0)
    except HeedfulError as exc:  # a tool that did not catch its own: one line, not a traceback
        (logging.getLogger("heedful").error if exc.exit_code else logging.getLogger("heedful").info)("%s", exc)
        return exc.exit_code


def run() -> None:
    """The console script: run a command, then leave without interpreter teardown.

    By the time a command returns it has shut down cleanly (undeclared,
    flushed, logged "stopped"). Tearing down the interpreter after that only
    gives native thread pools (CTranslate2's, MediaPipe's) the chance to abort
    the process (faster-whisper issues #480 and #1293), which would turn a
    clean exit into a crash; so flush and exit directly.
    """
    code = main()
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


if __name__ == "__main__":
    run()
