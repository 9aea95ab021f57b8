"""Priorities at the model (issue 30): the backend's slots go to a fired trigger before a
child's question, a question before a prepared reply, keep-warm only when idle; robots
take turns within a kind; what waits past its deadline is shed and counted by kind."""

from __future__ import annotations

import asyncio
import time

import pytest

from heedful.services.gateway.slots import Shed, Slots


def test_a_freed_slot_goes_to_the_most_urgent_kind_then_to_the_robot_served_least() -> None:
    async def go() -> tuple[list[str], dict[str, int]]:
        slots = Slots(1)
        order: list[str] = []
        await slots.acquire("prepared", "robot-a", time.monotonic() + 5)  # the model is busy

        async def wait(kind: str, robot: str) -> None:
            await slots.acquire(kind, robot, time.monotonic() + 5)  # type: ignore[arg-type]
            order.append(f"{kind}/{robot}")
            await asyncio.sleep(0.01)
            slots.release(robot)

        waiting = [asyncio.create_task(wait(kind, robot)) for kind, robot in
                   [("prepared", "robot-b"), ("question", "robot-a"), ("trigger", "robot-a"), ("trigger", "robot-b")]]
        await asyncio.sleep(0.05)
        with pytest.raises(Shed):
            await slots.acquire("keep_warm", "robot-c", time.monotonic() + 5)  # never waits behind real work
        slots.release("robot-a")
        await asyncio.gather(*waiting)
        return order, dict(slots.shed)

    order, shed = asyncio.run(go())
    # robot-a held the busy slot, so robot-b's trigger goes first among the triggers.
    assert order == ["trigger/robot-b", "trigger/robot-a", "question/robot-a", "prepared/robot-b"]
    assert shed == {"keep_warm": 1}


def test_work_that_waits_past_its_deadline_or_overflows_the_queue_is_shed_lowest_kind_first() -> None:
    async def go() -> tuple[dict[str, int], float]:
        slots = Slots(1, queue_limit=2)
        await slots.acquire("trigger", "robot-a", time.monotonic() + 5)
        started = time.monotonic()
        with pytest.raises(Shed):
            await slots.acquire("question", "robot-b", time.monotonic() + 0.2)
        waited = time.monotonic() - started
        prepared = asyncio.create_task(slots.acquire("prepared", "robot-c", time.monotonic() + 5))
        question = asyncio.create_task(slots.acquire("question", "robot-d", time.monotonic() + 5))
        await asyncio.sleep(0.01)
        trigger = asyncio.create_task(slots.acquire("trigger", "robot-e", time.monotonic() + 5))  # the third waiter: one must go
        await asyncio.sleep(0.01)
        with pytest.raises(Shed):
            await prepared
        slots.release("robot-a")
        await trigger
        assert not question.done()
        slots.release("robot-e")
        await question
        return dict(slots.shed), waited

    shed, waited = asyncio.run(go())
    assert shed == {"question": 1, "prepared": 1}
    assert 0.15 <= waited < 1.0


def test_a_prepared_reply_whose_trigger_fired_waits_from_then_as_a_trigger() -> None:
    async def go() -> list[str]:
        slots = Slots(1)
        order: list[str] = []
        await slots.acquire("trigger", "robot-a", time.monotonic() + 5)  # the model is busy

        async def wait(kind: str, robot: str) -> None:
            await slots.acquire(kind, robot, time.monotonic() + 5)  # type: ignore[arg-type]
            order.append(f"{kind}/{robot}")
            slots.release(robot)

        hand = asyncio.Event()  # robot-d's reply made ahead: its hand goes up while it waits

        async def wait_wanted() -> None:
            await slots.acquire("prepared", "robot-d", time.monotonic() + 5, wanted=hand)
            order.append("prepared/robot-d")
            slots.release("robot-d")

        waiting = [asyncio.create_task(wait(kind, robot)) for kind, robot in
                   [("question", "robot-b"), ("prepared", "robot-c"), ("prepared", "robot-e")]]
        waiting.append(asyncio.create_task(wait_wanted()))
        await asyncio.sleep(0.05)
        hand.set()
        slots.release("robot-a")
        await asyncio.gather(*waiting)
        return order

    # robot-d's hand went up: its reply, still waiting, goes before the question and the other preparations;
    # robot-e's preparation, of a robot whose trigger has not fired, keeps its place.
    assert asyncio.run(go()) == ["prepared/robot-d", "question/robot-b", "prepared/robot-c", "prepared/robot-e"]


def test_more_candidates_are_left_for_when_another_robot_or_more_urgent_work_waits() -> None:
    async def go() -> list[bool]:
        slots = Slots(1)
        await slots.acquire("prepared", "robot-a", time.monotonic() + 5)  # robot-a's preparation holds the model
        seen = [slots.needed_by_others("prepared", "robot-a")]
        own = asyncio.create_task(slots.acquire("prepared", "robot-a", time.monotonic() + 5))  # another of its own, as urgent
        await asyncio.sleep(0.01)
        seen.append(slots.needed_by_others("prepared", "robot-a"))
        urgent = asyncio.create_task(slots.acquire("question", "robot-a", time.monotonic() + 5))
        await asyncio.sleep(0.01)
        seen.append(slots.needed_by_others("prepared", "robot-a"))
        other = asyncio.create_task(slots.acquire("keep_warm", "robot-b", time.monotonic() + 5))
        await asyncio.sleep(0.01)
        seen.append(slots.needed_by_others("trigger", "robot-a"))  # keep-warm is shed at once; its own waiters are less urgent
        for task in (own, urgent, other):
            task.cancel()
        await asyncio.gather(own, urgent, other, return_exceptions=True)
        return seen

    assert asyncio.run(go()) == [False, False, True, False]
