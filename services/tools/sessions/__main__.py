"""``heedful sessions list | export ID [--mcap FILE] | delete ID... | purge --older-than DAYS``.

Sessions live in ``$HEEDFUL_DATA/sessions/`` (default ``~/.local/share/heedful``),
one folder per session id (``s-`` and 12 hex digits). ``list`` shows them oldest
first, the newest last. Delete removes every trace of a session: its log, its
document, its report and the robot's voice files it caused. Delete and purge
say what they will remove and ask first (``--yes`` does not ask; without a
terminal to ask on, they refuse). Nothing here is a recording of a child.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path

import msgspec

from heedful.shared.errors import HeedfulError
from heedful.shared.paths import data_dir
from heedful.shared.sessions import SessionStore, SessionSummary, write_private_file


def days(text: str) -> float:
    """``--older-than``: a finite number of days, zero or more."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number of days (e.g. --older-than 30)") from None
    if not math.isfinite(value) or value < 0:
        raise argparse.ArgumentTypeError(f"{text} is not a number of days to keep: give 0 or more (e.g. --older-than 30)")
    return value


def describe(summary: SessionSummary) -> str:
    """One line about a session: id, robot, when, how long, how it went."""
    started = time.strftime("%Y-%m-%d %H:%M", time.localtime(summary.started_at)) if summary.started_at else "?"
    state = "finished" if summary.finished else "open"
    return (f"{summary.session_id}  {summary.robot_id or '?':12} {started}  {summary.length_sec / 60:5.1f} min  {state:8} "
            f"{summary.correct}/{summary.answered} right  {summary.triggers} triggers")


def confirm(question: str, yes: bool) -> bool:
    """Whether to go on: ``--yes``, else the person's answer (no terminal: no)."""
    if yes:
        return True
    if not sys.stdin.isatty():
        print("heedful sessions: not removing anything without asking; run it in a terminal, or add --yes", file=sys.stderr)
        return False
    try:
        answer = input(f"{question} [y/N] ")
    except EOFError:
        return False
    return answer.strip().lower() in ("y", "yes")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful sessions``."""
    parser = argparse.ArgumentParser(prog="heedful sessions", description=__doc__.splitlines()[0])
    parser.add_argument("--voice-dir", type=Path, default=None, help="where speech-out writes the robot's voice")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="every recorded session, oldest first")
    export = sub.add_parser("export", help="a session as one JSON document, or as an MCAP file")
    export.add_argument("session_id")
    target = export.add_mutually_exclusive_group()
    target.add_argument("--out", type=Path, help="write the JSON document here instead of standard output")
    target.add_argument("--mcap", type=Path, metavar="FILE", help="write every record to an MCAP file (Foxglove, ROS 2 bags)")
    export.add_argument("--ros2", action="store_true", help="with --mcap: observation, trigger, response and robot status as ROS 2 CDR")
    delete = sub.add_parser("delete", help="remove every trace of sessions (asks first)")
    delete.add_argument("session_ids", nargs="+", metavar="SESSION_ID")
    delete.add_argument("--yes", "-y", action="store_true", help="do not ask")
    purge = sub.add_parser("purge", help="delete the sessions that started more than DAYS ago (asks first)")
    purge.add_argument("--older-than", type=days, required=True, metavar="DAYS", help="0 or more; 30 keeps the last month")
    purge.add_argument("--yes", "-y", action="store_true", help="do not ask")
    args = parser.parse_args(argv)
    if args.command == "export" and args.ros2 and not args.mcap:
        export.error("--ros2 changes what --mcap writes: give --mcap FILE too, e.g. --mcap session.mcap --ros2")
    store = SessionStore()
    voice = args.voice_dir or data_dir() / "speech-out"

    try:
        if args.command == "list":
            ids = store.ids()
            if not ids:
                print(f"no sessions in {store.root}", file=sys.stderr)
            for session_id in ids:
                print(describe(store.summary(session_id)))
        elif args.command == "export" and args.mcap:
            from .mcap_export import export_mcap

            done = export_mcap(store, store.require(args.session_id), args.mcap, ros2_types=args.ros2)
            print(f"wrote {done.records} records on {len(done.channels)} channels with {len(done.schemas)} schemas to {args.mcap}")
        elif args.command == "export":
            data = msgspec.json.format(msgspec.json.encode(store.document(args.session_id)), indent=1)
            if args.out:
                write_private_file(args.out, data)  # the child's words: the owner's only
                print(f"wrote {args.session_id} to {args.out}", file=sys.stderr)
            else:
                sys.stdout.buffer.write(data + b"\n")
        elif args.command == "delete":
            ids = list(dict.fromkeys(store.require(s) for s in args.session_ids))  # every id checked before any is removed
            return remove(store, ids, voice, args.yes, "Delete", purge_voice=False)
        elif args.command == "purge":
            ids = store.older_than(args.older_than)
            if not ids:
                print(f"no session started more than {args.older_than:g} days ago; nothing to purge")
                return 0
            return remove(store, ids, voice, args.yes, f"Purge (older than {args.older_than:g} days)", purge_voice=True)
    except HeedfulError as exc:  # an unknown session id: the message names the nearest
        print(f"heedful sessions: {exc}", file=sys.stderr)
        return exc.exit_code
    except ValueError as exc:
        print(f"heedful sessions: {exc}", file=sys.stderr)
        return 1
    return 0


def remove(store: SessionStore, ids: list[str], voice: Path, yes: bool, what: str, *, purge_voice: bool) -> int:
    """Show the sessions, ask, then delete them with their voice files (and, purging,
    the voice files no session mentions)."""
    print(f"{what}: {len(ids)} session{'s' if len(ids) != 1 else ''}, with their records, reports and the robot's voice files:")
    for session_id in ids:
        print("  " + describe(store.summary(session_id)))
    if not confirm(f"Remove {'it' if len(ids) == 1 else f'these {len(ids)}'}?", yes):
        print("nothing removed")
        return 1
    voices = sum(store.delete(session_id, voice_dir=voice) for session_id in ids)
    if purge_voice:
        store.purge_voice(voice)
    print(f"deleted {', '.join(ids)} and {voices} voice files")
    return 0
