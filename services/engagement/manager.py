"""The engagement state machine: prioritised triggers, snapshots, cooldowns.

It is pure: messages and the time go in, messages to publish come out, so
tests drive it with a scripted clock. The service around it only moves
messages between the bus and :meth:`EngagementManager.handle`/:meth:`tick`.

Rules, from the paper (Section III-C) and what a teacher would expect:

- each trigger type's condition is stated once, in the trigger table
  (:mod:`.triggers`); the conditions are checked in the configured priority
  (the paper's fixed order by default) and at most one trigger fires per
  evaluation: the highest active condition, or nothing if that one is
  cooling down (a lower one never slips in under it);
- each type has its own cooldown, so no other type's cooldown holds back a
  hand raise;
- while the robot speaks or waits for a response, passive triggers wait; a
  hand raise still fires and asks speech to stop;
- the timed conditions run on the child's current state, not on the 5 s
  window the prompt describes: the face has been gone (``face_absent_sec``
  in the observation) or the body still (``no_movement_sec``) for the
  configured time, counted from when it happened, so a trigger fires on
  time between two observations too; ``head_turned`` uses the current gaze;
- the trigger carries the observation that made it true when it fired;
- when no response arrives in time the robot says a fallback itself.
"""

from __future__ import annotations

import logging
import uuid
from dataclasses import dataclass, field

import msgspec

from heedful.shared import messages as m
from heedful.shared.fallbacks import Fallbacks
from heedful.shared.validation import validate

from .config import EngagementConfig
from .triggers import TRIGGERS, cues

log = logging.getLogger(__name__)

Outgoing = m.Trigger | m.SayRequest | m.StopSpeech | m.PendingTrigger | m.SpeechPrepare
#: Utterances tracked as playing at most (the robot has one voice).
MAX_SPEAKING = 16


@dataclass
class Pending:
    """A trigger waiting for the gateway's response."""

    trigger: m.Trigger
    fired_at: float
    #: The say request of the first sentence, when the reply streams in two parts.
    first_say: m.SayRequest | None = None


@dataclass
class EngagementManager:
    """Turns observations, quiz state and speech state into triggers and speech."""

    config: EngagementConfig
    robot_id: str
    fallbacks: Fallbacks = field(default_factory=Fallbacks)
    observation: m.Observation | None = None
    observed_at: float = 0.0
    quiz: m.QuizContext | None = None
    #: When the face was last seen (None: not seen since start).
    face_seen_at: float | None = None
    face_missing_since: float | None = None
    #: When the child last moved, on this clock.
    still_since: float | None = None
    last_fired: dict[str, float] = field(default_factory=dict)
    speaking: dict[str, float] = field(default_factory=dict)
    pending: dict[str, Pending] = field(default_factory=dict)
    #: Timed and anticipated triggers announced ahead and not yet fired, by type.
    announced: dict[str, m.PendingTrigger] = field(default_factory=dict)
    #: When the robot last finished saying something of its own to the child (an engagement reply).
    spoke_at: float | None = None

    # inputs -----------------------------------------------------------------

    def handle(self, msg: m.Message, now: float) -> list[Outgoing]:
        """Take one message from the bus; returns what to publish."""
        match msg:
            case m.Observation():
                self._observe(msg, now)
            case m.QuizContext():
                self.quiz = msg
            case m.SpeechState(state="started"):
                self.speaking[msg.say_id] = now
                if len(self.speaking) > MAX_SPEAKING:  # a flood of "started" cannot grow it: one voice, a few at most
                    del self.speaking[next(iter(self.speaking))]
                if msg.priority != "engagement" and any(TRIGGERS[p.trigger.type].interrupts for p in self.pending.values()):
                    # A question the quiz began just as the hand went up: the child speaks first.
                    return [m.StopSpeech(reason="hand_raised", say_id=msg.say_id, t=now), *self.tick(now)]
            case m.SpeechState():
                self.speaking.pop(msg.say_id, None)
                if msg.priority == "engagement" and msg.state == "finished":
                    self.spoke_at = now
            case m.LLMResponse():
                return self._respond(msg)
            case m.PreparedReply():
                return self._prepare_speech(msg, now) + self.tick(now)
        return self.tick(now)

    def speaker_changed(self, now: float) -> None:
        """Speech-out restarted or died: what it was saying will never end, so stop waiting for it."""
        if self.speaking:
            log.warning("speech-out went away or restarted; %d utterance(s) taken as over", len(self.speaking))
        self.speaking.clear()

    def _observe(self, obs: m.Observation, now: float) -> None:
        self.observation, self.observed_at = obs, now
        self.still_since = now - obs.no_movement_sec
        if obs.face_now is None:  # a sender without the current state: the window's verdict, from now
            if obs.face_detected:
                self.face_seen_at, self.face_missing_since = now, None
            elif self.face_missing_since is None:
                self.face_missing_since = now
        elif obs.face_now:
            self.face_seen_at, self.face_missing_since = now, None
        else:
            self.face_missing_since = now - obs.face_absent_sec

    # evaluation -------------------------------------------------------------

    def fresh(self, now: float) -> m.Observation | None:
        """The latest observation, unless it is too old to act on (a dead camera is not an absent child)."""
        obs = self.observation
        return obs if obs is not None and now - self.observed_at <= self.config.observation_stale_sec else None

    def active(self, now: float) -> list[str]:
        """The trigger conditions true now, highest priority first."""
        return [kind for kind in self.config.order if TRIGGERS[kind].holds(self, now)]

    def cooled_in(self, kind: str, now: float) -> float:
        """Seconds until ``kind``'s cooldown since it last fired ends (0 or less: not cooling)."""
        last = self.last_fired.get(kind)
        return last + getattr(self.config.cooldown_sec, kind) - now if last is not None else 0.0

    def cooling(self, kind: str, now: float) -> bool:
        """Whether ``kind`` fired within its cooldown."""
        return self.cooled_in(kind, now) > 0

    def busy(self, now: float) -> bool:
        """Speaking, or waiting for a response to say."""
        limit = self.config.max_speech_sec
        for say_id, started in list(self.speaking.items()):
            if now - started > limit:
                log.warning("speech %s started %.0f s ago and never ended; taking it as over", say_id, now - started)
                del self.speaking[say_id]
        return bool(self.speaking) or bool(self.pending)

    def tick(self, now: float) -> list[Outgoing]:
        """Evaluate the conditions and the response timeouts; returns what to publish."""
        out: list[Outgoing] = self._expire(now) + self._announce(now)
        active = self.active(now)
        if not active:
            return out
        kind = active[0]
        if self.cooling(kind, now):
            return out
        if not TRIGGERS[kind].interrupts and self.busy(now):
            return out
        trigger = self._fire(kind, now)
        if TRIGGERS[kind].interrupts:
            if self.speaking:
                out.append(m.StopSpeech(reason="hand_raised", t=now))
            # The child's question comes first: what was pending is no longer fitting.
            for stale in list(self.pending):
                if stale != trigger.id:
                    log.info("dropping the pending response to %s: a hand went up", self.pending[stale].trigger.type)
                    del self.pending[stale]
        self.pending[trigger.id] = Pending(trigger, now)
        out.append(trigger)
        return out

    def _fire(self, kind: str, now: float) -> m.Trigger:
        snapshot = self.observation or _empty_observation(now)
        self.last_fired[kind] = now
        announced = self.announced.pop(kind, None)
        return m.Trigger(
            id=f"t-{uuid.uuid4().hex[:12]}",
            robot_id=self.robot_id,
            type=kind,  # type: ignore[arg-type]
            priority=getattr(self.config.priority, kind),
            observation=snapshot,
            quiz=self.quiz,
            t=now,
            pending_id=announced.id if announced else "",
            cues=cues(kind, self, now),
        )

    # announcements ----------------------------------------------------------

    def _announce(self, now: float) -> list[Outgoing]:
        """Announce timed triggers ``pending_lead_sec`` ahead; cancel those whose condition ended.

        An anticipated trigger is announced while a question is open and the child is seen, from
        ``pending_lead_sec`` before its cooldown ends. It is not announced afresh for the next
        question: the gateway's check of the fired snapshot takes a reply made during the last
        question unless it speaks of that question's topic (a demo's hand went up as the next
        question began, and a reply made afresh then came 2.4 s later).
        """
        out: list[Outgoing] = []
        lead = self.config.pending_lead_sec
        for kind in self.config.order:
            if TRIGGERS[kind].anticipated:
                out += self._anticipate(kind, now, lead)
            if not TRIGGERS[kind].timed:
                continue
            left = TRIGGERS[kind].fires_in(self, now)
            if left is not None:
                # A condition that still holds after its trigger fired fires again when the cooldown ends.
                left = max(left, self.cooled_in(kind, now))
            old = self.announced.get(kind)
            if old is not None and (left is None or left > lead):
                del self.announced[kind]
                out.append(msgspec.structs.replace(old, state="cancelled", t=now))
            elif old is None and lead > 0 and left is not None and 0 < left <= lead:
                self.announced[kind] = m.PendingTrigger(
                    id=f"t-{uuid.uuid4().hex[:12]}", robot_id=self.robot_id, type=kind,  # type: ignore[arg-type]
                    observation=self.observation or _empty_observation(now), quiz=self.quiz, fires_at=now + left, t=now,
                    cues=cues(kind, self, now + left))
                out.append(self.announced[kind])
        return out

    def _anticipate(self, kind: str, now: float, lead: float) -> list[Outgoing]:
        """Announce a trigger that fires the moment it holds, or cancel its announcement when no question is open."""
        quiz = self.quiz
        open_question = quiz is not None and bool(quiz.question) and self.fresh(now) is not None
        old = self.announced.get(kind)
        out: list[Outgoing] = []
        if old is not None and not open_question:
            del self.announced[kind]
            out.append(msgspec.structs.replace(old, state="cancelled", t=now))
            old = None
        if old is None and open_question and lead > 0 and self.cooled_in(kind, now) <= lead:
            self.announced[kind] = m.PendingTrigger(
                id=f"t-{uuid.uuid4().hex[:12]}", robot_id=self.robot_id, type=kind,  # type: ignore[arg-type]
                observation=self.observation or _empty_observation(now), quiz=quiz,
                fires_at=now + max(lead, self.cooled_in(kind, now)), t=now, cues=cues(kind, self, now), anticipated=True)
            out.append(self.announced[kind])
        return out

    def _prepare_speech(self, reply: m.PreparedReply, now: float) -> list[Outgoing]:
        """A reply made ahead for an announcement still pending: have its sound made ahead too.

        Checked like any response, against the announced snapshot; it is only
        synthesised, never said, until the fired trigger's response says it.
        """
        announced = self.announced.get(reply.type)
        if announced is None or announced.id != reply.pending_id:
            return []
        verdict = validate(reply.text, announced.observation, announced.quiz)
        if not verdict.ok:
            log.info("not preparing the sound of a reply made for %s: %s", reply.type, verdict.verdict)
            return []
        return [m.SpeechPrepare(text=verdict.text, about=reply.pending_id, t=now)]

    # responses --------------------------------------------------------------

    def _say(self, trigger: m.Trigger, text: str, now: float, *, fallback: str = "", continues: str = "") -> m.SayRequest:
        return m.SayRequest(id=f"say-{uuid.uuid4().hex[:12]}", text=text, priority="engagement", about=trigger.id, t=now,
                            fallback=fallback, continues=continues)

    def _respond(self, response: m.LLMResponse) -> list[Outgoing]:
        pending = self.pending.get(response.trigger_id)
        if pending is None:
            log.info("response to %s came too late or was superseded; not said", response.trigger_id)
            return []
        now = response.t
        # The gateway validated it already; checking again here means a broken
        # or impostor gateway still cannot make the robot say anything unchecked.
        verdict = validate(response.text, pending.trigger.observation, pending.trigger.quiz)
        if response.partial:
            if pending.first_say is None and verdict.ok:
                pending.first_say = self._say(pending.trigger, verdict.text, now)
                return [pending.first_say]
            return []
        del self.pending[response.trigger_id]
        if pending.first_say is not None:
            # The first sentence is being said; only the rest of a valid reply follows it.
            said = pending.first_say.text
            rest = verdict.text[len(said):].strip() if verdict.ok and verdict.text.startswith(said) else ""
            return [self._say(pending.trigger, rest, now, continues=pending.first_say.id)] if rest else []
        if verdict.ok or response.text in self.fallbacks.all_phrases():
            text = verdict.text if verdict.ok else response.text
            reason = f"gateway: {response.fallback_reason or 'unknown'}" if response.fallback_used else ""
        else:
            log.warning("refused the gateway's response to %s (%s); saying a fallback", response.trigger_id, verdict.verdict)
            text, reason = self.fallbacks.next(self.robot_id, pending.trigger.type), f"refused_{verdict.verdict}"
        return [self._say(pending.trigger, text, now, fallback=reason)]

    def _expire(self, now: float) -> list[Outgoing]:
        out: list[Outgoing] = []
        for trigger_id, pending in list(self.pending.items()):
            if now - pending.fired_at >= self.config.response_timeout_for(pending.trigger.type):
                del self.pending[trigger_id]
                if pending.first_say is not None:
                    continue  # its first sentence was said: that is the reply
                log.warning("no response to %s in %.1f s; saying a fallback", pending.trigger.type, now - pending.fired_at)
                out.append(self._say(pending.trigger, self.fallbacks.next(self.robot_id, pending.trigger.type), now,
                                     fallback="response_timeout"))
        return out


def _empty_observation(now: float) -> m.Observation:
    """What ``no_answer`` carries when the camera has sent nothing at all."""
    return m.Observation(
        face_detected=False, gaze_on_robot=0.0, head_yaw_deg=0.0, head_pitch_deg=0.0, head_moving=False,
        body_detected=False, hand_raised=False, no_movement_sec=0.0, window_start=now, window_end=now, frames=0,
    )
