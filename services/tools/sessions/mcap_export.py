"""A recorded session as one MCAP file, the format Foxglove and ROS 2 bags open.

Every record of the session's log becomes one MCAP message, in log order:

- one channel per key, named like the key with a leading ``/``
  (``/heedful/marty-1/sensing/observation``);
- one schema per message type: the JSON schema generated from the msgspec
  contract (encoding ``jsonschema``, messages ``json``), or with ``ros2=True``
  the ROS 2 definition for the types ``heedful_msgs`` defines (encoding
  ``ros2msg``, messages ``cdr``), so ROS 2 tools read those too;
- log time: when the logger received the record; publish time: the time the
  message itself carries (``t``, or an observation's ``window_end``).

A key heedful does not know (a record from a newer version, say) is kept on a
schemaless JSON channel rather than dropped. The session's meta data is an
MCAP metadata record named ``heedful.session``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import msgspec

from heedful.shared import __version__, ros2, schemas, topics
from heedful.shared.sessions import SessionStore, private_write

log = logging.getLogger(__name__)

NS = 1_000_000_000


@dataclass
class Exported:
    """What an export wrote."""

    records: int = 0
    channels: dict[str, int] = field(default_factory=dict)
    schemas: dict[str, int] = field(default_factory=dict)


def _ns(seconds: Any, fallback: int) -> int:
    return int(round(float(seconds) * NS)) if isinstance(seconds, (int, float)) and seconds >= 0 else fallback


class _Channels:
    """Registers each schema and channel once, on first use."""

    def __init__(self, writer: Any, done: Exported) -> None:
        self._writer = writer
        self._done = done
        self._sequence: dict[int, int] = {}

    def schema(self, name: str, encoding: str, data: bytes) -> int:
        if name not in self._done.schemas:
            self._done.schemas[name] = self._writer.register_schema(name=name, encoding=encoding, data=data)
        return self._done.schemas[name]

    def channel(self, topic: str, encoding: str, schema_id: int) -> int:
        name = f"{topic} {encoding}"
        if name not in self._done.channels:
            self._done.channels[name] = self._writer.register_channel(topic=topic, message_encoding=encoding, schema_id=schema_id)
        return self._done.channels[name]

    def write(self, channel_id: int, log_time: int, publish_time: int, data: bytes) -> None:
        sequence = self._sequence.get(channel_id, 0) + 1
        self._sequence[channel_id] = sequence
        self._writer.add_message(channel_id=channel_id, log_time=log_time, publish_time=publish_time, data=data, sequence=sequence)
        self._done.records += 1


def export_mcap(store: SessionStore, session_id: str, path: Path, *, ros2_types: bool = False) -> Exported:
    """Write ``session_id``'s records to ``path``; ``FileNotFoundError`` if it has no log."""
    from mcap.writer import Writer

    folder = store.folder(session_id)
    if not (folder / "log.jsonl").exists():
        raise FileNotFoundError(session_id)
    done = Exported()
    encoder = msgspec.json.Encoder()
    with private_write(path) as stream:  # the child's words: the owner's only
        writer = Writer(stream)
        writer.start(profile="ros2" if ros2_types else "", library=f"heedful/{__version__}")
        channels = _Channels(writer, done)
        for record in store.records(session_id):
            key, msg = record["key"], record["msg"]
            log_time = _ns(record.get("at"), 0)
            publish_time = _ns(msg.get("t", msg.get("window_end")), log_time)
            topic = schemas.channel_topic(key)
            decoder = topics.decoder_for_key(key)
            if decoder is None:
                channels.write(channels.channel(topic, "json", 0), log_time, publish_time, encoder.encode(msg))
                continue
            ros2_name = ros2.type_for(decoder.type) if ros2_types else None
            if ros2_name is not None:
                try:
                    data = ros2.serialize(msgspec.convert(msg, decoder.type))
                except (msgspec.ValidationError, ValueError) as exc:
                    log.warning("record on %s kept as JSON: %s", key, exc)
                else:
                    schema_id = channels.schema(ros2_name, "ros2msg", ros2.definition(ros2_name).encode())
                    channels.write(channels.channel(topic, "cdr", schema_id), log_time, publish_time, data)
                    continue
            schema = schemas.json_schema(decoder.type)
            schema_id = channels.schema(schemas.schema_name(decoder.type), "jsonschema", encoder.encode(schema))
            channels.write(channels.channel(topic, "json", schema_id), log_time, publish_time, encoder.encode(msg))
        meta = store.meta(session_id)
        writer.add_metadata("heedful.session", {k: str(v) for k, v in {"session_id": session_id, **meta}.items()})
        writer.finish()
    log.info("session %s: %d records on %d channels to %s", session_id, done.records, len(done.channels), path)
    return done
