"""A raised hand nobody answers (issue 26): the robot's own fallback comes soon after the gateway's deadline for a
hand would have brought one, not at the 5 s every other trigger waits. The gateway answers a hand within 3 s by
default whatever its model does (its reply, one made ahead, or its own fallback), so a robot still waiting after
that has no gateway; a child with a hand up sat 2 s more in silence. On a scripted clock."""

from __future__ import annotations

from heedful.services.engagement.config import EngagementConfig
from heedful.services.engagement.manager import EngagementManager
from heedful.services.gateway.config import GatewayConfig
from heedful.shared import messages as m

from .test_engagement import feed

CFG = EngagementConfig()


def _fired(manager: EngagementManager, **fields: object) -> m.Trigger:
    out = feed(manager, 0, 1, **fields)
    return next(msg for msg in out if isinstance(msg, m.Trigger))


def _says(manager: EngagementManager, t: float) -> list[m.SayRequest]:
    return [s for s in manager.tick(t) if isinstance(s, m.SayRequest)]


def test_a_hand_nobody_answers_hears_the_robots_fallback_soon_after_the_gateways_deadline() -> None:
    manager = EngagementManager(CFG, "marty-1")
    fired = _fired(manager, hand_raised=True)
    assert fired.type == "hand_raised"
    deadline = GatewayConfig().deadline_for("hand_raised")
    assert not _says(manager, fired.t + deadline), "the robot spoke before the gateway's own deadline for a hand"
    says = _says(manager, fired.t + deadline + 0.6)
    assert [s.fallback for s in says] == ["response_timeout"]  # on 4877747: nothing until 5 s


def test_other_triggers_still_wait_the_whole_response_timeout() -> None:
    manager = EngagementManager(CFG, "marty-1")
    fired = _fired(manager, gaze_on_robot=0.1)
    assert fired.type == "head_turned"
    assert not _says(manager, fired.t + CFG.hand_response_timeout_sec + 0.2)
    assert [s.fallback for s in _says(manager, fired.t + CFG.response_timeout_sec + 0.1)] == ["response_timeout"]


def test_a_hand_never_waits_longer_than_the_response_timeout() -> None:
    short = EngagementConfig(response_timeout_sec=2.0)
    assert short.response_timeout_for("hand_raised") == 2.0 and short.response_timeout_for("no_answer") == 2.0
