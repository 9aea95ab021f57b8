"""One speaker per robot: say requests queue by priority (engagement responses,
then questions, then feedback); a stop cuts what is playing.

The queue is bounded so that a flood of say requests cannot bury the next
question: each priority keeps at most ``per_priority`` requests (the newest
win), and a request older than ``ttl_sec`` when its turn comes is not said.
Every request that is not said is reported ``failed`` with the reason, so
whoever waits for it moves on.

A reply can come in two say requests: its first sentence, sent while the
model still writes, and the rest, which ``continues`` it. The rest goes
straight after the first and is dropped if the first was cut off. Each
sentence is synthesised while the one before plays.

Every say request passes the reply checker first (``guard.SayGuard``): one
that fails is replaced by a fallback that fits it, whoever sent it. The check
reads the sentence's meaning (milliseconds of a small model), so it runs on
its own thread, never on the bus's: requests wait for it in arrival order, at
most ``CHECKS_WAITING`` of them (beyond that the oldest is dropped, reported). A say is bounded
in length (the guard cuts it at a sentence) and in time (``max_say_sec``:
cut off after that). A stop, a hand raise or an emergency stop ends whatever
plays within a block of sound, whatever the say's ``interruptible`` flag; an
emergency stop also drops everything queued.

A reply prepared for a pending trigger comes first as a ``SpeechPrepare``:
its sentences are synthesised on their own thread, while the robot goes on
speaking, and kept (a few dozen sentences at most), so that when it is said
its sound starts at once (a say that needs a sentence being made waits for it).
"""

from __future__ import annotations

import collections
import itertools
import logging
import queue as fifo
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from heedful.shared import messages as m

from .guard import Origin, SayGuard, shorten
from .sinks import Sink
from .synth import Synth, sentences

log = logging.getLogger(__name__)


@dataclass
class _Queued:
    order: int
    request: m.SayRequest
    received_at: float


class Speaker:
    """Plays say requests one at a time on its own thread; reports each as SpeechState."""

    #: Sentences whose sound is kept after being made ahead (oldest dropped first).
    SOUNDS_KEPT = 32
    #: How long a say waits for a sentence the prepare thread is making before making it itself.
    WAIT_FOR_MAKING_SEC = 3.0
    #: Say requests waiting for their check; a flood beyond this drops the oldest.
    CHECKS_WAITING = 16
    #: A question heard for less than this is cut by an engagement reply (``_preempt``).
    PREEMPT_SEC = 0.5

    def __init__(self, synth: Synth, sink: Sink, report: Callable[[m.SpeechState], None], *,
                 per_priority: int = 2, ttl_sec: float = 30.0, guard: SayGuard | None = None, max_say_sec: float = 30.0) -> None:
        self.synth = synth
        self.guard = guard or SayGuard()
        self.max_say_sec = max_say_sec
        #: Why a say was changed before it was queued (refused, cut), by say id: its states carry it.
        self._changed: dict[str, str] = {}
        self.sink = sink
        self.report = report
        self.per_priority = per_priority
        self.ttl_sec = ttl_sec
        #: One FIFO per priority, in speaking order.
        self._queues: dict[str, collections.deque[_Queued]] = {p: collections.deque() for p in sorted(m.SPEAK_ORDER, key=m.SPEAK_ORDER.get)}
        self._order = itertools.count()
        self._ready = threading.Condition()
        self._stop_current = threading.Event()
        self._current: m.SayRequest | None = None
        #: When the current say's sound began (None while its first sound is being made).
        self._current_started: float | None = None
        #: Why the current say was cut, if speech-out cut it itself (its state's detail).
        self._cut_why = ""
        #: Set once by close(); every thread's wait loop reads it (each under its own condition, notified).
        self._closing = threading.Event()
        self.not_said = 0
        self._warned_at = 0.0
        #: Say requests cut off or failed lately: what continues them is not said.
        self._cut: collections.deque[str] = collections.deque(maxlen=64)
        #: Sentences to synthesise ahead, and their sound once made, newest last.
        self._to_prepare: collections.deque[m.SpeechPrepare] = collections.deque(maxlen=4)
        #: The first sentences of engagement says being checked now: made before anything prepared.
        self._first_sounds: collections.deque[tuple[str, float]] = collections.deque(maxlen=4)
        self._sounds: collections.OrderedDict[tuple[str, float], np.ndarray] = collections.OrderedDict()
        self._sounds_lock = threading.Lock()  # the prepare thread fills it, the speaker thread reads it
        #: Sentences the prepare thread is making now: a say that needs one waits for it rather than make it twice.
        self._making: dict[tuple[str, float], threading.Event] = {}
        self._prepare_ready = threading.Condition()
        self.prepared_hits = 0
        #: Say requests not checked yet, in arrival order, and where each came from.
        self._unchecked: collections.deque[tuple[_Queued, Origin]] = collections.deque()
        #: A request is being checked now: the next to play waits for it (it may come first).
        self._in_check = False
        #: Requests numbered below this arrived before the last emergency stop: never said.
        self._silenced_below = -1
        self.thread = threading.Thread(target=self._run, name="speaker", daemon=True)
        self.thread.start()
        self._checker = threading.Thread(target=self._check_loop, name="say-check", daemon=True)
        self._checker.start()
        # Sound made ahead while the robot speaks: a trigger that fires as a question ends finds it made.
        self._preparer = threading.Thread(target=self._prepare_loop, name="prepare-ahead", daemon=True)
        self._preparer.start()

    def say(self, request: m.SayRequest, received_at: float | None = None, origin: Origin = "engagement") -> None:
        """Hand a request to be checked, then queued (safe on a bus thread: it only queues).

        ``origin`` is the key it came on (``engagement/say`` or ``quiz/say``).
        """
        dropped: _Queued | None = None
        with self._ready:
            if len(self._unchecked) >= self.CHECKS_WAITING:
                dropped = self._unchecked.popleft()[0]
            self._unchecked.append((_Queued(next(self._order), request, received_at or time.time()), origin))
            self._ready.notify_all()
        if request.priority == "engagement":
            # Its first sentence's sound is made while it is checked (tens of milliseconds of the meaning
            # model, more while the model server writes): a refused one's sound is only never played.
            first = sentences(shorten(request.text, self.guard.max_chars))[:1]
            with self._prepare_ready:
                self._first_sounds.extend((sentence, request.pace) for sentence in first)
                self._prepare_ready.notify_all()
        if dropped is not None:
            self._not_said(dropped, f"dropped: more than {self.CHECKS_WAITING} say requests waiting for their check")

    def _check_loop(self) -> None:
        while True:
            with self._ready:
                while not self._closing.is_set() and not self._unchecked:
                    self._ready.wait()
                if self._closing.is_set():
                    return
                item, origin = self._unchecked.popleft()
                self._in_check = True
            try:
                self._queue(item, origin)
            except Exception:  # noqa: BLE001 - the checking thread outlives any one request
                log.exception("checking %s failed", item.request.id)
                self._not_said(item, "its check failed")
            finally:
                with self._ready:
                    self._in_check = False
                    self._ready.notify_all()

    def _queue(self, item: _Queued, origin: Origin) -> None:
        """Check a request, then queue it; when its priority's queue is full the oldest there is dropped."""
        request, why = self.guard.check(item.request, origin)
        if item.order < self._silenced_below:  # an emergency stop came while it was being checked
            self._not_said(item, "emergency stop")
            return
        dropped: _Queued | None = None
        with self._ready:
            if why:
                self._changed[request.id] = why
                while len(self._changed) > 64:
                    self._changed.pop(next(iter(self._changed)))
                if why.startswith("refused"):
                    self._cut.append(request.id)  # the rest of a refused reply is not said either
            queue = self._queues[request.priority]
            if len(queue) >= self.per_priority:
                dropped = queue.popleft()
            queued = _Queued(item.order, request, item.received_at)
            current = self._current
            if request.continues and current is not None and current.id == request.continues:
                queue.appendleft(queued)  # its beginning is playing: the rest goes next
            else:
                queue.append(queued)
            self._preempt(request, current)
            self._ready.notify_all()
        if dropped is not None:
            self._not_said(dropped, f"dropped: more than {self.per_priority} {request.priority} requests queued")

    def _preempt(self, request: m.SayRequest, current: m.SayRequest | None) -> None:
        """An engagement reply that comes as a question is only beginning cuts it (under ``_ready``).

        A trigger and the quiz's next question can cross on the bus: the question
        is taken first and the reply waits for all of it, though the robot saw the
        child go before it began. Cut within ``PREEMPT_SEC`` of its first sound, the
        reply is said first, and the quiz asks the question again (as after a raised
        hand: an interrupted question is not asked yet). Feedback is never cut this
        way (the child would not hear whether they were right), nor a question heard
        for longer.
        """
        if request.priority != "engagement" or current is None or current.priority != "question":
            return
        started = self._current_started
        if started is None or time.time() - started < self.PREEMPT_SEC:
            self._cut_why = "cut for an engagement reply as it began"
            self._stop_current.set()

    def prepare(self, request: m.SpeechPrepare) -> None:
        """Synthesise ``request.text`` now, beside what plays, and keep its sound; nothing is played."""
        with self._prepare_ready:
            self._to_prepare.append(request)
            self._prepare_ready.notify_all()

    def _prepare_loop(self) -> None:
        while True:
            with self._prepare_ready:
                while not self._closing.is_set() and not self._to_prepare and not self._first_sounds:
                    self._prepare_ready.wait()
                if self._closing.is_set():
                    return
                # A say waiting for its check needs its sound first: a prepared reply only may be said.
                first = self._first_sounds.popleft() if self._first_sounds else None
                ahead = self._to_prepare.popleft() if first is None else None
            try:
                if first is not None:
                    self._make(*first)
                else:
                    self._synthesise_ahead(ahead)
            except Exception:  # noqa: BLE001 - a failure here only costs the head start
                log.exception("could not make a sound ahead")

    def queued(self) -> int:
        """How many requests wait (to be checked, or to be said)."""
        with self._ready:
            return len(self._unchecked) + sum(len(q) for q in self._queues.values())

    def stop(self, request: m.StopSpeech) -> None:
        """Cut the current utterance (if it is the one named, or none is named), interruptible or not.

        A stop comes when a hand goes up or the engagement service says so: the
        child's turn matters more than finishing any sentence.
        """
        current = self._current
        if current and request.say_id in ("", current.id):
            self._stop_current.set()

    def emergency_stop(self, reason: str) -> None:
        """Cut what plays and drop everything queued (each reported failed): the robot falls silent."""
        with self._ready:
            self._silenced_below = next(self._order)
            dropped = [item for item, _ in self._unchecked]
            self._unchecked.clear()
            dropped += [item for queue in self._queues.values() for item in queue]
            for queue in self._queues.values():
                queue.clear()
        self._stop_current.set()
        for item in dropped:
            self._not_said(item, "emergency stop")
        log.warning("emergency stop (%s): cut what was playing, dropped %d queued", reason, len(dropped))

    def _next(self) -> _Queued | None:
        """The first request of the highest non-empty priority (under the lock)."""
        for queue in self._queues.values():
            if queue:
                return queue.popleft()
        return None

    def _run(self) -> None:
        while True:
            with self._ready:
                # A request still being checked may come before anything queued: wait for its check (milliseconds).
                while not self._closing.is_set() and (self._unchecked or self._in_check or (item := self._next()) is None):
                    self._ready.wait()
                if self._closing.is_set():
                    return
            try:
                if time.time() - item.received_at > self.ttl_sec:
                    self._not_said(item, f"expired: waited more than {self.ttl_sec:g} s")
                else:
                    self._play(item)
            except Exception:  # noqa: BLE001 - the speaker thread outlives any one utterance
                log.exception("speaking %s failed", item.request.id)

    def _synthesise_ahead(self, request: m.SpeechPrepare) -> None:
        """Make and keep the sound of each sentence not kept yet (on its own thread, beside what plays).

        The reply is read by the guard too (nothing is decided: its meaning is kept), so
        its check when it is said costs a look-up rather than the model's milliseconds.
        That reading comes after the first sentence's sound: a reply announced late
        (made just before its trigger fires) needs that sound most, and the check
        costs a say a tenth of what a sentence's synthesis does.
        """
        try:
            parts = sentences(request.text)
            for sentence in parts[:1]:
                self._make(sentence, request.pace)
            self.guard.read_ahead(request.text)
            for sentence in parts[1:]:
                self._make(sentence, request.pace)
            log.debug("made the sound of %s ahead", request.about or "a reply")
        except Exception:  # noqa: BLE001 - a failure here only costs the head start
            log.exception("could not synthesise ahead for %s", request.about)

    def _make(self, sentence: str, pace: float) -> None:
        """Make and keep one sentence's sound, unless it is kept or being made already."""
        key = (sentence, pace)
        with self._sounds_lock:
            if key in self._sounds or key in self._making:
                return
            made = self._making[key] = threading.Event()
        try:
            pieces = list(self.synth.chunks(sentence, pace))
            if pieces:
                with self._sounds_lock:
                    self._sounds[key] = np.concatenate(pieces)
                    while len(self._sounds) > self.SOUNDS_KEPT:
                        self._sounds.popitem(last=False)
        finally:
            with self._sounds_lock:
                del self._making[key]
            made.set()

    def _chunks(self, text: str, pace: float) -> Iterator[np.ndarray]:
        """The sound of ``text``, sentence by sentence: kept ones at once, the rest synthesised."""
        for sentence in sentences(text):
            with self._sounds_lock:
                making = self._making.get((sentence, pace))
            if making is not None:
                making.wait(self.WAIT_FOR_MAKING_SEC)  # being made ahead right now: sooner than starting again
            with self._sounds_lock:
                kept = self._sounds.get((sentence, pace))
            if kept is not None:
                self.prepared_hits += 1
                yield kept
            else:
                yield from self.synth.chunks(sentence, pace)

    def _not_said(self, item: _Queued, why: str) -> None:
        self.not_said += 1
        log.debug("not saying %s (%s): %s", item.request.id, item.request.priority, why)
        if time.monotonic() - self._warned_at > 10:  # a flood must not flood the journal too
            self._warned_at = time.monotonic()
            log.warning("not saying %s (%s): %s (%d not said so far)", item.request.id, item.request.priority, why, self.not_said)
        self.report(self._state(item.request, item, "failed", ended_at=time.time(), detail=why))

    def _play(self, item: _Queued) -> None:
        request = item.request
        if request.continues and request.continues in self._cut:
            log.info("not saying %s: %s, which it continues, was cut off", request.id, request.continues)
            self._cut.append(request.id)
            self.report(self._state(request, item, "interrupted", ended_at=time.time(), detail="the sentence before it was cut off"))
            return
        with self._ready:
            self._current, self._current_started, self._cut_why = request, None, ""
            self._stop_current.clear()
        started: list[float] = []
        # A say is bounded in time too: whatever its length, it ends after max_say_sec.
        too_long = threading.Timer(self.max_say_sec, self._stop_current.set)
        too_long.daemon = True
        too_long.start()

        def first_audio() -> None:
            started.append(time.time())
            self._current_started = started[0]
            self.report(self._state(request, item, "started", started_at=started[0]))

        try:
            finished = self.sink.play(_ahead(self._chunks(request.text, request.pace), self._stop_current), self.synth.sample_rate,
                                      self._stop_current, first_audio, request.id)
            state = "finished" if finished else "interrupted"
            detail = self._changed.pop(request.id, "")
            if not finished and not too_long.is_alive():
                detail = f"cut off after {self.max_say_sec:g} s"
            elif not finished and self._cut_why:
                detail = self._cut_why
        except Exception as exc:  # noqa: BLE001 - any failure (Piper's, PortAudio's) reports the saying as failed
            log.error("could not say %s: %s: %s", request.id, type(exc).__name__, exc)
            state, detail = "failed", f"{type(exc).__name__}: {exc}"[:300]
        finally:
            too_long.cancel()
            with self._ready:
                self._current = None
        if state != "finished":
            self._cut.append(request.id)
        ended = time.time()
        log.info("%s %s (%s, %d characters)", state, request.id, request.priority, len(request.text))
        log.debug("said %s: %s", request.id, request.text)  # the robot's words stay out of the journal at INFO
        self.report(self._state(request, item, state, started_at=started[0] if started else None, ended_at=ended, detail=detail))  # type: ignore[arg-type]

    @staticmethod
    def _state(request: m.SayRequest, item: _Queued, state: str, *, started_at: float | None = None,
               ended_at: float | None = None, detail: str = "") -> m.SpeechState:
        return m.SpeechState(
            say_id=request.id, state=state, priority=request.priority, about=request.about,  # type: ignore[arg-type]
            requested_at=item.received_at, started_at=started_at, ended_at=ended_at,
            first_audio_sec=(started_at - item.received_at) if started_at else None, detail=detail, t=time.time(),
        )

    def close(self) -> None:
        """Cut what is playing and stop the thread."""
        self._stop_current.set()
        with self._ready:
            self._closing.set()
            self._ready.notify_all()
        with self._prepare_ready:
            self._prepare_ready.notify_all()
        self.thread.join(timeout=2)
        self._checker.join(timeout=2)
        self._preparer.join(timeout=2)


def _ahead(chunks: Iterator[np.ndarray], stop: threading.Event, depth: int = 2) -> Iterator[np.ndarray]:
    """The same audio, with the next sentence synthesised on a thread while this one plays.

    A stop ends it at once, even while a long sentence is still being made."""
    made: fifo.Queue[np.ndarray | BaseException | None] = fifo.Queue(maxsize=depth)
    gone = threading.Event()  # the player stopped listening (a stop cut the utterance)

    def hand_over(item: np.ndarray | BaseException | None) -> bool:
        while not gone.is_set():
            try:
                made.put(item, timeout=0.1)
                return True
            except fifo.Full:
                continue
        return False

    def produce() -> None:
        try:
            for chunk in chunks:
                if not hand_over(chunk):
                    return
            hand_over(None)
        except Exception as exc:  # noqa: BLE001 - handed to the player, which raises it
            hand_over(exc)

    threading.Thread(target=produce, name="synth-ahead", daemon=True).start()
    try:
        while not stop.is_set():
            try:
                item = made.get(timeout=0.05)
            except fifo.Empty:
                continue
            if item is None:
                return
            if isinstance(item, BaseException):
                raise item
            yield item
    finally:
        gone.set()
