"""Replies prepared ahead for pending triggers (issue 15).

The timed triggers (face_absent, no_movement, no_answer, struggling) are announced by the
engagement service seconds before they fire; those that fire the moment they hold
(hand_raised, head_turned) are announced as "anticipated" while they may fire (issue 25).
The gateway makes the reply then, so it is ready the moment the trigger fires. An
anticipated one is made only where its prompt is the same whatever the snapshot shows
(the grounded few-shot prompt: type, topic and cues): a prompt that lists the readings
would never fit the snapshot of the raised hand. A prepared reply is used
only when the fired trigger's situation matches the one it was made for (the
quiz may have moved on meanwhile, if the reply does not speak of it); a
cancelled announcement drops it, and a real trigger that finds the model busy
with a preparation cancels that preparation rather than wait behind it.
"""

from __future__ import annotations

import asyncio
import logging
import re
import time
from collections.abc import Callable
from dataclasses import dataclass

import msgspec

from heedful.shared import messages as m

from .attempts import Judged, pick
from .backend import Backend
from .checks import THREADS
from .responder import Responder

log = logging.getLogger(__name__)

#: Cues a prepared reply may lack: they colour the moment (the child also looks tired) but a
#: reply made without them still fits it. The others (a struggling child's wrong streak or
#: frown) are the moment itself.
COLOURING: frozenset[str] = frozenset({"tired"})
#: Time kept before a trigger fires for its prepared reply's sound to be made (Piper took
#: 0.5-0.8 s for a two-sentence reply while the demo ran).
SOUND_SEC = 1.0
#: Times an anticipated reply that came out a fallback is made again before its trigger fires.
RETRIES = 2


@dataclass
class Taken:
    """What a fired trigger found prepared: the reply to say (None: make a fresh one), and how long it
    waited for it while it was still being made: the preparation's time in the model, queued for it, and
    its candidates' checks. A fresh reply keeps it on its record (``LLMResponse.prepared_wait_sec``)."""

    reply: m.LLMResponse | None
    waited_sec: float = 0.0


@dataclass
class Preparation:
    """One pending trigger's reply, being made or made."""

    pending: m.PendingTrigger
    task: asyncio.Task[m.LLMResponse]
    started: float
    #: Set when its trigger fires while it is being made: the first passing candidate will do.
    wanted: asyncio.Event


class Prepared:
    """The replies prepared ahead, per robot and announcement."""

    def __init__(self, responder: Responder, on_ready: Callable[[str, m.PreparedReply], None] | None = None) -> None:
        self.responder = responder
        #: Told of each reply made ahead (not of fallbacks), so its sound can be made ahead too.
        self.on_ready = on_ready
        self._by_id: dict[tuple[str, str], Preparation] = {}
        #: How often an anticipated reply that came out a fallback was made again, by robot and announcement.
        self._retries: dict[tuple[str, str], int] = {}
        #: Anticipated replies cancelled to make way for real work, to be made again after it.
        self._deferred: dict[tuple[str, str], m.PendingTrigger] = {}

    def fits(self, fired: m.Trigger, made_for: m.Trigger, robot_id: str) -> str:
        """Whether the fired trigger asks what the prepared one asked: "same" (the
        same prompt: type, mode, what the prompt shows of the snapshot and the
        quiz), "quiz" (the same but for the quiz, which moved on meanwhile), or "no"."""
        if fired.type != made_for.type:
            return "no"
        mode = self.responder.mode_for(robot_id)
        asked = self.responder.prompt_for(fired, mode).record
        if asked == self.responder.prompt_for(made_for, mode).record:
            return "same"
        # A cue that colours the moment without changing it (``tired``: a yawn seen as the
        # trigger fired) does not make the reply prepared without it unfit.
        if set(fired.cues) ^ set(made_for.cues) <= COLOURING:
            made_for = msgspec.structs.replace(made_for, cues=fired.cues)
            if asked == self.responder.prompt_for(made_for, mode).record:
                return "same"
        moved_on = msgspec.structs.replace(made_for, quiz=fired.quiz)
        return "quiz" if asked == self.responder.prompt_for(moved_on, mode).record else "no"

    def _snapshot_free(self, trigger: m.Trigger, robot_id: str) -> bool:
        """Whether ``trigger``'s prompt stays the same when the readings a hand or a head changes do."""
        obs = trigger.observation
        other = msgspec.structs.replace(obs, hand_raised=not obs.hand_raised, gaze_on_robot=1.0 - obs.gaze_on_robot,
                                        head_yaw_deg=obs.head_yaw_deg + 30.0)
        mode = self.responder.mode_for(robot_id)
        moved = msgspec.structs.replace(trigger, observation=other)
        return self.responder.prompt_for(trigger, mode).record == self.responder.prompt_for(moved, mode).record

    def announce(self, pending: m.PendingTrigger, robot_id: str) -> None:
        """Start (state "pending") or drop (state "cancelled") a preparation. Runs on the loop."""
        key = (robot_id, pending.id)
        if pending.state == "cancelled":
            self._deferred.pop(key, None)
            self._retries.pop(key, None)
            old = self._by_id.pop(key, None)
            if old is not None:
                old.task.cancel()
                log.info("dropped the reply prepared for %s on %s: %s", pending.type, robot_id,
                         "no question is open" if pending.anticipated else "the condition ended")
            return
        if key in self._by_id:
            return
        trigger = made_for(pending, robot_id)
        if pending.anticipated and not self._snapshot_free(trigger, robot_id):
            log.debug("not preparing %s on %s ahead: its prompt shows the snapshot", pending.type, robot_id)
            return
        # A preparation may take until its trigger fires, plus the live deadline.
        # More candidates only while they leave time to make the reply's sound before it fires.
        until_fire = max(0.0, pending.fires_at - time.time())
        deadline = until_fire + self.responder.config.deadline_sec
        wanted = asyncio.Event()
        task = asyncio.get_running_loop().create_task(self.responder.respond(trigger, robot_id, record=False, deadline_sec=deadline,
                                                                                    kind="prepared", ready_by_sec=until_fire - SOUND_SEC,
                                                                                    wanted=wanted))
        self._by_id[key] = Preparation(pending, task, time.time(), wanted)
        task.add_done_callback(lambda done: self._made(key, done))
        log.info("preparing the reply for %s on %s, due in %.1f s", pending.type, robot_id, pending.fires_at - time.time())

    def _made(self, key: tuple[str, str], task: asyncio.Task[m.LLMResponse]) -> None:
        prep = self._by_id.get(key)
        if prep is None or prep.task is not task or task.cancelled() or task.exception() is not None:
            return
        made = task.result()
        robot_id, pending = key[0], prep.pending
        if made.fallback_used:
            # An anticipated trigger may not fire for a while: try again (a few times), rather than make it
            # afresh when it fires (a classroom's fresh hand reply then missed its deadline).
            if pending.anticipated and self._retries.get(key, 0) < RETRIES:
                self._retries[key] = self._retries.get(key, 0) + 1
                del self._by_id[key]
                log.info("the reply made ahead for %s on %s was a fallback (%s); making it again", pending.type, robot_id,
                         made.fallback_reason)
                self.announce(_again(pending), robot_id)
            return
        if self.on_ready is None:
            return
        self.on_ready(robot_id, m.PreparedReply(pending_id=pending.id, robot_id=robot_id, type=pending.type, text=made.text,
                                                made_sec=made.total_sec, t=time.time()))

    def busy(self) -> bool:
        """Whether a preparation is still being made."""
        return any(not prep.task.done() for prep in self._by_id.values())

    def make_way(self, kind: str = "", *, backend: Backend | None = None) -> None:
        """A real trigger of type ``kind`` (or a child's question on ``backend``) is waiting: cancel
        preparations still being made on its model server (their trigger may never fire).

        An anticipated one is made again by :meth:`resume` once the real work is done: it may
        still fire, and it was announced only once.
        """
        needed = backend if backend is not None else self.responder.backend_for(kind)
        for key, prep in list(self._by_id.items()):
            if not prep.task.done() and self.responder.backend_for(prep.pending.type) is needed:
                prep.task.cancel()
                del self._by_id[key]
                if prep.pending.anticipated:
                    self._deferred[key] = prep.pending
                log.info("cancelled the preparation for %s: %s needs the model now", prep.pending.type, kind or "a question")

    def resume(self) -> None:
        """Prepare again the anticipated replies that made way, now that the real work is done. Runs on the loop."""
        deferred, self._deferred = self._deferred, {}
        for (robot_id, _), pending in deferred.items():
            self.announce(_again(pending), robot_id)

    async def take(self, trigger: m.Trigger, robot_id: str, wait: float, received: float) -> Taken:
        """The prepared reply for a fired trigger, if it fits (``Taken.reply``, else None), waiting up to
        ``wait`` for one being made, and how long it waited (``Taken.waited_sec``)."""
        self._deferred.pop((robot_id, trigger.pending_id), None)
        self._retries.pop((robot_id, trigger.pending_id), None)
        prep = self._by_id.pop((robot_id, trigger.pending_id), None) if trigger.pending_id else None
        if prep is None:
            return Taken(None)
        fit = self.fits(trigger, made_for(prep.pending, robot_id), robot_id)
        if fit == "no":
            prep.task.cancel()
            log.info("the reply prepared for %s does not fit the fired snapshot; making a fresh one", trigger.type)
            return Taken(None)
        # Its trigger has fired: the reply is wanted now, as a fired trigger's would be (issue 30: a hand raised
        # before its reply was ready waited behind other robots' work, then for more candidates).
        prep.wanted.set()  # its slot request, waiting or yet to come, ranks as a fired trigger's (Slots)
        waiting = time.monotonic()
        try:
            made = await asyncio.wait_for(asyncio.shield(prep.task), wait)
        except (TimeoutError, asyncio.CancelledError):
            prep.task.cancel()
            log.info("the reply prepared for %s was not ready in %.1f s; making a fresh one", trigger.type, wait)
            return Taken(None, time.monotonic() - waiting)
        waited = time.monotonic() - waiting
        if made.fallback_used:
            log.info("the reply prepared for %s was a fallback (%s); making a fresh one", trigger.type, made.fallback_reason)
            return Taken(None, waited)  # a fresh attempt may do better than a fallback made ahead
        if fit == "quiz" and _mentions(made.text, prep.pending.quiz):
            log.info("the reply prepared for %s speaks of the question before; making a fresh one", trigger.type)
            return Taken(None, waited)
        # The fired snapshot rules: checked again against it (its question's answer, its readings).
        checked = await THREADS.run(True, self.responder.check, trigger, made.text, [], robot_id)
        if not checked.ok:
            log.info("the reply prepared for %s fails against the fired snapshot (%s); making a fresh one", trigger.type, checked.verdict)
            return Taken(None, waited)
        if checked.repeats:
            made = await self._unrepeated(trigger, made, checked, robot_id)
        now = time.time()
        self.responder.remember(robot_id, made.text, trigger.quiz)
        log.info("%s on %s: prepared reply used (made in %.2f s ahead, served %.3f s after it arrived): %s",
                 trigger.type, robot_id, made.total_sec, now - received, made.text)
        return Taken(msgspec.structs.replace(made, trigger_id=trigger.id, received_at=received, total_sec=max(0.0, now - received),
                                       t=now, prepared=True, prepared_sec=made.total_sec), waited)

    async def _unrepeated(self, trigger: m.Trigger, made: m.LLMResponse, checked: Judged, robot_id: str) -> m.LLMResponse:
        """A reply made ahead that says a sentence said to the robot since it was made (its candidates were checked
        for repeats then, not now): another of its passing candidates that repeats none, checked against the fired
        snapshot, if one is at hand; else it as it is. Issue 26: no sentence said twice in a session while another
        fitting one is at hand (a demo said "Go ahead, I am listening." to two raised hands, the second made ahead
        while the first was being said).

        The candidate said, and any other that wrote the same words, is not checked again: its check gives the
        same sentence said since (the checks run one after another on the urgent threads, a child waiting)."""
        passed = [(checked, -1)]
        for index in _others(made):
            other = await THREADS.run(True, self.responder.best, trigger, made.attempts[index].raw, [], complete=True, robot_id=robot_id)
            if other.ok and other.text != checked.text:
                passed.append((other, index))
        best, index = pick(passed)
        if index < 0:
            return made
        log.info("the reply prepared for %s repeats a sentence said since; another of its candidates is said", trigger.type)
        attempts = [msgspec.structs.replace(a, chosen=i == index) for i, a in enumerate(made.attempts)]
        return msgspec.structs.replace(made, text=best.text, attempts=attempts)


def _others(made: m.LLMResponse) -> list[int]:
    """The passing candidates of ``made`` but the one said (marked chosen, or the only one that passed), one of each
    output written more than once, and none that wrote what the said one wrote."""
    ok = [i for i, a in enumerate(made.attempts) if a.verdict == "ok"]
    said = [i for i in ok if made.attempts[i].chosen] or (ok if len(ok) == 1 else [])
    seen = {made.attempts[i].raw.strip() for i in said}
    seen.add(made.text.strip())
    others = []
    for i in ok:
        raw = made.attempts[i].raw.strip()
        if raw not in seen:
            seen.add(raw)
            others.append(i)
    return others


def _mentions(text: str, quiz: m.QuizContext | None) -> bool:
    """Whether ``text`` names the topic (or a word of it) of the question it was made during."""
    if quiz is None or not quiz.topic:
        return False
    words = {w for w in re.findall(r"[a-z]+", quiz.topic.lower()) if len(w) > 3}
    stems = {w[:5] for w in words}  # "multiplication" and "multiply", "fractions" and "fraction"
    return any(w[:5] in stems for w in re.findall(r"[a-z]+", text.lower()) if len(w) > 3)


def _again(pending: m.PendingTrigger) -> m.PendingTrigger:
    """An anticipated announcement to be made again from now, with as long to make it as when it was announced."""
    return msgspec.structs.replace(pending, fires_at=time.time() + max(0.0, pending.fires_at - pending.t))


def made_for(pending: m.PendingTrigger, robot_id: str) -> m.Trigger:
    """The trigger a pending announcement will become, with the snapshot it was announced with."""
    return m.Trigger(id=pending.id, robot_id=robot_id, type=pending.type, priority=m.PRIORITY[pending.type],
                     observation=pending.observation, quiz=pending.quiz, t=pending.t, cues=pending.cues)
