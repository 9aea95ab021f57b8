"""An OpenAI-compatible client over httpx (vLLM, llama.cpp's server, Ollama, or
a cloud API): chat completions, or plain ``/completions`` for base models with
no chat template; streaming, with httpx's errors translated."""

from __future__ import annotations

import asyncio
import json
import logging
import random
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Protocol

import httpx

from heedful.shared.errors import LLMBadResponse, LLMTimeout, LLMUnavailable
from heedful.shared.messages import ChatMessage

from .slots import URGENT, Kind, Slots, when_set

log = logging.getLogger(__name__)


class Process(Protocol):
    """A model server process whose CPU priority follows the work (:class:`~.embedded.EmbeddedServer`)."""

    def working_on(self, urgent: bool) -> None:
        """The request it takes now is urgent (a child waits for it) or can wait."""


@dataclass(frozen=True)
class Completion:
    """One model output and how long it took."""

    text: str
    first_token_sec: float | None
    elapsed_sec: float
    #: Why generation ended: "stop", or "length" when max_tokens cut it off.
    finish_reason: str = "stop"


class Backend:
    """One endpoint; one pooled ``httpx.AsyncClient`` reused for every request, and
    the server's slots (:class:`~.slots.Slots`), which every caller waits on.

    ``slots`` is how many requests the server really works on at once: 1 for
    the embedded llama.cpp server on one slot, more for a server with parallel
    slots or a batching host (vLLM). Requests beyond it wait in the gateway,
    by priority, rather than in the server's own queue where a keep-warm
    request could hold up a raised hand.

    ``replicas`` are more servers of the same model, one slot each (the
    embedded server's parallel slots: llama-cpp-python's server works on one
    request at a time). A request goes to a free one, preferring the one that
    last read a prompt of the same ``affinity`` (its cache holds that prefix).

    ``processes``, one per server (the endpoint's, then the replicas'), are told whether the request each
    takes is urgent, so an embedded server writing ahead runs below one writing a fired trigger's reply.
    """

    def __init__(self, endpoint: str, *, model: str = "", api_key: str = "", backend_id: str = "", max_connections: int = 64,
                 slots: int = 1, replicas: tuple[str, ...] = (), processes: Sequence[Process] = ()) -> None:
        if processes and len(processes) != 1 + len(replicas):
            raise ValueError("one process for the endpoint and each replica, or none")
        self.endpoint = endpoint.rstrip("/")
        self.processes = tuple(processes)
        self.slots = Slots(slots + len(replicas))
        if self.processes:
            self.slots.on_urgent_wait = self._hurry
        #: When the server last answered, and last failed to (``time.monotonic()``; 0: never), and why.
        self.last_ok = 0.0
        self.last_failed = 0.0
        self.last_error = ""
        self.model = model
        self.backend_id = backend_id or httpx.URL(self.endpoint).host + (
            f":{httpx.URL(self.endpoint).port}" if httpx.URL(self.endpoint).port else ""
        )
        headers = {"Authorization": f"Bearer {api_key}"} if api_key else {}
        self._clients = [httpx.AsyncClient(
            base_url=url.rstrip("/"), headers=headers,
            limits=httpx.Limits(max_connections=max_connections, max_keepalive_connections=max_connections),
            timeout=httpx.Timeout(30.0, connect=2.0),
        ) for url in (self.endpoint, *replicas)]
        self._client = self._clients[0]
        #: Per client: requests in flight, and the affinity of the last prompt it read.
        self._in_flight = [0] * len(self._clients)
        self._last_read = [""] * len(self._clients)

    def _hurry(self) -> None:
        """Urgent work waits for a slot: every server working now runs at the urgent priority until its request
        ends, so what stands in a raised hand's way is not left in the background (priority inheritance)."""
        for index, process in enumerate(self.processes):
            if self._in_flight[index]:
                process.working_on(True)

    def _pick(self, affinity: str) -> int:
        """The client for the next request: free ones first, the one holding ``affinity``'s prompt among them."""
        order = sorted(range(len(self._clients)), key=lambda i: (self._in_flight[i], self._last_read[i] != affinity, i))
        return order[0]

    async def discover_model(self) -> str:
        """Ask the server which model it serves, when none was configured."""
        # A single-stream server (llama.cpp on a CPU) answers /models only
        # between completions, so a busy one gets a few tries before we give up.
        for attempt in range(3 if not self.model else 0):
            try:
                response = await self._client.get("/models", timeout=15.0)
                response.raise_for_status()
                self.model = response.json()["data"][0]["id"]
                break
            except httpx.TimeoutException as exc:
                log.info("%s did not say its model in time (try %d of 3): %s", self.endpoint, attempt + 1, exc)
            except (httpx.HTTPError, KeyError, IndexError, ValueError) as exc:
                log.info("could not ask %s for its model: %s", self.endpoint, exc)
                break
        if not self.model:
            log.warning("%s did not say its model; requests name none", self.endpoint)
        return self.model

    async def discover_slots(self) -> int | None:
        """llama.cpp's own server says how many slots it has (``/props``, ``total_slots``): the gateway
        then sends no more at once. None when the server does not say (vLLM, Ollama: they batch)."""
        root = self.endpoint.removesuffix("/v1")
        try:
            response = await self._client.get(f"{root}/props", timeout=5.0)
            response.raise_for_status()
            total = int(response.json()["total_slots"])
        except (httpx.HTTPError, KeyError, ValueError, TypeError):
            return None
        if total >= 1:
            self.slots.capacity = total
            log.info("%s has %d slot(s): at most that many requests at once", self.endpoint, total)
            return total
        return None

    async def complete(self, messages: list[ChatMessage], *, temperature: float, max_tokens: int, timeout: float,
                       text: str = "", on_text: Callable[[str], None] | None = None, affinity: str = "",
                       kind: Kind = "trigger", wanted: asyncio.Event | None = None) -> Completion:
        """Stream one completion; raises an ``LLMError`` subclass on failure.

        With ``text`` it is a plain completion of that prompt (``/completions``,
        ending at the line's end); otherwise a chat completion of ``messages``.
        ``on_text`` sees the text so far after every piece, so a caller can act
        on a sentence before the rest is written. ``timeout`` bounds the whole
        call, so a server that stalls mid-stream cannot hold the caller past
        its deadline. ``kind`` (and ``wanted``, once set: a reply made ahead
        whose trigger fired) say how urgent the request is to its server's
        process, if the backend has :attr:`processes`.
        """
        body: dict[str, object] = {
            "model": self.model or "default",
            "temperature": temperature,
            "max_tokens": max_tokens,
            "stream": True,
        }
        if self.processes:
            # llama-cpp-python's server draws each request's seed from the last one's, from a fixed start: the same
            # prompts got the same replies in every run (issue 26). Ours, drawn afresh, let runs differ as sampling does.
            body["seed"] = random.getrandbits(31)
        if text:
            # One line is one reply: the next line would be the model inventing the next example.
            body |= {"prompt": text, "stop": ["\n"]}
            path = "/completions"
        else:
            # The robot says one short paragraph; what a model adds after a
            # blank line is never said, so it is not worth generating.
            body |= {"messages": [{"role": msg.role, "content": msg.content} for msg in messages], "stop": ["\n\n"]}
            path = "/chat/completions"
        start = time.perf_counter()
        chosen = self._pick(affinity)
        client = self._clients[chosen]
        first: float | None = None
        pieces: list[str] = []
        finish = "stop"
        process = self.processes[chosen] if self.processes else None
        hurry: asyncio.Future[object] | None = None
        if process is not None:
            urgent = kind in URGENT or (wanted is not None and wanted.is_set())
            process.working_on(urgent)
            if not urgent and wanted is not None:  # wanted while the prompt is read, before any piece comes
                hurry = when_set(wanted, lambda: process.working_on(True))

        async def stream() -> None:
            nonlocal first, finish
            async with client.stream("POST", path, json=body) as response:
                if response.status_code != 200:
                    detail = (await response.aread())[:200].decode(errors="replace")
                    raise LLMUnavailable(f"HTTP {response.status_code}: {detail}")
                content_type = response.headers.get("content-type", "")
                if "text/event-stream" not in content_type:
                    # A server that ignores "stream" answers with one JSON body.
                    content, finish = _message_content(await response.aread())
                    pieces.append(content)
                    first = time.perf_counter() - start
                    return
                async for line in response.aiter_lines():
                    if not line.startswith("data:"):
                        continue
                    data = line[5:].strip()
                    if data == "[DONE]":
                        break
                    piece, reason = _delta_content(data)
                    finish = reason or finish
                    if piece:
                        if first is None:
                            first = time.perf_counter() - start
                        pieces.append(piece)
                        if on_text is not None:
                            on_text("".join(pieces))

        self._in_flight[chosen] += 1
        self._last_read[chosen] = affinity
        try:
            await asyncio.wait_for(stream(), timeout)
        except TimeoutError as exc:
            raise LLMTimeout(f"no complete answer within {timeout:.2f} s") from exc
        except httpx.TimeoutException as exc:
            raise LLMTimeout(str(exc) or "timed out") from exc
        except httpx.HTTPError as exc:
            self._failed(f"{type(exc).__name__}: {exc}")
            raise LLMUnavailable(f"{type(exc).__name__}: {exc}") from exc
        except LLMUnavailable as exc:
            self._failed(str(exc))
            raise
        finally:
            self._in_flight[chosen] -= 1
            if hurry is not None:
                hurry.cancel()
        self.last_ok = time.monotonic()
        return Completion("".join(pieces), first, time.perf_counter() - start, finish)

    def _failed(self, why: str) -> None:
        self.last_failed = time.monotonic()
        self.last_error = why[:300]

    async def probe(self, timeout: float = 2.0) -> bool | None:
        """Whether the server answers ``/models`` now (also recorded): True, False, or None when
        it was too slow to tell (a busy server is not a dead one).

        Hold one of :attr:`slots` around it: llama-cpp-python's server answers
        ``/models`` under the model's lock and interrupts a reply being
        streamed when anything else waits for that lock.
        """
        try:
            response = await self._client.get("/models", timeout=timeout)
            response.raise_for_status()
        except (httpx.ReadTimeout, httpx.PoolTimeout):
            return None
        except httpx.HTTPError as exc:
            self._failed(f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__)
            return False
        self.last_ok = time.monotonic()
        return True

    def seems_up(self) -> bool:
        """Whether its last word was an answer rather than a connection failure."""
        return self.last_ok >= self.last_failed and self.last_ok > 0

    async def aclose(self) -> None:
        for client in self._clients:
            await client.aclose()


def _delta_content(data: str) -> tuple[str, str | None]:
    try:
        chunk = json.loads(data)
        choice = chunk["choices"][0]
    except (ValueError, KeyError, IndexError, TypeError) as exc:
        raise LLMBadResponse(f"not a chat-completion chunk: {data[:120]!r}") from exc
    # A chat chunk carries a delta; a plain completion chunk carries text.
    content = choice["text"] if "text" in choice else (choice.get("delta") or {}).get("content")
    if content is not None and not isinstance(content, str):
        raise LLMBadResponse(f"content is {type(content).__name__}, not text")
    return content or "", choice.get("finish_reason")


def _message_content(body: bytes) -> tuple[str, str]:
    try:
        choice = json.loads(body)["choices"][0]
        content = choice["text"] if "text" in choice else choice["message"]["content"]
    except (ValueError, KeyError, IndexError, TypeError) as exc:
        raise LLMBadResponse(f"not a chat completion: {body[:120]!r}") from exc
    if not isinstance(content, str):
        raise LLMBadResponse("content is not text")
    return content, choice.get("finish_reason") or "stop"
