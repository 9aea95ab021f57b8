"""A tutoring session's start and end, and the health of the services in it."""

from __future__ import annotations

from typing import Annotated, Literal

from msgspec import Meta

from ._base import ConfigTable, Detail, Message, Name, RobotId, SessionId, Stamp


class SessionStarted(Message, frozen=True, kw_only=True, tag="session.started"):
    """A tutoring session began. The id is random, never derived from a name."""

    session_id: SessionId
    bank: Name
    t: Stamp
    #: Where the session ran ("Linux aarch64"), for the latency table per platform.
    platform: Name = ""


class SessionEnded(Message, frozen=True, kw_only=True, tag="session.ended"):
    """A tutoring session ended."""

    session_id: SessionId
    reason: Literal["finished", "stopped", "error"]
    t: Stamp


class ServiceError(Message, frozen=True, kw_only=True, tag="service.error"):
    """Something went wrong in a service; between processes an error is a message."""

    service: Name
    kind: Name
    key: Annotated[str, Meta(max_length=512)] = ""
    detail: Detail
    t: Stamp


class ServiceInfo(Message, frozen=True, kw_only=True, tag="service.info"):
    """What a service's info queryable answers."""

    service: Name
    robot_id: RobotId
    version: Name
    pid: Annotated[int, Meta(ge=0, le=2**32)]
    started_at: Stamp
    #: The service's settings (a config's tables are small; nesting is the config's own).
    config: ConfigTable = {}
    counters: Annotated[dict[Name, Annotated[int, Meta(ge=-(2**62), le=2**62)]], Meta(max_length=1000)] = {}
    t: Stamp
