"""A tutoring session's start and end, and the health of the services in it."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from msgspec import Meta

from ._base import Ident, Message, Stamp


class SessionStarted(Message, frozen=True, kw_only=True, tag="session.started"):
    """A tutoring session began. The id is random, never derived from a name."""

    session_id: Ident
    bank: str
    t: Stamp
    #: Where the session ran ("Linux aarch64"), for the latency table per platform.
    platform: str = ""


class SessionEnded(Message, frozen=True, kw_only=True, tag="session.ended"):
    """A tutoring session ended."""

    session_id: Ident
    reason: Literal["finished", "stopped", "error"]
    t: Stamp


class ServiceError(Message, frozen=True, kw_only=True, tag="service.error"):
    """Something went wrong in a service; between processes an error is a message."""

    service: str
    kind: str
    key: str = ""
    detail: str
    t: Stamp


class ServiceInfo(Message, frozen=True, kw_only=True, tag="service.info"):
    """What a service's info queryable answers."""

    service: str
    robot_id: Ident
    version: str
    pid: Annotated[int, Meta(ge=0)]
    started_at: Stamp
    config: dict[str, Any] = {}
    counters: dict[str, int] = {}
    t: Stamp
