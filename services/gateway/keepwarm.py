"""Keeping one trigger type's prompt in the embedded model server's cache (issue 15).

llama.cpp reuses the beginning a prompt shares with the last one it read;
after a reply of another type (or a child's question) that is only the first
line. Having the server read the kept type's prompt again while idle means its
next trigger starts at once: a raised hand is answered without first reading
the whole few-shot prompt (1.3-2 s on one thread).
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Callable

from heedful.shared import messages as m
from heedful.shared.errors import LLMError

from .responder import Responder
from .slots import Shed
from .warmup import attentive

log = logging.getLogger(__name__)


class PromptCacheKeeper:
    """After other work, has the model server read the ``kind`` prompt again, once the gateway is idle.

    A keep-warm request is the lowest kind of work at the model (``slots.KINDS``):
    it never waits for a slot, and anything arriving meanwhile waits at most
    for this one short request.
    """

    def __init__(self, responder: Responder, kind: str, *, idle: Callable[[], bool], count: Callable[[str], None]) -> None:
        self.responder = responder
        #: The trigger type whose prompt is kept ("" keeps none).
        self.kind = kind
        self._idle = idle
        self._count = count
        self._warming: asyncio.Task[None] | None = None
        #: The last work of another prompt: (robot, its trigger or None); warm again once idle.
        self._after: tuple[str, m.Trigger | None] | None = None

    def served_other(self, robot_id: str, like: m.Trigger | None = None) -> None:
        """The server read another prompt than the kept one: warm it again now if idle, else when idle."""
        if not self.kind:
            return
        self._after = (robot_id, like)
        self.when_idle()

    def when_idle(self) -> None:
        """Called whenever a piece of work ends: warm the kept prompt if something else was read since."""
        if self._after is None or not self._idle() or (self._warming is not None and not self._warming.done()):
            return
        robot_id, like = self._after
        self._after = None
        now = time.time()
        trigger = m.Trigger(id="t-keep-warm", robot_id=robot_id, type=self.kind, priority=m.PRIORITY[self.kind],  # type: ignore[arg-type]
                            observation=like.observation if like is not None else attentive(now),
                            quiz=like.quiz if like is not None else None, t=now)
        self._warming = asyncio.get_running_loop().create_task(self._warm(trigger))

    async def _warm(self, trigger: m.Trigger) -> None:
        made = self.responder.prompt_for(trigger, self.responder.mode_for(trigger.robot_id))
        backend = self.responder.backend_for(self.kind)
        try:
            async with backend.slots.hold("keep_warm", trigger.robot_id, time.monotonic() + 10.0):
                await backend.complete(made.messages, temperature=0.0, max_tokens=1, timeout=10.0, text=made.text, affinity=self.kind,
                                       kind="keep_warm")
            self._count("kept_warm")
        except Shed:
            self._count("shed_keep_warm")
        except LLMError as exc:
            log.debug("keeping the %s prompt warm failed: %s", self.kind, exc)
