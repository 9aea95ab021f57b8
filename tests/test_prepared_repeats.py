"""A reply made ahead that repeats a sentence said since it was made gives way to another of its candidates
(issue 26, ``Prepared._unrepeated``), and looking for that other one costs the child as little as it can: the
checks run on the urgent threads, one after another, while the child waits with a hand up. The candidate already
said, and any that wrote the same words (one prompt at one temperature wrote the same output four times in five in
a demo), is not checked again: its check would only give the sentence said since. The checker is the real one.
"""

from __future__ import annotations

import asyncio
import time

from heedful.services.gateway.backend import Backend
from heedful.services.gateway.config import GatewayConfig
from heedful.services.gateway.prepared import Prepared
from heedful.services.gateway.responder import Responder
from heedful.shared import messages as m

from .samples import context, trigger

SAID = " I see you want to say something. Go ahead, I am listening."
OTHER = " Your hand is up! What would you like to ask me?"


def _attempt(number: int, raw: str, verdict: str = "ok", chosen: bool = False) -> m.Attempt:
    return m.Attempt(number=number, temperature=0.5, raw=raw, verdict=verdict, elapsed_sec=0.4, chosen=chosen)


def _made(attempts: list[m.Attempt]) -> m.LLMResponse:
    now = time.time()
    return m.LLMResponse(id="r-ahead", trigger_id="t-hand", robot_id="marty-1", trigger_type="hand_raised", mode="grounded",
                         text=SAID.strip(), fallback_used=False, attempts=attempts, backend_id="test", model="test",
                         received_at=now, total_sec=2.0, backend_sec=2.0, t=now)


def _unrepeated(made: m.LLMResponse) -> tuple[m.LLMResponse, list[str]]:
    """What ``_unrepeated`` says for ``made`` once "Go ahead, I am listening." was said to the robot, and the raw outputs
    it checked again."""
    responder = Responder(GatewayConfig(), Backend("http://127.0.0.1:9"))
    checked: list[str] = []
    best = responder.best

    def counted(fired: m.Trigger, raw: str, history: list[str], **kwargs: object):  # type: ignore[no-untyped-def]
        checked.append(raw)
        return best(fired, raw, history, **kwargs)  # type: ignore[arg-type]

    responder.best = counted  # type: ignore[method-assign]
    fired = trigger("hand_raised", id="t-fired", quiz=context(), pending_id="t-hand")
    responder.remember("marty-1", "Well done for asking. Go ahead, I am listening.", fired.quiz)
    judged = responder.check(fired, made.text, [], "marty-1")
    assert judged.ok and judged.repeats, judged
    prepared = Prepared(responder)
    return asyncio.run(prepared._unrepeated(fired, made, judged, "marty-1")), checked


def test_the_candidate_said_and_its_twins_are_not_checked_again() -> None:
    made = _made([_attempt(1, SAID, chosen=True), _attempt(2, SAID), _attempt(3, " Go ahead, add me.", "off_moment"),
                  _attempt(4, OTHER), _attempt(5, SAID + " ")])
    said, checked = _unrepeated(made)
    assert said.text == OTHER.strip()
    assert checked == [OTHER], checked  # on 4877747: the said candidate and its two twins were checked again too
    assert [a.chosen for a in said.attempts] == [False, False, False, True, False]


def test_a_lone_candidate_that_repeats_is_said_as_it_is_with_no_check_again() -> None:
    made = _made([_attempt(1, " Go ahead, add me.", "off_moment"), _attempt(2, SAID)])
    said, checked = _unrepeated(made)
    assert said.text == SAID.strip() and said is made
    assert checked == [], checked
