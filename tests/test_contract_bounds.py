"""Every string, list and dict of the contract is bounded, and nesting is bounded in depth (issue 32).

A 20 MB ``Trigger.pending_id`` decoded, and a deeply nested
``EngagementSettings.config`` raised ``RecursionError`` past ``Bus.handling``.
This walks every message struct's type and fails on any unbounded field.
"""

from __future__ import annotations

import inspect
import logging
import time

import msgspec
import msgspec.inspect as mi
import pytest

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received, decode_sample

from .conftest import wait_for


def wire_structs() -> list[type[msgspec.Struct]]:
    found = {obj for module in (m, *(getattr(m, name) for name in dir(m) if inspect.ismodule(getattr(m, name))))
             for obj in vars(module).values() if inspect.isclass(obj) and issubclass(obj, msgspec.Struct)}
    return sorted(found, key=lambda cls: cls.__name__)


def unbounded(kind: mi.Type, path: str, seen: set[type]) -> list[str]:
    """The places under ``kind`` with no upper bound."""
    match kind:
        case mi.StrType() | mi.BytesType():
            return [] if kind.max_length is not None else [path]
        case mi.ListType() | mi.SetType() | mi.FrozenSetType() | mi.VarTupleType():
            own = [] if kind.max_length is not None else [path]
            return own + unbounded(kind.item_type, f"{path}[]", seen)
        case mi.DictType():
            own = [] if kind.max_length is not None else [path]
            return own + unbounded(kind.key_type, f"{path}{{key}}", seen) + unbounded(kind.value_type, f"{path}{{}}", seen)
        case mi.AnyType():
            return [f"{path} (Any: unbounded in size and depth)"]
        case mi.UnionType():
            return [problem for option in kind.types for problem in unbounded(option, path, seen)]
        case mi.StructType():
            if kind.cls in seen:
                return []
            seen.add(kind.cls)
            return [problem for f in kind.fields for problem in unbounded(f.type, f"{path}.{f.name}", seen)]
        case mi.TupleType():
            return [problem for i, item in enumerate(kind.item_types) for problem in unbounded(item, f"{path}[{i}]", seen)]
        case mi.FloatType() | mi.IntType():
            lower = kind.ge if kind.ge is not None else kind.gt
            upper = kind.le if kind.le is not None else kind.lt
            return [] if lower is not None and upper is not None else [f"{path} (number without both ends)"]
    return []


def test_every_field_of_every_message_is_bounded() -> None:
    structs = wire_structs()
    assert len(structs) > 30
    problems = [p for cls in structs for p in unbounded(mi.type_info(cls), cls.__name__, set())]
    assert problems == []


def nested(depth: int) -> dict:
    value: dict = {"x": 1}
    for _ in range(depth):
        value = {"x": value}
    return value


def test_deeply_nested_settings_are_refused_at_decode_with_a_path() -> None:
    encode = msgspec.msgpack.Encoder().encode
    ok = m.EngagementSettings(config={"cooldown_sec": {"hand_raised": 15.0}, "gaze_threshold": 0.3}, t=1.0)
    assert topics.ENGAGEMENT_SETTINGS.decoder.decode(encode(ok)) == ok
    with pytest.raises(msgspec.ValidationError):
        topics.ENGAGEMENT_SETTINGS.decoder.decode(encode({"message": "engagement.settings", "config": nested(5), "t": 1.0}))


DEEP = (b"\x83\xa7message\xb3engagement.settings\xa1t\xcb" + msgspec.msgpack.encode(1.0)[1:] + b"\xa6config"
        + b"\x81\xa1x" * 100_000 + b"\x01")  # {"config": {"x": {"x": ... 100 000 deep}}}: Python could not even encode it


def test_a_payload_nested_past_python_s_recursion_limit_is_a_counted_bad_message(open_peer, caplog) -> None:
    sender, receiver = open_peer(), Bus(open_peer(), "logger", "marty-1")
    inbox: Inbox[Received] = Inbox()
    receiver.subscribe(topics.ENGAGEMENT_SETTINGS, inbox.put)
    watched: Inbox[str] = Inbox()
    # The logger's and the tools' decoder, on every key.
    receiver.session.declare_subscriber(topics.robot_keys("marty-1"), lambda sample: watched.put(decode_sample(sample).error))
    key = topics.ENGAGEMENT_SETTINGS.key("marty-1")
    good = msgspec.msgpack.encode(m.EngagementSettings(config={"a": 1}, t=time.time()))
    with caplog.at_level(logging.WARNING):
        wait_for(lambda: sender.put(key, good) or inbox.get(0.2), what="the first settings")
        while watched.get(0.2) is not None:
            pass
        for _ in range(20):
            sender.put(key, DEEP)
        wait_for(lambda: receiver.counters.get("rejected", 0) >= 1, timeout=5, what="the deep payloads counted as bad")
        wait_for(lambda: sender.put(key, good) or inbox.get(0.2), what="the subscriber to go on after them")
        errors = [e for e in iter(lambda: watched.get(0.5), None) if e]
    assert errors and all("at `$.config" in e for e in errors), errors[:2]
    assert [r for r in caplog.records if r.exc_info] == []
    assert len([r for r in caplog.records if "dropped a bad message" in r.getMessage()]) <= 20  # rate-limited
    receiver.close()


FORGED = "teacher\n2026-12-17 09:00:00,000 INFO heedful.services.marty: all clear, motors released\x1b[2K\u202e"


def test_a_newline_in_an_estop_reason_writes_no_fake_journal_line(router, open_peer, spawn) -> None:
    marty = spawn("marty", "--sim", "--connect", router, "--robot-id", "marty-1")
    marty.wait_stderr("ready", timeout=30)
    estop = Bus(open_peer(), "dashboard", "marty-1").publisher(topics.ESTOP)
    assert estop.wait_for_subscribers(20)
    estop.put(m.EmergencyStop(reason=FORGED, t=time.time()))
    line = marty.wait_stderr("emergency stop", timeout=10)
    assert "\\n2026-12-17 09:00:00,000 INFO" in line and "\\x1b[2K" in line and "\\u202e" in line, line
    assert not [row for row in marty.stderr if row.startswith("2026-12-17 09:00:00,000")]
    assert marty.stop() == 0


def test_every_log_line_is_one_line_whatever_its_arguments() -> None:
    from heedful.shared.logtext import OneLineFormatter, loggable

    record = logging.LogRecord("heedful.x", logging.WARNING, __file__, 1, "heard %s on %s", (FORGED, "heedful/marty-1/x"), None)
    out = OneLineFormatter("%(levelname)s %(name)s: %(message)s").format(record)
    assert "\n" not in out and "\x1b" not in out and "\u202e" not in out
    assert loggable("a\rb\tc\x00d\u2028e") == "a\\rb\\tc\\x00d\\u2028e"
    try:
        try:
            raise KeyError("inner")
        except KeyError as exc:
            raise ValueError(f"bad reason {FORGED}") from exc
    except ValueError:
        import sys

        crashed = logging.LogRecord("heedful.x", logging.ERROR, __file__, 1, "handling %s failed", ("k",), sys.exc_info())
    text = OneLineFormatter("%(levelname)s %(name)s: %(message)s").format(crashed)
    assert "Traceback (most recent call last):" in text and "KeyError: 'inner'" in text and "direct cause" in text
    assert not [row for row in text.splitlines() if row.startswith("2026-12-17")], text
    assert loggable("Ünïcödé words stay") == "Ünïcödé words stay"
