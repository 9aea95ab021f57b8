"""Safeguarding (issue 27): a child said something a grown-up must hear about.

When a child speaks of distress, harm or abuse, the quiz pauses, the robot says
a caring line that points to a trusted grown-up, and the quiz raises a
:class:`SafeguardingAlert`. The alert stays (the quiz says it again every few
seconds, for a teacher's page that joins late) until a teacher clears it from
the classroom page with :class:`AlertClear`; then the quiz says it once more
with ``active`` false.

The alert names the concern, never the child's words: those are in the session
record only (the quiz's ``AnswerHeard``), which delete and purge remove.
"""

from __future__ import annotations

from typing import Literal

from ._base import Ident, Message, Name, OptionalIdent, SessionId, Stamp, Unit

#: What the child spoke of: wanting to hurt themselves or die, being hurt or afraid, abuse.
Concern = Literal["distress", "harm", "abuse"]


class SafeguardingAlert(Message, frozen=True, kw_only=True, tag="safeguarding.alert"):
    """An alert for the teacher: raised, said again while it stands, and said once more when cleared."""

    id: Ident
    session_id: SessionId
    #: The quiz question on at the time ("" before the first).
    question_id: OptionalIdent = ""
    concern: Concern
    #: How it was recognised: a pattern of the maintained list, or by meaning (the embedding model).
    recognised_by: Literal["pattern", "meaning"]
    #: The meaning match's similarity (1.0 for a pattern).
    score: Unit = 1.0
    #: True until a teacher clears it.
    active: bool = True
    raised_at: Stamp
    cleared_at: Stamp | None = None
    #: Who cleared it, as the classroom page names them ("teacher").
    cleared_by: Name = ""
    t: Stamp


class AlertClear(Message, frozen=True, kw_only=True, tag="safeguarding.clear"):
    """A teacher has seen to the child: clear one alert (``alert_id``), or every alert of the robot ("")."""

    alert_id: OptionalIdent = ""
    cleared_by: Name = "teacher"
    t: Stamp
