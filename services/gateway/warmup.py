"""Warming the model up before the gateway says it is ready: the first requests
pay for paging in the weights and reading each few-shot prefix, not a child."""

from __future__ import annotations

import asyncio
import logging
import time

from heedful.shared import messages as m
from heedful.shared.errors import LLMError

from .backend import Backend
from .prompt import Prompt
from .responder import Responder
from .slots import Shed

log = logging.getLogger(__name__)


def attentive(now: float) -> m.Observation:
    """An attentive child: the snapshot of warm-up and keep-warm requests."""
    return m.Observation(face_detected=True, gaze_on_robot=0.9, head_yaw_deg=0.0, head_pitch_deg=0.0, head_moving=False,
                         body_detected=True, hand_raised=False, no_movement_sec=1.0, window_start=now, window_end=now, frames=1)


async def warm_up(responder: Responder, timeout: float = 120.0, last: str = "") -> bool:
    """One request per trigger type before serving: the first ones pay for
    paging in the weights and reading each few-shot prefix, not a child.
    ``last`` goes last, so the server holds its prompt when serving starts.
    False when the model server did not answer."""
    started = time.monotonic()
    now = time.time()
    seen = attentive(now)
    for kind in sorted(m.TRIGGER_TYPES, key=lambda k: k == last):
        trigger = m.Trigger(id="t-warm-up", robot_id="warm-up", type=kind, priority=m.PRIORITY[kind], observation=seen, t=now)  # type: ignore[arg-type]
        made = responder.prompt_for(trigger, responder.config.mode)
        backend = responder.backend_for(kind)

        async def once(kind: str = kind, made: Prompt = made, backend: Backend = backend) -> None:
            async with backend.slots.hold("prepared", "warm-up", time.monotonic() + timeout):
                await backend.complete(made.messages, temperature=responder.config.temperatures[0], max_tokens=8,
                                       timeout=timeout, text=made.text, affinity=kind,
                                       kind="trigger")  # the CPU's priority: the start waits for it

        try:
            # At once on each of an embedded backend's servers, so every one reads every prefix.
            await asyncio.gather(*(once() for _ in range(backend.slots.capacity if backend.slots.capacity <= 8 else 1)))
        except (LLMError, Shed) as exc:
            log.warning("warm-up request failed (%s); the first trigger may be slow", exc)
            return False
    log.info("warmed up the model in %.1f s", time.monotonic() - started)
    return True
