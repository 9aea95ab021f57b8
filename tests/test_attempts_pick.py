"""The pick among a reply's candidates weighs fit before freshness (issue 26, services/gateway/attempts.py).

Measured on raw outputs of the 270M model labelled by hand (tests/bench/gateway.py --pool, --picks): a passing
output the checker ranks low mostly misses its moment, and a fresh one fits as often as a near-copy of an example
only when it ranks high itself, and fresh ones fit far more often at 0.5 than at 0.8 or 1.1. So a trigger's reply is
made at its own temperatures (0.5), a weak candidate is not said (``MIN_RANK``), and a reply made ahead that has no
candidate yet tries on past the temperatures. (A floor on a fresh candidate's rank before it is preferred over a copy
helped at 0.8 and 1.1 only, and at 0.5 cost near-copies: not kept.) Each test but the guard fails on 7824782.
The model here is a real HTTP server (tests/fault_server.py); the check is the test's.
"""

from __future__ import annotations

import asyncio
import time

from heedful.services.gateway import attempts
from heedful.services.gateway.attempts import Judged
from heedful.services.gateway.backend import Backend
from heedful.services.gateway.prompt import Prompt
from heedful.shared import messages as m
from tests.fault_server import FaultServer

PROMPT = Prompt("chat", [m.ChatMessage(role="user", content="The child is quiet.")])


def _judged(rank: float, text: str = "Take your time. What do you think?", copy: bool = False) -> Judged:
    return Judged("ok", text=text, scores={"fits": rank, "confused": 0.0}, rank=rank, copy=copy)


def _ask(judgements: list[Judged], *, temperatures: tuple[float, ...], candidates: int, kind: str = "prepared") -> attempts.Outcome:
    """``attempts.ask`` against a real server, each of its outputs judged in turn as ``judgements`` say."""
    server = FaultServer()
    given = iter(judgements)

    async def check(_raw: str, _complete: bool) -> Judged:
        return next(given)

    async def go() -> attempts.Outcome:
        backend = Backend(server.endpoint)
        await backend.discover_model()
        try:
            return await attempts.ask(backend, PROMPT, check, kind=kind, robot_id="marty-1", deadline=time.monotonic() + 20,
                                      temperatures=temperatures, max_tokens=60, candidates=candidates)
        finally:
            await backend.aclose()

    try:
        return asyncio.run(go())
    finally:
        server.close()


def test_a_candidate_that_passes_but_ranks_below_the_floor_is_not_said() -> None:
    weak, good = _judged(attempts.MIN_RANK - 0.3, "Let's do a little division!"), _judged(0.9)
    outcome = _ask([weak, good], temperatures=(0.5, 0.8), candidates=1)
    assert outcome.text == good.text
    assert [a.verdict for a in outcome.attempts] == ["off_moment", "ok"]
    assert "below" in outcome.attempts[0].detail


def test_when_every_candidate_is_weak_the_reply_falls_back() -> None:
    outcome = _ask([_judged(0.1), _judged(0.2)], temperatures=(0.5, 0.8), candidates=1)
    assert outcome.text == "" and outcome.reason == "off_moment"


def test_a_tutor_answer_is_not_held_to_the_floor_chosen_for_trigger_replies() -> None:
    """The floor was chosen on replies to triggers; a passing answer to the child's question that ranks low is said (the
    repo's good tutor answers rank lower: 31% of those in the never-trained splits are under 0.4), a fired reply's is not."""
    low = _judged(attempts.MIN_RANK - 0.2, "Plus means putting two groups together and counting them all.")
    assert _ask([low], temperatures=(0.5,), candidates=1, kind="question").text == low.text
    assert _ask([low], temperatures=(0.5,), candidates=1, kind="trigger").text == ""


def test_a_check_with_no_scores_is_not_ranked() -> None:
    """A first sentence said already, or a check that does not score, stands: only the checker's ranks are read."""
    plain = Judged("ok", text="Take your time.")
    assert attempts._strong(plain) is plain


def test_a_reply_made_ahead_with_no_candidate_yet_tries_past_the_temperatures() -> None:
    refused = Judged("confused", "nonsense")
    outcome = _ask([refused, refused, _judged(0.9)], temperatures=(0.5, 0.8), candidates=2)
    assert [a.verdict for a in outcome.attempts] == ["confused", "confused", "ok"]
    assert outcome.text == _judged(0.9).text
    # A fired reply (one candidate) keeps to its temperatures: it has a deadline to meet.
    fired = _ask([refused, refused, _judged(0.9)], temperatures=(0.5, 0.8), candidates=1)
    assert len(fired.attempts) == 2 and fired.text == ""


def test_a_reply_to_a_trigger_is_made_at_its_own_temperatures() -> None:
    """A trigger's reply at ``reply_temperatures`` (0.5 each by default: the model's replies fitted their moment most
    often there), the tutor's answers at ``temperatures``, unchanged."""
    from heedful.services.gateway.config import GatewayConfig
    from heedful.services.gateway.responder import Responder
    from tests.samples import trigger

    assert GatewayConfig().reply_temperatures == (0.5,) * 5 and GatewayConfig().temperatures == (0.5, 0.8, 1.1)
    server = FaultServer("field_name")  # every output refused: one attempt per temperature, then a fallback
    config = GatewayConfig(strategy="fewshot_chat", reply_temperatures=(0.3, 0.4), temperatures=(0.9, 1.0), deadline_sec=20)

    async def go() -> m.LLMResponse:
        backend = Backend(server.endpoint)
        await backend.discover_model()
        try:
            return await Responder(config, backend).respond(trigger("no_answer"), "marty-1")
        finally:
            await backend.aclose()

    try:
        response = asyncio.run(go())
    finally:
        server.close()
    assert response.fallback_used and [a.temperature for a in response.attempts] == [0.3, 0.4]
