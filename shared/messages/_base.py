"""The base every wire message derives from, and the small value types they share.

Wire messages are frozen, keyword-only ``msgspec.Struct``s with an explicit tag
(``message`` on the wire), so that renaming a class never changes the bytes, and a
decoder for one topic rejects a valid message of another type. They accept
unknown fields, so a newer sender can talk to an older receiver: new fields get
a default and go last, and a field's type never changes.

The value types below are the contract the services rely on: every number is
finite and bounded (msgspec's ``ge`` alone lets ``inf`` through, so every float
has both ends; ``nan`` fails any bound), every string and list has a maximum
length, and no dict is unbounded. A message that decodes is one every consumer
can handle.
"""

from __future__ import annotations

from typing import Annotated

import msgspec
from msgspec import Meta

#: Seconds since the Unix epoch (``time.time()``); the upper end (year 5138) keeps ``inf`` out.
Stamp = Annotated[float, Meta(ge=0, le=1e11)]
#: A duration in seconds (at most a year).
Seconds = Annotated[float, Meta(ge=0, le=31_536_000)]
#: A fraction in 0..1.
Unit = Annotated[float, Meta(ge=0.0, le=1.0)]
#: A count of things (frames, answers, steps).
Count = Annotated[int, Meta(ge=0, le=1_000_000_000)]

# Each pattern ends in ``(?!\n)$``: Python's ``$`` also matches before a final
# newline, so "s-abcd\n" passed and became a folder name; the lookahead keeps the
# pattern valid in JSON Schema (ECMAScript) as well, unlike ``\Z``.
#: The robot id pattern: a single key chunk, no wildcard or separator characters.
ROBOT_ID_PATTERN = r"^[a-z0-9][a-z0-9_-]{0,62}(?!\n)$"
#: The session id pattern; the session store accepts exactly these as folder names.
SESSION_ID_PATTERN = r"^s-[0-9a-f]{4,32}(?!\n)$"
#: Any other identifier: a message id, a question id.
IDENT_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.:-]*(?!\n)$"

#: An identifier: a message id, a question id, a say id.
Ident = Annotated[str, Meta(min_length=1, max_length=64, pattern=IDENT_PATTERN)]
#: A robot id (the same check as ``topics.check_robot_id``).
RobotId = Annotated[str, Meta(min_length=1, max_length=63, pattern=ROBOT_ID_PATTERN)]
#: A session id (the same check as the session store's).
SessionId = Annotated[str, Meta(min_length=3, max_length=34, pattern=SESSION_ID_PATTERN)]
#: An identifier that may be empty ("none", "all").
OptionalIdent = Annotated[str, Meta(max_length=64)]
#: A short label: a topic, an engine, a service name, a reason.
Name = Annotated[str, Meta(max_length=128)]
#: A line of detail: an error's text, a reason.
Detail = Annotated[str, Meta(max_length=1000)]
#: Free text of bounded size: what a child said, what the robot says.
Text = Annotated[str, Meta(max_length=2000)]

#: One value of a config on the wire: a flag, a bounded number, a short string, nothing.
ConfigScalar = bool | Annotated[int, Meta(ge=-(2**53), le=2**53)] | Annotated[float, Meta(ge=-1e15, le=1e15)] | Text | None
#: A config value: a scalar or a short list of scalars.
ConfigValue = ConfigScalar | Annotated[list[ConfigScalar], Meta(max_length=200)]
#: A config's tables as data (``engagement.cooldown_sec.hand_raised``): at most three
#: levels of tables, each of at most 200 entries. Deeper is refused at decode, with its path,
#: so no payload can nest deep enough to exhaust a receiver's stack.
ConfigTable = Annotated[dict[Name, ConfigValue | Annotated[dict[Name, ConfigValue | Annotated[
    dict[Name, ConfigValue], Meta(max_length=200)]], Meta(max_length=200)]], Meta(max_length=200)]


class Message(msgspec.Struct, frozen=True, kw_only=True, tag_field="message"):
    """A message on the bus. Subclasses set ``tag="area.name"``."""
