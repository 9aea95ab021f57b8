"""The base every wire message derives from, and the small value types they share.

Wire messages are frozen, keyword-only ``msgspec.Struct``s with an explicit tag
(``message`` on the wire), so that renaming a class never changes the bytes, and a
decoder for one topic rejects a valid message of another type. They accept
unknown fields, so a newer sender can talk to an older receiver: new fields get
a default and go last, and a field's type never changes.
"""

from __future__ import annotations

from typing import Annotated

import msgspec
from msgspec import Meta

#: Seconds since the Unix epoch (``time.time()``).
Stamp = Annotated[float, Meta(ge=0)]
#: A duration in seconds.
Seconds = Annotated[float, Meta(ge=0)]
#: A fraction in 0..1.
Unit = Annotated[float, Meta(ge=0.0, le=1.0)]
#: An identifier: a robot id, a session id, a message id.
Ident = Annotated[str, Meta(min_length=1, max_length=64, pattern=r"^[A-Za-z0-9][A-Za-z0-9_.:-]*$")]
#: Free text of bounded size: what a child said, what the robot says.
Text = Annotated[str, Meta(max_length=2000)]


class Message(msgspec.Struct, frozen=True, kw_only=True, tag_field="message"):
    """A message on the bus. Subclasses set ``tag="area.name"``."""
