"""Issue 26: the model server's sampling seed.

llama-cpp-python's server draws each request's seed from the last one's, from a fixed start in every process,
so the same prompts gave the same replies in every run: two demos of one tree said the same seven lines, and a
child heard the same replies every session. Against a real HTTP server on loopback (``FaultServer``), which
records what the gateway sent.
"""

from __future__ import annotations

import asyncio

from heedful.services.gateway.backend import Backend
from heedful.services.gateway.embedded import EmbeddedServer

from .fault_server import FaultServer


def test_an_embedded_server_gets_a_seed_of_its_own_for_every_request_and_another_server_none() -> None:
    """llama-cpp-python's server draws each request's seed from the last one's, from the same start in every
    process: the same requests got the same replies in every run. The gateway sends its own."""
    server = FaultServer()

    async def go(processes: tuple[EmbeddedServer, ...]) -> None:
        backend = Backend(server.endpoint, processes=processes)
        await backend.discover_model()
        try:
            for _ in range(3):
                await backend.complete([], temperature=0.5, max_tokens=20, timeout=5.0, text="Robot says:")
        finally:
            await backend.aclose()

    try:
        asyncio.run(go((EmbeddedServer(port=server.port),)))
        embedded = [body.get("seed") for body in server.requests]
        server.requests.clear()
        asyncio.run(go(()))
        other = [body.get("seed") for body in server.requests]
    finally:
        server.close()
    assert all(isinstance(seed, int) and 0 <= seed < 2**31 for seed in embedded), embedded
    assert len(set(embedded)) == 3, f"the same seed twice: {embedded}"
    assert other == [None] * 3, "a configured endpoint's own sampling is left alone"
