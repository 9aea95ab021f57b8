"""The trigger table (issue 25): each condition stated once, so what fires and
what is announced agree; priority, cooldown and switching off from the config."""

from __future__ import annotations

import typing

import msgspec
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from heedful.services.engagement.config import EngagementConfig
from heedful.services.engagement.manager import EngagementManager
from heedful.services.engagement.triggers import TRIGGERS
from heedful.shared import messages as m
from heedful.shared.config import convert
from heedful.shared.errors import ConfigError
from heedful.shared.voice import builtin

from .samples import context, observation


def test_the_table_the_contract_and_the_config_name_the_same_types() -> None:
    assert set(TRIGGERS) == set(typing.get_args(m.TriggerType)) == set(m.PRIORITY)
    cfg = EngagementConfig()
    assert set(msgspec.structs.asdict(cfg.cooldown_sec)) == set(TRIGGERS)
    assert msgspec.structs.asdict(cfg.priority) == m.PRIORITY
    assert cfg.order == m.TRIGGER_TYPES
    voice = builtin()
    for kind in TRIGGERS:
        assert voice.of(kind).fallbacks, f"the voice file has no fallbacks for {kind}"


def test_a_stillness_seen_just_after_a_movement_is_announced_as_it_fires() -> None:
    # The old manager fired no_movement from 0 s of stillness but announced it only from
    # more than 0 s: with the trigger 2 s away (inside the 2.5 s lead) it fired unannounced.
    manager = EngagementManager(EngagementConfig(no_movement_sec=2.0), "marty-1")
    out = manager.handle(observation(no_movement_sec=0.0), 0.0)
    announced = [msg for msg in out if isinstance(msg, m.PendingTrigger)]
    assert [(a.type, a.fires_at) for a in announced] == [("no_movement", 2.0)]
    t = 0.0
    while t < 2.5:
        t = round(t + 0.1, 6)
        out += manager.tick(t)
    fired = [msg for msg in out if isinstance(msg, m.Trigger)]
    assert [(f.type, f.t) for f in fired] == [("no_movement", pytest.approx(2.0))]
    assert fired[0].pending_id == announced[0].id


states = st.fixed_dictionaries({
    "face_detected": st.booleans(),
    "face_now": st.sampled_from([None, True, False]),
    "face_absent_sec": st.sampled_from([0.0, 1.0, 4.0]),
    "gaze_on_robot": st.sampled_from([0.1, 0.9]),
    "body_detected": st.booleans(),
    "hand_raised": st.booleans(),
    "no_movement_sec": st.sampled_from([0.0, 3.0, 9.5, 12.0]),
})


@settings(max_examples=200, deadline=None)
@given(states, st.sampled_from([None, 0.0, 10.0]), st.floats(0, 4))
def test_a_timed_trigger_is_announced_exactly_when_its_condition_is_about_to_hold(
        fields: dict, spoken_at: float | None, later: float) -> None:
    manager = EngagementManager(EngagementConfig(), "marty-1")
    if spoken_at is not None:
        manager.handle(context(state="waiting", spoken_at=spoken_at), 0.0)
    manager.handle(observation(**fields), 0.0)
    now = 1.0 + later
    active = manager.active(now)
    for kind in manager.config.order:
        left = TRIGGERS[kind].fires_in(manager, now)
        assert (kind in active) == (left is not None and left <= 0)
    out = manager.tick(now)
    for msg in out:
        if isinstance(msg, m.PendingTrigger) and msg.state == "pending":
            assert TRIGGERS[msg.type].timed and 0 < msg.fires_at - now <= manager.config.pending_lead_sec


def test_priority_is_configurable_and_reaches_the_wire() -> None:
    cfg = convert({"priority": {"head_turned": 1, "hand_raised": 5}}, EngagementConfig, "engagement")
    assert cfg.order[0] == "head_turned"
    manager = EngagementManager(cfg, "marty-1")
    out = manager.handle(observation(hand_raised=True, gaze_on_robot=0.1), 0.0)
    fired = [msg for msg in out if isinstance(msg, m.Trigger)]
    assert [(f.type, f.priority) for f in fired] == [("head_turned", 1)]


def test_a_type_switched_off_never_fires_and_never_blocks_a_lower_one() -> None:
    cfg = convert({"off": ["hand_raised"]}, EngagementConfig, "engagement")
    manager = EngagementManager(cfg, "marty-1")
    out = manager.handle(observation(hand_raised=True, gaze_on_robot=0.1), 0.0)
    assert [msg.type for msg in out if isinstance(msg, m.Trigger)] == ["head_turned"]


@pytest.mark.parametrize(("table", "field"), [
    ({"priority": {"face_absent": 1}}, "engagement"),
    ({"priority": {"no_movement": 9}}, "engagement.priority.no_movement"),
    ({"off": ["sleepy"]}, "engagement.off[0]"),
])
def test_bad_priority_or_switch_names_the_field(table: dict, field: str) -> None:
    with pytest.raises(ConfigError) as info:
        convert(table, EngagementConfig, "engagement")
    assert info.value.field == field
