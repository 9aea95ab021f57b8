"""Engagement thresholds, durations, priorities and cooldowns: the paper's untuned defaults."""

from __future__ import annotations

from typing import Annotated

import msgspec
from msgspec import Meta

from heedful.shared import messages as m
from heedful.shared.config import Settings

from .triggers import TRIGGERS

Positive = Annotated[float, Meta(gt=0, le=3600)]
NonNegative = Annotated[float, Meta(ge=0, le=3600)]
Rank = Annotated[int, Meta(ge=1, le=len(TRIGGERS))]

# One field per trigger type, from the trigger table, so a new type needs no edit here.
#: Seconds before the same trigger type may fire again.
Cooldowns = msgspec.defstruct(
    "Cooldowns", [(kind, NonNegative, rule.cooldown) for kind, rule in TRIGGERS.items()],
    bases=(Settings,), module=__name__, frozen=True, kw_only=True)
#: Each trigger type's rank, 1 highest: of the conditions that hold, the highest fires.
Priorities = msgspec.defstruct(
    "Priorities", [(kind, Rank, m.PRIORITY[kind]) for kind in TRIGGERS],
    bases=(Settings,), module=__name__, frozen=True, kw_only=True)


class StrugglingConfig(Settings, frozen=True, kw_only=True):
    """When ``struggling`` fires: the child finds the question hard and shows it (issue 31).

    Finding it hard: ``wrong_streak`` answers in a row not right, or the last
    answers ``slow_ratio`` times slower than the child's own median. Showing
    it: frowning in at least ``frowning`` of the window's face frames, or
    quiet ``quiet_sec`` after the question was said (before ``no_answer``).
    """

    wrong_streak: Annotated[int, Meta(ge=1, le=20)] = 2
    slow_ratio: Annotated[float, Meta(gt=1, le=20)] = 1.5
    frowning: Annotated[float, Meta(gt=0, le=1)] = 0.5
    quiet_sec: Positive = 8.0


class EngagementConfig(Settings, frozen=True, kw_only=True):
    """The ``[engagement]`` table of a host config file."""

    #: No face for this long fires ``face_absent``.
    face_absent_sec: Positive = 3.0
    #: No answer this long after the question finished being spoken fires ``no_answer``.
    no_answer_sec: Positive = 15.0
    #: ``gaze_on_robot`` below this fires ``head_turned``.
    gaze_threshold: Annotated[float, Meta(gt=0, lt=1)] = 0.3
    #: No movement for this long fires ``no_movement``.
    no_movement_sec: Positive = 10.0
    cooldown_sec: Cooldowns = Cooldowns()  # type: ignore[valid-type]
    #: An observation older than this is not acted on: a dead camera is not an absent child.
    observation_stale_sec: Positive = 2.0
    #: With no response from the gateway this long after a trigger, the robot says a fallback.
    response_timeout_sec: Positive = 5.0
    #: The same for a raised hand (issue 26): a child waits with a hand up, for a reply meant to come within a second.
    #: The gateway answers a hand within its ``deadline_for("hand_raised")`` (3 s by default: the model's reply, one made
    #: ahead, or its own fallback, whatever happens to the model), so a robot still waiting half a second after that has
    #: no gateway answering it; at ``response_timeout_sec`` it would have sat 2 s more in silence. Never longer than
    #: ``response_timeout_sec``. A host that gives its gateway longer sets this longer too.
    hand_response_timeout_sec: Positive = 3.5
    #: Speech that started longer ago than this without finishing is taken as over.
    max_speech_sec: Positive = 60.0
    #: Timed triggers are announced this long before they fire, so the reply is
    #: ready in time (0: never announced). The embedded gemma-3-270m on one thread
    #: took 2.7-3.0 s to make a reply ahead while the whole demo ran (its prompt
    #: read afresh), so 2.5 s left it late; a face gone is announced as soon as it
    #: goes (``face_absent_sec`` ahead) whatever the lead above that.
    pending_lead_sec: NonNegative = 4.0
    #: How often the conditions are evaluated.
    tick_sec: Annotated[float, Meta(gt=0, le=1)] = 0.1
    #: Each type's rank (distinct, 1 highest).
    priority: Priorities = Priorities()  # type: ignore[valid-type]
    struggling: StrugglingConfig = StrugglingConfig()
    #: Eyes closed this long, or a yawn in the window, adds the ``tired`` cue to a trigger.
    tired_eyes_closed_sec: Positive = 1.0
    #: Trigger types that never fire (``["struggling"]``).
    off: Annotated[list[m.TriggerType], Meta(max_length=len(TRIGGERS))] = []

    def response_timeout_for(self, kind: str) -> float:
        """How long the robot waits for the gateway's response to a trigger of type ``kind`` before its own fallback."""
        if kind == "hand_raised":
            return min(self.hand_response_timeout_sec, self.response_timeout_sec)
        return self.response_timeout_sec

    def __post_init__(self) -> None:
        ranks = msgspec.structs.asdict(self.priority)
        shared = sorted(k for k, r in ranks.items() if list(ranks.values()).count(r) > 1)
        if shared:
            raise ValueError(f"priority: {', '.join(shared)} share a rank; each type needs its own")

    @property
    def order(self) -> tuple[str, ...]:
        """The trigger types that may fire, highest priority first."""
        ranks = msgspec.structs.asdict(self.priority)
        return tuple(sorted((k for k in TRIGGERS if k not in self.off), key=ranks.__getitem__))
