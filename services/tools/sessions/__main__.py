"""``heedful sessions list | export ID [--mcap FILE] | delete ID | purge --older-than DAYS``.

Delete removes every trace of a session: its log, its document, its report
and the robot's voice files it caused. Nothing here is a recording of a child.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Sequence

import msgspec

from heedful.shared.sessions import SessionStore, write_private_file
from heedful.shared.paths import data_dir


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful sessions``."""
    parser = argparse.ArgumentParser(prog="heedful sessions", description=__doc__.splitlines()[0])
    parser.add_argument("--voice-dir", type=Path, default=None, help="where speech-out writes the robot's voice")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="every recorded session")
    export = sub.add_parser("export", help="a session as one JSON document, or as an MCAP file")
    export.add_argument("session_id")
    target = export.add_mutually_exclusive_group()
    target.add_argument("--out", type=Path, help="write the JSON document here instead of standard output")
    target.add_argument("--mcap", type=Path, metavar="FILE", help="write every record to an MCAP file (Foxglove, ROS 2 bags)")
    export.add_argument("--ros2", action="store_true", help="with --mcap: observation, trigger, response and robot status as ROS 2 CDR")
    delete = sub.add_parser("delete", help="remove every trace of a session")
    delete.add_argument("session_id")
    purge = sub.add_parser("purge", help="delete sessions older than a number of days")
    purge.add_argument("--older-than", type=float, required=True, metavar="DAYS")
    args = parser.parse_args(argv)
    store = SessionStore()
    voice = args.voice_dir or data_dir() / "speech-out"

    try:
        if args.command == "list":
            for session_id in store.ids():
                meta = store.meta(session_id)
                started = time.strftime("%Y-%m-%d %H:%M", time.localtime(meta.get("started_at", 0)))
                state = "finished" if store.is_final(session_id) else "open"
                print(f"{session_id}  {meta.get('robot_id', '?'):12} {started}  {state:8} {sum(1 for _ in store.records(session_id))} records")
        elif args.command == "export" and args.mcap:
            from .mcap_export import export_mcap

            done = export_mcap(store, args.session_id, args.mcap, ros2_types=args.ros2)
            print(f"wrote {done.records} records on {len(done.channels)} channels with {len(done.schemas)} schemas to {args.mcap}")
        elif args.command == "export":
            data = msgspec.json.format(msgspec.json.encode(store.document(args.session_id)), indent=1)
            if args.out:
                write_private_file(args.out, data)  # the child's words: the owner's only
            else:
                sys.stdout.buffer.write(data + b"\n")
        elif args.command == "delete":
            voices = store.delete(args.session_id, voice_dir=voice)
            print(f"deleted {args.session_id} and {voices} voice files")
        elif args.command == "purge":
            gone = store.purge(args.older_than, voice_dir=voice)
            print(f"purged {len(gone)} sessions" + (": " + ", ".join(gone) if gone else ""))
    except (FileNotFoundError, ValueError) as exc:
        print(f"heedful sessions: no such session: {exc}", file=sys.stderr)
        return 1
    return 0
