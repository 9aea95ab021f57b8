"""The safeguarding alerts of one session (issue 27): raised by the quiz, cleared only by a teacher.

An alert stands until a teacher clears it (:class:`~heedful.shared.messages.AlertClear`
from the classroom page): while it stands the quiz says it again every few
seconds, so a teacher's page that joins late still shows it; cleared, it is
said once more with ``active`` false. No I/O: messages and the time in,
messages out.
"""

from __future__ import annotations

import logging
import uuid
from dataclasses import dataclass, field

import msgspec

from heedful.shared import messages as m

from .safeguard import Concern

log = logging.getLogger(__name__)

#: While an alert stands it is said again this often.
REPEAT_SEC = 2.0


@dataclass
class Alerts:
    """The standing alerts, by id."""

    session_id: str
    standing: dict[str, m.SafeguardingAlert] = field(default_factory=dict)
    last_said: float = 0.0

    def raise_alert(self, concern: Concern, question_id: str, now: float) -> m.SafeguardingAlert:
        """A new alert for what the child said."""
        alert = m.SafeguardingAlert(
            id=f"alert-{uuid.uuid4().hex[:12]}", session_id=self.session_id, question_id=question_id,
            concern=concern.category, recognised_by=concern.recognised_by,  # type: ignore[arg-type]
            score=max(0.0, min(1.0, concern.score)), raised_at=now, t=now,
        )
        self.standing[alert.id] = alert
        self.last_said = now
        log.warning("safeguarding alert %s raised (%s); it stands until a teacher clears it", alert.id, alert.concern)
        return alert

    def clear(self, request: m.AlertClear, now: float) -> list[m.SafeguardingAlert]:
        """Clear one alert, or all (an empty id): each is said once more, no longer active."""
        ids = [request.alert_id] if request.alert_id else list(self.standing)
        cleared = []
        for alert_id in ids:
            alert = self.standing.pop(alert_id, None)
            if alert is not None:
                cleared.append(msgspec.structs.replace(alert, active=False, cleared_at=now, cleared_by=request.cleared_by, t=now))
                log.info("safeguarding alert %s cleared by %s", alert_id, request.cleared_by or "a teacher")
        return cleared

    def again(self, now: float) -> list[m.SafeguardingAlert]:
        """The standing alerts, when it is time to say them again."""
        if not self.standing or now - self.last_said < REPEAT_SEC:
            return []
        self.last_said = now
        return [msgspec.structs.replace(a, t=now) for a in self.standing.values()]
