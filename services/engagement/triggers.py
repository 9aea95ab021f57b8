"""The trigger table: one entry per trigger type, saying when its condition holds.

Each entry's ``fires_in`` is the whole condition, stated once: the seconds
until the trigger fires if nothing changes, 0 or less when it holds now,
None when it is not building at all. A timed trigger (the face gone for 3 s,
no answer for 15 s, no movement for 10 s, a child finding it hard and quiet
for 8 s) counts down; the others hold or do not (0 or None). The manager
fires the highest-priority one that holds and announces a timed one ahead
from the same number, so what fires and what is announced can never disagree.
One that fires the moment it holds (``anticipated``: a hand up, a head turned)
is announced whenever it may fire soon, for the question and cues as they stand.

Priority and cooldown are per type in the config (``[engagement.priority]``,
``[engagement.cooldown_sec]``); their defaults are the contract's ranks
(:data:`heedful.shared.messages.PRIORITY`) and the entry's ``cooldown``.
Adding a trigger: its name and rank in the contract
(``shared/messages/engagement.py``), one entry here, and its section in the
voice file (``quiz/voice/default.toml``).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from heedful.shared import messages as m

if TYPE_CHECKING:
    from .config import StrugglingConfig
    from .manager import EngagementManager


@dataclass(frozen=True)
class Rule:
    """How one trigger type is evaluated."""

    #: Seconds until it fires if nothing changes (0 or less: it holds now; None: not building).
    fires_in: Callable[[EngagementManager, float], float | None]
    #: Its condition builds over a known time, so it is announced ahead and its reply made early.
    timed: bool = False
    #: It fires the moment it holds (a hand goes up, the head turns), with nothing to count down: it is
    #: announced as soon as it may fire, so its reply is made ahead for the moment as it stands and
    #: can be said at once (issue 25: made when it fired, it took 0.9-1.4 s to the first sound).
    anticipated: bool = False
    #: The child wants to talk: it fires while the robot speaks, and stops the speech.
    interrupts: bool = False
    #: The default seconds before the same type may fire again.
    cooldown: float = 15.0
    #: The cues that colour it when it fires, besides those every trigger may carry (``tired``).
    cues: Callable[[EngagementManager, float], list[m.Cue]] | None = None

    def holds(self, manager: EngagementManager, now: float) -> bool:
        """Whether the condition is true now."""
        left = self.fires_in(manager, now)
        return left is not None and left <= 0


def _hand_raised(e: EngagementManager, now: float) -> float | None:
    obs = e.fresh(now)
    return 0.0 if obs is not None and obs.hand_raised else None


def _face_absent(e: EngagementManager, now: float) -> float | None:
    if e.fresh(now) is None or e.face_missing_since is None:
        return None
    return e.config.face_absent_sec - (now - e.face_missing_since)


def _no_answer(e: EngagementManager, now: float) -> float | None:
    # Counted from when the robot last finished speaking: the question, or a reply of its own
    # since (a child just asked to look back gets the whole time to answer, not a nudge at once).
    quiz = e.quiz
    if quiz is None or quiz.state != "waiting" or quiz.spoken_at is None:
        return None
    since = max(quiz.spoken_at, e.spoke_at) if e.spoke_at is not None else quiz.spoken_at
    return e.config.no_answer_sec - (now - since)


def _head_turned(e: EngagementManager, now: float) -> float | None:
    obs = e.fresh(now)
    return 0.0 if obs is not None and face_now(obs) and gaze_now(obs) < e.config.gaze_threshold else None


def _no_movement(e: EngagementManager, now: float) -> float | None:
    # Counted from the last movement the child made, also between two observations
    # (and from an observation that saw a movement just then: 0 s still is still a start).
    obs = e.fresh(now)
    if obs is None or not obs.body_detected or e.still_since is None:
        return None
    return e.config.no_movement_sec - (now - e.still_since)


def _struggling(e: EngagementManager, now: float) -> float | None:
    # Finding it hard (wrong answers in a row, or slowing down) and showing it:
    # a frown now, or quiet for a while after the question. Only with a question
    # open and the child there: a child who left is face_absent's, and a
    # struggling that still held (and cooled down) would hold that back.
    quiz = e.quiz
    if quiz is None or quiz.state != "waiting" or quiz.spoken_at is None or not _finding_it_hard(e.config.struggling, quiz):
        return None
    obs = e.fresh(now)
    if obs is None or not face_now(obs):
        return None
    if obs.frowning >= e.config.struggling.frowning:
        return 0.0
    return e.config.struggling.quiet_sec - (now - quiz.spoken_at)


def _finding_it_hard(cfg: StrugglingConfig, quiz: m.QuizContext) -> list[m.Cue]:
    signs: list[m.Cue] = []
    if quiz.wrong_streak >= cfg.wrong_streak:
        signs.append("wrong_streak")
    if quiz.answer_time_ratio >= cfg.slow_ratio:
        signs.append("slowing")
    return signs


def _struggling_cues(e: EngagementManager, now: float) -> list[m.Cue]:
    if e.quiz is None:
        return []
    cues = _finding_it_hard(e.config.struggling, e.quiz)
    obs = e.fresh(now)
    if obs is not None and obs.frowning >= e.config.struggling.frowning:
        cues.append("frowning")
    if e.quiz.spoken_at is not None and now - e.quiz.spoken_at >= e.config.struggling.quiet_sec:
        cues.append("quiet")
    return cues


def cues(kind: str, e: EngagementManager, now: float) -> list[m.Cue]:
    """The cues seen now that colour a trigger of ``kind``: its own, and ``tired``."""
    rule = TRIGGERS[kind]
    found = rule.cues(e, now) if rule.cues else []
    obs = e.fresh(now)
    if obs is not None and (obs.yawning or obs.eyes_closed_sec >= e.config.tired_eyes_closed_sec):
        found.append("tired")
    return found


#: The trigger types, keyed by name. Their order of evaluation is the configured priority.
TRIGGERS: dict[str, Rule] = {
    "hand_raised": Rule(_hand_raised, interrupts=True, anticipated=True),
    "face_absent": Rule(_face_absent, timed=True),
    "no_answer": Rule(_no_answer, timed=True),
    "head_turned": Rule(_head_turned, anticipated=True),
    "no_movement": Rule(_no_movement, timed=True),
    # Once a minute at most: a child who is stuck needs help, not reminding of it.
    "struggling": Rule(_struggling, timed=True, cooldown=60.0, cues=_struggling_cues),
}


def face_now(obs: m.Observation) -> bool:
    """Whether the face is there now (the window's verdict from a sender without the current state)."""
    return obs.face_detected if obs.face_now is None else obs.face_now


def gaze_now(obs: m.Observation) -> float:
    """The current gaze (the window's average from a sender without the current state)."""
    return obs.gaze_on_robot if obs.gaze_now is None else obs.gaze_now
