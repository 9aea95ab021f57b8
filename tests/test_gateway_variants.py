"""Candidates of a reply made ahead on other examples (issue 26): one few-shot prompt at one temperature gave the same
near-copy of its last example again and again (a demo's five candidates for a raised hand: four alike), so each
candidate after the first ends its prompt with other examples of the type (``fewshot.TAIL``), while the examples
before that stay as they were and the model server still reuses that prefix. A fired trigger's prompt stays the one
kept warm, and a server that made candidates on variants is had to read the prompt itself again once idle, so
the next reply of the type does not first read a variant's end again. The model here is a real HTTP server (tests/fault_server.py)."""

from __future__ import annotations

import asyncio

from heedful.services.gateway import fewshot
from heedful.services.gateway.backend import Backend
from heedful.services.gateway.config import GatewayConfig
from heedful.services.gateway.responder import Responder
from heedful.shared.voice import builtin

from .fault_server import FaultServer
from .samples import context, trigger

HAND = trigger("hand_raised", quiz=context())


def _shown(text: str) -> list[str]:
    return [line.removeprefix("Robot says: ") for line in text.splitlines() if line.startswith("Robot says: ") and len(line) > 12]


def test_every_variant_keeps_the_prompts_beginning_and_shows_other_examples_at_its_end() -> None:
    responder = Responder(GatewayConfig(), Backend("http://127.0.0.1:9"))
    first = responder.prompt_for(HAND, "grounded").text
    kept = fewshot.EXAMPLES - fewshot.TAIL
    every = {e.reply for e in builtin().of("hand_raised").examples}
    ends = set()
    for variant in range(1, 6):
        text = responder.prompt_for(HAND, "grounded", variant=variant).text
        shown = _shown(text)
        assert len(shown) == fewshot.EXAMPLES and len(set(shown)) == len(shown) and set(shown) <= every
        assert shown[:kept] == _shown(first)[:kept]
        assert text.startswith("\n\n".join(first.split("\n\n")[:kept + 1]) + "\n\n")  # the header and examples the server reuses
        ends.add(tuple(shown[kept:]))
        assert text == responder.prompt_for(HAND, "grounded", variant=variant).text, "a variant is the same every time"
    assert len(ends) == 5 and tuple(_shown(first)[kept:]) not in ends  # five other ends, none the first's


def test_a_reply_made_ahead_asks_for_its_later_candidates_on_other_prompts_and_a_fired_one_does_not() -> None:
    server = FaultServer("ok")

    async def go() -> None:
        backend = Backend(server.endpoint)
        await backend.discover_model()
        responder = Responder(GatewayConfig(strategy="fewshot_completion", candidates=3, deadline_sec=10), backend)
        try:
            ahead = await responder.respond(HAND, "marty-1", kind="prepared", record=False, deadline_sec=20, ready_by_sec=20)
            made = len(ahead.attempts)
            for _ in range(100):  # the server is had to read the prompt itself again, once idle
                if len(server.requests) > made:
                    break
                await asyncio.sleep(0.02)
            read_again = server.requests[made:]
            await responder.respond(trigger("hand_raised", id="t-fired", quiz=context()), "marty-1")
            fired = server.requests[made + len(read_again):]
            assert made >= 2, "one candidate only"
            prompts = [body["prompt"] for body in server.requests[:made]]
            assert len(set(prompts[:6])) == min(made, 6), "candidates made ahead on the same prompt"  # the first and five ends
            assert prompts[0] == responder.prompt_for(HAND, "grounded").text
            assert [(body["prompt"], body["max_tokens"]) for body in read_again] == [(prompts[0], 1)]
            assert fired and [body["prompt"] for body in fired] == [prompts[0]] * len(fired)  # on 4877747 every prompt was the first
        finally:
            await backend.aclose()

    try:
        asyncio.run(go())
    finally:
        server.close()
