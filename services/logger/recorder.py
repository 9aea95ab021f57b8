"""Routes each message into its robot's open session, crash-safe.

Lines are written as they arrive and flushed to the operating system at once
(a killed process loses nothing written), and fsynced at least every second
(a power cut loses at most that second). Messages from just before a session
starts are kept in a short ring and written into it, so the observations and
triggers that open a session are not lost. On restart the recorder continues
each robot's unfinished session, first cutting off a line that a power cut
left half-written, so that the next record starts on a line of its own.

A session is opened only by a ``SessionStarted`` whose stamp is within the
receiver's clock (``shared/clock.py``), and only once: a second start while a
session of that robot is live is ignored (the live session goes on being
recorded), and a finished session is never reopened. Session ends, pauses,
estop releases and transcripts with a stamp far from the receiver's clock are
not recorded either (a replay). The times kept (``meta.json``'s
``started_at``, which purge reads) are the receiver's, never the sender's.

Session folders are the owner's only (0700, files 0600): they hold what a
child said. A record larger than ``max_record_bytes`` is kept as a stub that
says how big it was, so one huge message cannot fill the disk.
"""

from __future__ import annotations

import collections
import json
import logging
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.clock import stale
from heedful.shared.sessions import SessionStore, private_append, private_dir, private_write, repair_torn_tail

log = logging.getLogger(__name__)


@dataclass
class Open:
    """A session being written."""

    session_id: str
    file: IO[bytes]
    lines: int = 0


@dataclass
class Recorder:
    store: SessionStore
    pre_session_sec: float = 10.0
    fsync_every_sec: float = 1.0
    voice_dir: Path | None = None
    max_record_bytes: int = 64 * 1024
    #: Records kept per robot from before its session starts (within ``pre_session_sec``).
    max_ring: int = 500
    sessions: dict[str, Open] = field(default_factory=dict)
    ring: dict[str, collections.deque[tuple[float, bytes]]] = field(default_factory=dict)
    last_sync: float = 0.0
    dirty: bool = False
    #: Messages not recorded, and why (a replayed stamp, a second start): shown by the info queryable.
    refused: collections.Counter[str] = field(default_factory=collections.Counter)
    #: Robots whose quiz went away (its liveliness token) with a session live, and when.
    orphaned: dict[str, float] = field(default_factory=dict)
    #: How long a session outlives its quiz (its ``SessionEnded`` may still be on its way).
    quiz_gone_sec: float = 5.0

    def resume(self) -> list[str]:
        """Reopen each robot's most recent unfinished session (after a crash or restart)."""
        latest: dict[str, tuple[float, str]] = {}
        for session_id in self.store.ids():
            if self.store.is_final(session_id):
                continue
            meta = self.store.meta(session_id)
            robot = meta.get("robot_id")
            if robot and meta.get("started_at", 0) >= latest.get(robot, (0.0, ""))[0]:
                latest[robot] = (meta.get("started_at", 0), session_id)
        for robot, (_, session_id) in latest.items():
            path = self.store.folder(session_id) / "log.jsonl"
            if repair_torn_tail(path):
                log.warning("cut a half-written last line off %s", path)
            self.sessions[robot] = Open(session_id, private_append(path))
            log.info("continuing session %s of %s", session_id, robot)
        return [s for _, s in latest.values()]

    def record(self, key: str, at: float, line: bytes, msg: m.Message) -> None:
        """One decoded message, already encoded as a JSON line."""
        parts = topics.parse_key(key)
        if parts is None:
            return
        robot = parts.robot_id
        if (problem := stale(msg, at)) is not None:
            self._refuse("stale_stamp", "not recording %s on %s: %s", type(msg).__name__, key, problem)
            return
        line = bounded(line, key, at, msg, self.max_record_bytes)
        if isinstance(msg, m.SessionStarted) and not self._start(robot, msg, at):
            return
        current = self.sessions.get(robot)
        if current is None:
            ring = self.ring.setdefault(robot, collections.deque(maxlen=self.max_ring))
            ring.append((at, line))
            while ring and ring[0][0] < at - self.pre_session_sec:
                ring.popleft()
            return
        self._write(current, line)
        if isinstance(msg, m.SessionEnded) and msg.session_id == current.session_id:
            self._end(robot, msg.reason)

    def _write(self, current: Open, line: bytes) -> None:
        current.file.write(line + b"\n")
        current.file.flush()
        current.lines += 1
        self.dirty = True

    def _refuse(self, why: str, message: str, *args: object) -> None:
        self.refused[why] += 1
        log.warning(message + " (%d refused so far)", *args, sum(self.refused.values()))

    def _start(self, robot: str, started: m.SessionStarted, at: float) -> bool:
        """Open the session ``started`` names; whether it is (now or already) the robot's live one."""
        current = self.sessions.get(robot)
        if current is not None and robot in self.orphaned:
            self._end(robot, "quiz_gone")  # its quiz stopped and a new one starts: the old session is over
            current = None
        if current is not None:
            if current.session_id == started.session_id:
                return True
            # A live session is never ended by someone else's start: the quiz that runs it ends it.
            self._refuse("second_start", "ignored a start of session %s on %s: session %s is live there",
                         started.session_id, robot, current.session_id)
            return False
        folder = self.store.folder(started.session_id)
        if folder.exists():
            meta = self.store.meta(started.session_id)
            if self.store.is_final(started.session_id) or meta.get("robot_id", robot) != robot:
                self._refuse("reopen", "ignored a start of session %s on %s: it is finished or another robot's",
                             started.session_id, robot)
                return False
        private_dir(self.store.root)
        private_dir(folder)
        if not (folder / "meta.json").exists():  # an unfinished session of this robot goes on, its meta kept
            # The receiver's time, not the sender's: purge and the session list read it.
            meta = {"session_id": started.session_id, "robot_id": robot, "bank": started.bank, "started_at": at, "sent_at": started.t}
            with private_write(folder / "meta.json") as f:
                f.write(json.dumps(meta).encode())
        opened = Open(started.session_id, private_append(folder / "log.jsonl"))
        self.sessions[robot] = opened
        # What happened just before, within the window only: a transcript or a say
        # request from long before this session never becomes part of it.
        for t, line in self.ring.pop(robot, ()):
            if t >= at - self.pre_session_sec:
                self._write(opened, line)
        log.info("session %s of %s started", started.session_id, robot)
        return True

    def quiz_presence(self, robot: str, up: bool, at: float) -> None:
        """The robot's quiz came up or went away (its liveliness token).

        A quiz that stops mid-session sends no ``SessionEnded``: its session ends
        ``quiz_gone`` after ``quiz_gone_sec``, or at once when a new quiz starts one.
        """
        if not up and robot in self.sessions:
            self.orphaned.setdefault(robot, at)

    def _end(self, robot: str, reason: str) -> None:
        self.orphaned.pop(robot, None)
        current = self.sessions.pop(robot)
        self._sync(current)
        current.file.close()
        path = self.store.finalise(current.session_id, end_reason=reason)
        log.info("session %s of %s ended (%s, %d records): %s", current.session_id, robot, reason, current.lines, path)

    @staticmethod
    def _sync(current: Open) -> None:
        current.file.flush()
        os.fsync(current.file.fileno())

    def tick(self, now: float) -> None:
        """fsync open logs at least every ``fsync_every_sec``; end sessions whose quiz is gone."""
        for robot, gone_at in list(self.orphaned.items()):
            if now - gone_at >= self.quiz_gone_sec:
                if robot in self.sessions:
                    self._end(robot, "quiz_gone")
                self.orphaned.pop(robot, None)
        if self.dirty and now - self.last_sync >= self.fsync_every_sec:
            for current in self.sessions.values():
                self._sync(current)
            self.last_sync, self.dirty = now, False
            self.prune(now)

    def prune(self, now: float) -> None:
        """Forget pre-session records that fell out of the window (and robots with none)."""
        for robot, ring in list(self.ring.items()):
            while ring and ring[0][0] < now - self.pre_session_sec:
                ring.popleft()
            if not ring:
                del self.ring[robot]

    def close(self) -> None:
        """Flush everything; sessions stay open on disk for the next start to continue."""
        for current in self.sessions.values():
            self._sync(current)
            current.file.close()
        self.sessions.clear()


def bounded(line: bytes, key: str, at: float, msg: m.Message, limit: int) -> bytes:
    """``line``, or a stub naming the message and its size when it is over ``limit`` bytes."""
    if len(line) <= limit:
        return line
    stub = {"message": type(msg).__struct_config__.tag, "truncated": True, "bytes": len(line)}
    return json.dumps({"key": key, "at": at, "msg": stub}).encode()
