"""Sessions on disk: ``<data>/sessions/<session_id>/``.

- ``log.jsonl``: one JSON line per message, appended as it arrives and
  flushed to disk at least every second, so a crash loses at most a second;
- ``meta.json``: the robot, the bank and when the session started;
- ``session.json``: the finalised document, written when the session ends.

Only derived messages are ever here: observations, transcripts, triggers,
prompts and responses. No frame, no audio. What a child said is: so every
folder is its owner's only (0700) and every file 0600.
"""

from __future__ import annotations

import difflib
import json
import math
import os
import re
import shutil
import time
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

import msgspec

from heedful.shared.errors import HeedfulError
from heedful.shared.messages._base import SESSION_ID_PATTERN
from heedful.shared.paths import data_dir

#: The contract's session id pattern: any id a message may carry is a valid folder here.
_SESSION_ID = re.compile(SESSION_ID_PATTERN)


class UnknownSession(HeedfulError, FileNotFoundError):
    """No session has that id; the message names the nearest ones."""


class Section(msgspec.Struct, frozen=True, kw_only=True):
    """One record as the finalised document holds it."""

    key: str
    at: float
    msg: dict[str, Any]


class SessionDocument(msgspec.Struct, frozen=True, kw_only=True):
    """A finalised session: what the paper's logger records, grouped by kind."""

    session_id: str
    robot_id: str
    bank: str
    started_at: float
    ended_at: float
    end_reason: str
    counts: dict[str, int]
    quiz: list[Section]
    observations: list[Section]
    triggers: list[Section]
    responses: list[Section]
    speech: list[Section]
    robot: list[Section]
    errors: list[Section]
    other: list[Section]


class SessionSummary(msgspec.Struct, frozen=True, kw_only=True):
    """One line of a sessions list: who, when, how long, and how it went."""

    session_id: str
    robot_id: str
    bank: str
    started_at: float
    length_sec: float
    triggers: int
    answered: int
    correct: int
    finished: bool


def group_of(key: str) -> str:
    """Which part of the document a key's records go to."""
    parts = key.split("/")
    service, name = (parts[2], parts[3]) if len(parts) == 4 else ("", "")
    if name == "error":
        return "errors"
    if name in ("say", "stop") or service in ("speech_out", "speech_in"):
        return "speech"
    if service in ("quiz", "session"):
        return "quiz"
    if service == "sensing":
        return "observations"
    if service == "engagement" and name == "trigger":
        return "triggers"
    if service == "gateway":
        return "responses"
    if service == "marty":
        return "robot"
    return "other"


GROUPS = ("quiz", "observations", "triggers", "responses", "speech", "robot", "errors", "other")


def say_id_of(msg: dict[str, Any]) -> str | None:
    """The voice file a record names: a speech state's say id, or a say request's id."""
    say_id = msg.get("say_id") or (msg.get("id") if msg.get("message") == "speech.say" else None)
    return say_id if isinstance(say_id, str) and re.match(r"^[A-Za-z0-9_.:-]+$", say_id) else None


class SessionStore:
    """The sessions folder."""

    def __init__(self, root: Path | None = None) -> None:
        self.root = root or data_dir() / "sessions"
        #: Summaries by session id, with the log's (mtime, size) and finality they were made from.
        self._summaries: dict[str, tuple[tuple[int, int, bool], SessionSummary]] = {}

    def folder(self, session_id: str) -> Path:
        if not _SESSION_ID.match(session_id):
            raise ValueError(f"{session_id!r} is not a session id")
        return self.root / session_id

    def ids(self) -> list[str]:
        """Every session's id, oldest first (by when it started; the newest is last).

        Ids are random, so sorting them by name would put sessions in no order at all."""
        if not self.root.is_dir():
            return []
        found = [p.name for p in self.root.iterdir() if p.is_dir() and _SESSION_ID.match(p.name)]
        return sorted(found, key=lambda session_id: (self.started_at(session_id), session_id))

    def started_at(self, session_id: str) -> float:
        """When the session started (its ``meta.json``; else when its folder was made)."""
        started = self.meta(session_id).get("started_at")
        if isinstance(started, (int, float)) and not isinstance(started, bool):
            return float(started)
        try:
            return self.folder(session_id).stat().st_mtime
        except OSError:
            return 0.0

    def latest(self) -> str | None:
        """The session that started last, or ``None`` when there is none."""
        ids = self.ids()
        return ids[-1] if ids else None

    def require(self, session_id: str) -> str:
        """``session_id`` if that session is on disk; else :class:`UnknownSession`, naming the nearest ids."""
        if _SESSION_ID.match(session_id) and (self.root / session_id).is_dir():
            return session_id
        known = self.ids()
        nearest = difflib.get_close_matches(session_id, known, n=3, cutoff=0.4)
        shape = "" if _SESSION_ID.match(session_id) else " (ids look like s-3f2a9c01b7e4: s- and hex digits)"
        if nearest:
            hint = f"nearest: {', '.join(nearest)}"
        elif known:
            hint = f"the newest is {known[-1]}"
        else:
            hint = f"no session is recorded in {self.root} yet"
        raise UnknownSession(f"no session {session_id!r}{shape}; {hint} (`heedful sessions list` shows them all)")

    def meta(self, session_id: str) -> dict[str, Any]:
        try:
            return json.loads((self.folder(session_id) / "meta.json").read_text())
        except (FileNotFoundError, json.JSONDecodeError):
            return {}

    def is_final(self, session_id: str) -> bool:
        return (self.folder(session_id) / "session.json").exists()

    def records(self, session_id: str) -> Iterator[dict[str, Any]]:
        """The log's records, one line at a time; a line cut short by a crash, or
        that is not a record, is skipped."""
        path = self.folder(session_id) / "log.jsonl"
        if not path.exists():
            return
        with path.open("rb") as f:
            for line in f:
                try:
                    record = json.loads(line)
                except (json.JSONDecodeError, UnicodeDecodeError):
                    continue
                if (isinstance(record, dict) and isinstance(record.get("key"), str) and isinstance(record.get("msg"), dict)
                        and isinstance(record.get("at"), (int, float))):
                    yield record

    def summary(self, session_id: str) -> SessionSummary:
        """The session's list line, read from its log (again only when the log has grown)."""
        log = self.folder(session_id) / "log.jsonl"
        finished = self.is_final(session_id)
        try:
            stat = log.stat()
            stamp = (stat.st_mtime_ns, stat.st_size, finished)
        except FileNotFoundError:
            stamp = (0, 0, finished)
        cached = self._summaries.get(session_id)
        if cached is not None and cached[0] == stamp:
            return cached[1]
        meta = self.meta(session_id)
        started = meta.get("started_at", 0.0)
        last, triggers, answered, correct = started, 0, 0, 0
        for record in self.records(session_id):
            last = max(last, record["at"])
            kind = record["msg"].get("message")
            if kind == "engagement.trigger":
                triggers += 1
            elif kind == "quiz.result":
                answered += 1
                correct += bool(record["msg"].get("correct"))
        summary = SessionSummary(session_id=session_id, robot_id=meta.get("robot_id", ""), bank=meta.get("bank", ""),
                                 started_at=started, length_sec=max(0.0, last - started), triggers=triggers,
                                 answered=answered, correct=correct, finished=finished)
        self._summaries[session_id] = (stamp, summary)
        return summary

    def document(self, session_id: str, *, end_reason: str = "", ended_at: float | None = None) -> SessionDocument:
        """The session as one document (from the log, final or not); an unknown id is :class:`UnknownSession`."""
        meta = self.meta(self.require(session_id))
        groups: dict[str, list[Section]] = {g: [] for g in GROUPS}
        last = meta.get("started_at", 0.0)
        for record in self.records(session_id):
            groups[group_of(record["key"])].append(Section(key=record["key"], at=record["at"], msg=record["msg"]))
            last = max(last, record["at"])
            if record["msg"].get("message") == "session.ended":
                end_reason = end_reason or record["msg"].get("reason", "")
        return SessionDocument(
            session_id=session_id, robot_id=meta.get("robot_id", ""), bank=meta.get("bank", ""),
            started_at=meta.get("started_at", 0.0), ended_at=ended_at or last, end_reason=end_reason or "open",
            counts={g: len(v) for g, v in groups.items()}, **groups,
        )

    def finalise(self, session_id: str, *, end_reason: str = "") -> Path:
        """Write ``session.json`` atomically, streaming: one record in memory at a time.

        The document is a :class:`SessionDocument`; it is written one pass per
        group over the log (a first pass counts), so a long session never has
        to fit in memory.
        """
        meta = self.meta(session_id)
        counts = dict.fromkeys(GROUPS, 0)
        last = meta.get("started_at", 0.0)
        for record in self.records(session_id):
            counts[group_of(record["key"])] += 1
            last = max(last, record["at"])
            if record["msg"].get("message") == "session.ended":
                end_reason = end_reason or str(record["msg"].get("reason", ""))
        head = {"session_id": session_id, "robot_id": meta.get("robot_id", ""), "bank": meta.get("bank", ""),
                "started_at": meta.get("started_at", 0.0), "ended_at": last, "end_reason": end_reason or "open", "counts": counts}
        path = self.folder(session_id) / "session.json"
        tmp = path.with_suffix(".json.tmp")
        with private_write(tmp) as out:
            out.write(msgspec.json.encode(head)[:-1])  # the head without its closing brace
            for group in GROUPS:
                out.write(f',\n"{group}":['.encode())
                separator = b"\n"
                for record in self.records(session_id):
                    if group_of(record["key"]) == group:
                        out.write(separator + msgspec.json.encode(Section(key=record["key"], at=record["at"], msg=record["msg"])))
                        separator = b",\n"
                out.write(b"]")
            out.write(b"}\n")
        os.replace(tmp, path)
        return path

    def delete(self, session_id: str, *, voice_dir: Path | None = None) -> int:
        """Remove every trace of a session: its folder and the robot's voice files it caused."""
        folder = self.folder(self.require(session_id))
        removed = 0
        if voice_dir is not None and voice_dir.is_dir():
            for record in self.records(session_id):
                say_id = say_id_of(record["msg"])
                if say_id:
                    wav = voice_dir / f"{say_id}.wav"
                    if wav.exists():
                        wav.unlink()
                        removed += 1
        shutil.rmtree(folder)
        return removed

    def purge_voice(self, voice_dir: Path, *, older_than_sec: float = 3600.0, now: float | None = None) -> int:
        """Delete the robot's voice files that no session mentions (said with no logger
        running, or before any session), once older than ``older_than_sec``."""
        if not voice_dir.is_dir():
            return 0
        mentioned = {say_id for session_id in self.ids() for record in self.records(session_id)
                     if (say_id := say_id_of(record["msg"]))}
        limit = (now or time.time()) - older_than_sec
        removed = 0
        for wav in voice_dir.glob("*.wav"):
            if wav.stem not in mentioned and wav.stat().st_mtime < limit:
                wav.unlink(missing_ok=True)
                removed += 1
        return removed

    def started_here(self, session_id: str) -> float:
        """When this machine began the session: ``meta.json``'s ``started_at`` (the logger's
        clock), and never later than when the file was written, so that a sender's clock
        (a ``SessionStarted`` from the future) cannot keep a session from ``purge``."""
        folder = self.folder(session_id)
        meta_file = folder / "meta.json"
        written = (meta_file if meta_file.exists() else folder).stat().st_mtime
        started = self.meta(session_id).get("started_at")
        return min(float(started), written) if isinstance(started, (int, float)) and not isinstance(started, bool) else written

    def older_than(self, days: float, *, now: float | None = None) -> list[str]:
        """The sessions that started more than ``days`` ago, oldest first.

        A negative or infinite number of days is a ``ValueError``: ``-3`` would mean every session."""
        if not isinstance(days, (int, float)) or not math.isfinite(days) or days < 0:
            raise ValueError(f"{days!r} is not a number of days to keep: give 0 or more")
        limit = (now or time.time()) - days * 86400
        return [session_id for session_id in self.ids() if self.started_here(session_id) < limit]

    def purge(self, older_than_days: float, *, voice_dir: Path | None = None, now: float | None = None) -> list[str]:
        """Delete sessions that started more than ``older_than_days`` ago."""
        gone = []
        for session_id in self.older_than(older_than_days, now=now):
            self.delete(session_id, voice_dir=voice_dir)
            gone.append(session_id)
        if voice_dir is not None:
            self.purge_voice(voice_dir, now=now)
        return gone


def _make_private_parents(path: Path) -> None:
    """Create each missing folder of ``path`` as its owner's only (0700), whatever the umask; existing ones are left."""
    for folder in [*reversed(path.parents), path]:
        if not folder.exists():
            folder.mkdir(mode=0o700, exist_ok=True)
            os.chmod(folder, 0o700)


def private_dir(path: Path) -> Path:
    """Make one of heedful's own folders (the data folder, a session's, the voice's) its owner's only (0700).

    Missing folders above it are made 0700 too; existing ones above are left as they are.
    """
    _make_private_parents(path)
    os.chmod(path, 0o700)
    return path


def write_private_file(path: Path, data: bytes) -> Path:
    """Write ``path`` whole, its owner's only (0600; folders made for it 0700): a report, an export.

    A folder that was there (where a person asked an export to go) keeps its mode.
    """
    _make_private_parents(path.parent)
    with private_write(path) as out:
        out.write(data)
    return path


def private_append(path: Path) -> IO[bytes]:
    """Open ``path`` for appending, readable by its owner only (also a file that was there)."""
    fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o600)
    os.fchmod(fd, 0o600)
    return os.fdopen(fd, "ab")


def private_write(path: Path) -> IO[bytes]:
    """Open ``path`` for writing from scratch, readable by its owner only (also a file that was there)."""
    fd = os.open(path, os.O_WRONLY | os.O_TRUNC | os.O_CREAT, 0o600)
    os.fchmod(fd, 0o600)
    return os.fdopen(fd, "wb")


def repair_torn_tail(path: Path) -> bool:
    """Cut off a last line with no newline (a power cut mid-write); True if one was cut."""
    if not path.exists():
        return False
    with path.open("r+b") as f:
        size = f.seek(0, os.SEEK_END)
        if size == 0:
            return False
        f.seek(size - 1)
        if f.read(1) == b"\n":
            return False
        # Walk back in blocks to the last newline; everything after it is the torn line.
        end = size
        while end > 0:
            start = max(0, end - 65536)
            f.seek(start)
            block = f.read(end - start)
            newline = block.rfind(b"\n")
            if newline >= 0:
                f.truncate(start + newline + 1)
                return True
            end = start
        f.truncate(0)
        return True
