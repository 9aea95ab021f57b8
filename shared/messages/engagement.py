"""Engagement triggers (Section III-C)."""

from __future__ import annotations

from typing import Annotated, Literal

from msgspec import Meta

from ._base import ConfigTable, Ident, Message, OptionalIdent, RobotId, Stamp
from .quiz import QuizContext
from .sensing import Observation

TriggerType = Literal["hand_raised", "face_absent", "no_answer", "head_turned", "no_movement", "struggling"]

#: The default priority order, 1 highest: the paper's five, with ``struggling``
#: (issue 31) after the hand. A hand raise always wins: it is an active wish to
#: talk; a child stuck on the question comes next, before the passive signs of
#: drifting off. The engagement config may reorder them (``[engagement.priority]``).
PRIORITY: dict[str, int] = {
    "hand_raised": 1,
    "struggling": 2,
    "face_absent": 3,
    "no_answer": 4,
    "head_turned": 5,
    "no_movement": 6,
}
#: What besides its type made a trigger fire, or colours it, so its reply can fit:
#: for ``struggling``, which signs of difficulty and which signs it shows; ``tired``
#: (eyes closing, a yawn) with any trigger, for ``no_movement`` above all.
Cue = Literal["wrong_streak", "slowing", "frowning", "quiet", "tired"]
TRIGGER_TYPES: tuple[str, ...] = tuple(sorted(PRIORITY, key=PRIORITY.__getitem__))


class Trigger(Message, frozen=True, kw_only=True, tag="engagement.trigger"):
    """An engagement event, with the observation that made it true when it fired."""

    id: Ident
    robot_id: RobotId
    type: TriggerType
    #: Its rank in the order in use, 1 highest.
    priority: Annotated[int, Meta(ge=1, le=len(PRIORITY))]
    observation: Observation
    quiz: QuizContext | None = None
    t: Stamp
    #: The pending announcement this trigger fulfils, if one was made.
    pending_id: OptionalIdent = ""
    #: The cues seen when it fired (the prompt's situation line names them in plain words).
    cues: Annotated[list[Cue], Meta(max_length=8)] = []


class PendingTrigger(Message, frozen=True, kw_only=True, tag="engagement.pending"):
    """A timed trigger that will fire at ``fires_at`` if its condition holds
    (``state`` "pending"), or no longer will (``state`` "cancelled"); or an
    ``anticipated`` one (a hand up, a head turned) that may fire any moment
    from ``fires_at`` on.

    The gateway prepares the reply ahead, so the robot can speak the moment
    the trigger fires; the fired trigger's own snapshot still decides whether
    the prepared reply fits.
    """

    id: Ident
    robot_id: Ident
    type: TriggerType
    state: Literal["pending", "cancelled"] = "pending"
    observation: Observation
    quiz: QuizContext | None = None
    fires_at: Stamp
    t: Stamp
    #: The cues seen when it was announced.
    cues: Annotated[list[Cue], Meta(max_length=8)] = []
    #: Announced because it may fire, not counted down: its snapshot is the moment before it holds.
    anticipated: bool = False


class EngagementSettings(Message, frozen=True, kw_only=True, tag="engagement.settings"):
    """The engagement configuration in use (the ``[engagement]`` table as data).

    Published when the service starts and when a session starts, so that the
    session log holds it and ``heedful replay`` can reproduce the session.
    """

    #: The config's tables, bounded (a config is small; its own limits bound what is inside).
    config: ConfigTable
    t: Stamp
