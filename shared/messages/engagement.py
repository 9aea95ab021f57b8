"""Engagement triggers (Section III-C)."""

from __future__ import annotations

from typing import Annotated, Literal

from msgspec import Meta

from ._base import ConfigTable, Ident, Message, OptionalIdent, RobotId, Stamp
from .quiz import QuizContext
from .sensing import Observation

TriggerType = Literal["hand_raised", "face_absent", "no_answer", "head_turned", "no_movement"]

#: The paper's fixed priority order, 1 highest. A hand raise always wins: it is
#: an active wish to talk, the others are passive signs of drifting off.
PRIORITY: dict[str, int] = {
    "hand_raised": 1,
    "face_absent": 2,
    "no_answer": 3,
    "head_turned": 4,
    "no_movement": 5,
}
TRIGGER_TYPES: tuple[str, ...] = tuple(sorted(PRIORITY, key=PRIORITY.__getitem__))


class Trigger(Message, frozen=True, kw_only=True, tag="engagement.trigger"):
    """An engagement event, with the observation that made it true when it fired."""

    id: Ident
    robot_id: RobotId
    type: TriggerType
    priority: Annotated[int, Meta(ge=1, le=5)]
    observation: Observation
    quiz: QuizContext | None = None
    t: Stamp
    #: The pending announcement this trigger fulfils, if one was made.
    pending_id: OptionalIdent = ""


class PendingTrigger(Message, frozen=True, kw_only=True, tag="engagement.pending"):
    """A timed trigger that will fire at ``fires_at`` if its condition holds
    (``state`` "pending"), or no longer will (``state`` "cancelled").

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


class EngagementSettings(Message, frozen=True, kw_only=True, tag="engagement.settings"):
    """The engagement configuration in use (the ``[engagement]`` table as data).

    Published when the service starts and when a session starts, so that the
    session log holds it and ``heedful replay`` can reproduce the session.
    """

    #: The config's tables, bounded (a config is small; its own limits bound what is inside).
    config: ConfigTable
    t: Stamp
