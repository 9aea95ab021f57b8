"""The ``[gateway]`` table of a host config file."""

from __future__ import annotations

from typing import Annotated, Literal

import msgspec
from msgspec import Meta

from heedful.shared.config import Settings
from heedful.shared.messages import TRIGGER_TYPES

Mode = Literal["grounded", "ungrounded"]

#: How prompts are written: the paper's four-part chat prompt (instruction
#: models on a host), few-shot chat turns, or a few-shot plain-text completion
#: (base models with no chat template); "auto" picks per backend.
Strategy = Literal["chat", "fewshot_chat", "fewshot_completion"]
#: The embedded models (files in ``embedded.MODELS``), and the strategy each does best with (measured, issue 15).
EMBEDDED: dict[str, Strategy] = {"gemma-3-270m": "fewshot_completion", "SmolLM2-135M": "fewshot_chat"}


#: Seconds from a fired trigger's arrival to its response, per trigger type (issue 30); a type left unset has
#: ``deadline_sec``, and none is longer. Unset by default, measured: ``tests/bench/classroom.py`` with a 1.5 s deadline
#: for a raised hand and a head turned gave their p95 1.5 s at 10 to 30 robots, but a hand raised while its reply was
#: still being made ahead then heard a fallback line in its place, and fallbacks rose with the robots (30 robots on
#: one gateway: 25%, against 1% with the whole deadline). A host that would rather say a fallback line sooner than
#: the model's line later sets ``deadlines = { hand_raised = 1.5, head_turned = 1.5 }``. One field per type.
Deadlines = msgspec.defstruct(
    "Deadlines", [(kind, Annotated[float, Meta(gt=0, le=60)] | None, None) for kind in TRIGGER_TYPES],
    bases=(Settings,), module=__name__, frozen=True, kw_only=True)
#: Every type on ``deadline_sec`` (an evaluation that gives the model the same time whatever the trigger).
ONE_DEADLINE = Deadlines(**dict.fromkeys(TRIGGER_TYPES))


class GatewayConfig(Settings, frozen=True, kw_only=True):
    """Where the model is, how long it may take, and how prompts are worded."""

    #: An OpenAI-compatible base URL (``http://host:8000/v1``). Empty: start the
    #: embedded llama.cpp server on ``embedded_model``.
    endpoint: str = ""
    #: The model the embedded server runs.
    embedded_model: Literal["gemma-3-270m", "SmolLM2-135M"] = "gemma-3-270m"
    #: The prompt strategy; "auto": the embedded model's best, else the paper's chat prompt.
    strategy: Literal["auto", "chat", "fewshot_chat", "fewshot_completion"] = "auto"
    #: Few-shot completion: two examples of every type in one fixed order for
    #: every trigger (one prompt prefix the server reuses), instead of six of the trigger's type.
    shared_examples: bool = False
    #: The voice file (situations, example replies, fallbacks): empty is the host's
    #: ``[voice] file`` (the one setting to use); a shipped name or a path overrides it here only.
    voice: str = ""
    #: The model name to ask for; empty asks the server which it serves.
    model: str = ""
    #: The name of an environment variable holding the API key (cloud endpoints).
    api_key_env: str = ""
    #: A label for the backend in every response record.
    backend_id: str = ""
    #: End-to-end deadline per trigger, from arrival to response.
    deadline_sec: Annotated[float, Meta(gt=0, le=60)] = 3.0
    #: Shorter deadlines per trigger type (issue 30): ``deadline_for``.
    deadlines: Deadlines = Deadlines()  # type: ignore[valid-type]
    #: One attempt per temperature, in order. The paper used 0.7, 0.9, 1.1; the
    #: embedded gemma-3-270m's first attempt fitted the moment more often at 0.5
    #: (hand labels in issue 15's note), and the later ones still vary the reply.
    temperatures: Annotated[tuple[Annotated[float, Meta(ge=0, le=2)], ...], Meta(min_length=1, max_length=5)] = (0.5, 0.8, 1.1)
    #: The same for a reply to a trigger (issue 26), one attempt each: at 0.5 every time, five at most (a reply made
    #: ahead collects up to ``candidates``). On raw outputs of the embedded gemma-3-270m labelled by hand
    #: (tests/bench/gateway.py --pool, --picks: pools A and B, 648 outputs at 0.5, 0.8 and 1.1), the reply picked from
    #: three fitted its moment 93% of the time at 0.5 (fallbacks included), against 75% at 0.5, 0.8, 1.1 and about 60%
    #: at 0.8 or 1.1 alone; the price is more near-copies of an example (56% against 38%). The tutor's answers keep
    #: ``temperatures``.
    reply_temperatures: Annotated[tuple[Annotated[float, Meta(ge=0, le=2)], ...], Meta(min_length=1, max_length=5)] = (0.5,) * 5
    max_tokens: Annotated[int, Meta(ge=8, le=512)] = 60
    #: Best of several (issue 26): passing outputs to collect, time allowing, before saying the one
    #: the checker ranks best: for replies prepared ahead (which have seconds to spare; five: on pool C, 324 outputs
    #: at 0.5, the more candidates, the more often one that is no near-copy ranks about as well as the best, at the
    #: same fit: 3, fit 93% and near-copies 52%; 5, 93% and 42%, by resampling its nine outputs per moment) ...
    candidates: Annotated[int, Meta(ge=1, le=5)] = 5
    #: ... and for fired triggers, where each extra one costs a whole attempt before the robot speaks
    #: (1: the first that passes; a GPU host can afford 2 within the deadline).
    fired_candidates: Annotated[int, Meta(ge=1, le=5)] = 1
    mode: Mode = "grounded"
    #: Per-robot prompt modes, for experiments: ``{"marty-3" = "ungrounded"}``.
    modes: dict[str, Mode] = {}
    history: Annotated[int, Meta(ge=0, le=10)] = 3
    audience: str = "children aged 7 to 14"
    domain: str = "math quiz"
    #: Situation lines that override the voice file's, per trigger type.
    situations: dict[str, str] = {}
    #: The embedded server: port (0 picks a free one) and CPU threads.
    embedded_port: Annotated[int, Meta(ge=0, le=65535)] = 0
    #: One thread: on two cores shared with sensing and speech, llama.cpp's
    #: threads wait on each other; one thread was 5-8x faster there (issue 15).
    embedded_threads: Annotated[int, Meta(ge=1, le=64)] = 1
    #: Embedded server processes for the main backend (same model file, shared
    #: in memory): its parallel slots, since llama-cpp-python's server works on
    #: one request at a time. ``tests/bench/classroom.py --slots 2`` measured no gain over
    #: 1 on this 2-core machine (10 robots: 76% against 75% fallbacks, under load 20-25),
    #: so 1 stays the default; a host with free cores sets one per core.
    embedded_slots: Annotated[int, Meta(ge=1, le=8)] = 1
    #: Requests in flight to the backend at once (a llama.cpp server's own ``/props``
    #: says its slots and is followed; set 1 for a llama-cpp-python server, which
    #: interrupts a streamed reply when another request arrives); the rest queue in the gateway
    #: and fall back at their deadline. 0: 1 for the embedded server (it works
    #: one request at a time), 64 for a configured endpoint (vLLM batches).
    max_concurrent: Annotated[int, Meta(ge=0, le=1000)] = 0
    #: Triggers (and requests) of one robot in the gateway at once; a newer one
    #: cancels the oldest, so one robot flooding cannot starve another.
    per_robot: Annotated[int, Meta(ge=1, le=100)] = 2

    #: The embedded server keeps one prompt's beginning in memory: the last one
    #: it read. After every reply the gateway has it read this trigger type's
    #: prompt again, so that a child's raised hand is answered without first
    #: reading the whole few-shot prompt (1.3-2 s on one thread). "" turns it off.
    keep_warm: Literal["", "hand_raised", "struggling", "head_turned", "face_absent", "no_answer", "no_movement"] = "hand_raised"
    #: Trigger types that get an embedded server of their own (same model file,
    #: shared in memory; about 0.13 GB more each), which then always holds their
    #: prompt: a head turn, like a raised hand, is answered at once. A frown fires
    #: ``struggling`` at once too, and its prompt (the longest) took 3.2 s to read
    #: afresh on one thread: past the deadline, so it gets its own. The timed
    #: triggers' replies are made ahead, but on a shared server each read its prompt
    #: afresh: 3.2-3.5 s in the demo, so a face gone (announced only
    #: ``face_absent_sec`` ahead) was still being made when it fired. With a server
    #: each, every type but the raised hand (kept warm on the main one, which also
    #: answers the child's questions) holds its own prompt.
    own_server: tuple[Literal["hand_raised", "struggling", "head_turned", "face_absent", "no_answer", "no_movement"], ...] = (
        "head_turned", "struggling", "face_absent", "no_movement", "no_answer",
    )

    def strategy_for(self, embedded: bool, model: str = "") -> Strategy:
        """The strategy in use: the configured one, or the backend's best (by the
        model it serves, when that is one of the embedded models, wherever it runs)."""
        if self.strategy != "auto":
            return self.strategy
        for name, best in EMBEDDED.items():
            if model.lower().startswith(name.lower()):
                return best
        return EMBEDDED[self.embedded_model] if embedded else "chat"

    def deadline_for(self, kind: str) -> float:
        """A fired trigger's deadline, from its arrival to its response: its type's in ``deadlines``, never longer
        than ``deadline_sec``, and ``deadline_sec`` where its type has none."""
        own = getattr(self.deadlines, kind, None)
        return self.deadline_sec if own is None else min(own, self.deadline_sec)

    def __post_init__(self) -> None:
        from heedful.shared.errors import ConfigError

        unknown = set(self.situations) - set(TRIGGER_TYPES)
        if unknown:
            raise ConfigError("gateway.situations", f"unknown trigger type(s) {sorted(unknown)}; known: {list(TRIGGER_TYPES)}")
        if self.endpoint and not self.endpoint.startswith(("http://", "https://")):
            raise ConfigError("gateway.endpoint", f"{self.endpoint!r} is not an http(s) URL")
