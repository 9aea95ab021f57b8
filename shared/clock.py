"""Stamps from the wire, checked against the receiver's own clock.

A message that changes what happens (a session starts or ends, the quiz is
paused or resumed, an emergency stop is released, a child's words are heard)
carries its sender's ``t``. A replayed one (``t=0``, or last week's) or one
from a machine whose clock is far off must not take effect: it is refused
when ``t`` is more than :data:`MAX_SKEW_SEC` from the receiver's clock. An
emergency stop that stops is never refused: stopping is always safe, and a
teacher's laptop with a wrong clock must still stop the robot.
"""

from __future__ import annotations

from . import messages as m

#: How far a sender's clock may be from the receiver's (machines on NTP are within a second).
MAX_SKEW_SEC = 300.0

#: The messages whose stamp is checked.
CHECKED = (m.SessionStarted, m.SessionEnded, m.QuizPause, m.EmergencyStop, m.Transcript)


def stale(msg: m.Message, now: float, max_skew_sec: float = MAX_SKEW_SEC) -> str | None:
    """Why ``msg``'s stamp is refused at ``now`` (the receiver's clock), or ``None``."""
    if not isinstance(msg, CHECKED) or (isinstance(msg, m.EmergencyStop) and msg.engaged):
        return None
    skew = msg.t - now
    if abs(skew) <= max_skew_sec:
        return None
    return (f"at $.t: {skew:+.0f} s from this machine's clock (at most {max_skew_sec:g} s): "
            "a replayed message, or the sender's clock is wrong")
