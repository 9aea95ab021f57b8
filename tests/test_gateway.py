"""The LLM gateway: grounded prompts, validation, retries and fallbacks, against
the real llama.cpp server on the real model and against fault servers."""

from __future__ import annotations

import asyncio
import os
import time
from collections.abc import Callable

import pytest

from heedful.services.gateway import prompt
from heedful.services.gateway.backend import Backend
from heedful.services.gateway.config import GatewayConfig
from heedful.services.gateway.embedded import BACKGROUND_NICE, URGENT_NICE, EmbeddedServer, may_lower_nice
from heedful.services.gateway.prepared import Prepared
from heedful.services.gateway.responder import Responder, sentences
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.config import convert
from heedful.shared.errors import ConfigError
from heedful.shared.fallbacks import PHRASES

from .conftest import wait_for
from .fault_server import GOOD, OK_ANSWERS, FaultServer
from .samples import context, trigger

CONFIG = GatewayConfig()


def respond(endpoint: str, trig: m.Trigger, config: GatewayConfig = CONFIG, **kw) -> m.LLMResponse:
    async def go() -> m.LLMResponse:
        backend = Backend(endpoint)
        await backend.discover_model()
        try:
            return await Responder(config, backend).respond(trig, "marty-1", **kw)
        finally:
            await backend.aclose()

    return asyncio.run(go())


# the prompt -----------------------------------------------------------------

def test_grounded_prompt_has_the_four_parts_and_ungrounded_lacks_the_situation() -> None:
    trig = trigger("face_absent", quiz=context(accepted_answers=["12"]))
    grounded = prompt.build(trig, "grounded", ["Hello again, ready for more?"], CONFIG)
    ungrounded = prompt.build(trig, "ungrounded", ["Hello again, ready for more?"], CONFIG)
    system, user = grounded[0].content, grounded[1].content
    assert "children aged 7 to 14" in system and "5 and 35 words" in system and "Never give away the answer" in system
    assert "- face_detected: yes" in user and "- gaze_on_robot: 0.10" in user
    assert "Your last responses (do not repeat them):\n- Hello again, ready for more?" in user
    assert "Situation: The child's face cannot be seen any more." in user
    assert 'the current question is "What is 7 + 5?"' in user
    assert "Situation:" not in ungrounded[1].content
    assert 'the current question is "What is 7 + 5?"' in ungrounded[1].content
    for message in grounded + ungrounded:
        assert "12" not in message.content.replace("What is 7 + 5?", ""), "an accepted answer reached the prompt"


# the real model -------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("kind", m.TRIGGER_TYPES)
def test_real_model_gives_a_validated_response_or_a_logged_fallback(llm_server: str, kind: str) -> None:
    response = respond(llm_server, trigger(kind))
    temperatures = [a.temperature for a in response.attempts]
    assert temperatures == list(CONFIG.reply_temperatures[: len(temperatures)]), "temperatures out of order"
    assert response.total_sec <= CONFIG.deadline_for(kind) + 0.3
    assert response.model == "gemma-3-270m" and response.strategy == "fewshot_completion"
    assert response.prompt[0].content.endswith("Robot says:")
    if response.fallback_used:
        assert response.text in PHRASES[kind] and response.fallback_reason
        assert all(a.verdict != "ok" for a in response.attempts)
    else:
        assert response.attempts[-1].verdict == "ok" and response.text
        assert all(a.verdict != "ok" for a in response.attempts[:-1])


@pytest.mark.slow
def test_retries_follow_the_configured_temperatures_on_the_real_model(llm_server: str) -> None:
    # An 8-token limit truncates nearly every real output, so the retries run.
    config = GatewayConfig(max_tokens=8, deadline_sec=20)
    response = respond(llm_server, trigger("head_turned"), config)
    attempts = response.attempts
    assert [a.temperature for a in attempts] == list(config.reply_temperatures)[: len(attempts)]
    assert all(a.raw and a.verdict != "ok" for a in attempts[:-1]), "a retry followed an accepted output"
    assert len(attempts) == 3 or attempts[-1].verdict == "ok"
    assert response.fallback_used == (attempts[-1].verdict != "ok")


def test_an_embedded_server_writing_ahead_runs_below_one_writing_a_fired_reply(embedded_server: EmbeddedServer) -> None:
    """Issue 30: the server's threads are at the background nice while it writes a reply made ahead, at the urgent
    one for a fired trigger, and back at the urgent one as soon as the reply made ahead is wanted (its trigger fired)."""
    server, base = embedded_server, os.getpriority(os.PRIO_PROCESS, 0)
    assert server.process is not None
    pid = server.process.pid

    def nices() -> set[int]:
        return {os.getpriority(os.PRIO_PROCESS, int(tid)) for tid in os.listdir(f"/proc/{pid}/task")}

    allowed = may_lower_nice()
    if os.environ.get("CI") == "true":
        assert allowed, "CI runs the gateway where it may lower a nice value (root, or systemd's LimitNICE=)"
    server.follows_work = allowed
    seen: dict[str, set[int]] = {}
    wanted = asyncio.Event()

    def watch(name: str, then: asyncio.Event | None = None) -> Callable[[str], None]:
        def on_text(_text: str) -> None:
            if then is not None and not then.is_set():
                seen[name] = nices()
                then.set()  # the trigger fires: from the next piece on it is wanted
            else:
                seen.setdefault(name if then is None else "wanted", nices())
        return on_text

    async def run() -> None:
        backend = Backend(server.endpoint, processes=(server,))
        counting = "Counting slowly: one, two, three, four,"
        for name, kind in (("ahead", "prepared"), ("fired", "trigger")):
            await backend.complete([], text=counting, temperature=0.0, max_tokens=6, timeout=60, kind=kind, on_text=watch(name))
        await backend.complete([], text=counting, temperature=0.0, max_tokens=12, timeout=60, kind="prepared", wanted=wanted,
                               on_text=watch("ahead, then wanted", wanted))
        await backend.aclose()

    async def in_the_way() -> None:
        """A fired trigger waits for the slot a reply made ahead holds: that reply is raised to the urgent level."""
        backend = Backend(server.endpoint, processes=(server,))
        streaming, waits = asyncio.Event(), asyncio.Event()

        def on_text(_text: str) -> None:
            streaming.set()
            if waits.is_set():
                seen.setdefault("ahead, a trigger waiting", nices())

        async def ahead() -> None:
            async with backend.slots.hold("prepared", "table-1", time.monotonic() + 60):
                await backend.complete([], text="Counting on: five, six, seven,", temperature=0.0, max_tokens=12, timeout=60,
                                       kind="prepared", on_text=on_text)

        async def fired() -> None:
            async with backend.slots.hold("trigger", "table-2", time.monotonic() + 60):
                pass

        making = asyncio.create_task(ahead())
        await streaming.wait()
        seen["ahead, nothing waiting"] = nices()
        firing = asyncio.create_task(fired())
        await asyncio.sleep(0)  # it asks for the slot and waits
        waits.set()
        await asyncio.gather(making, firing)
        await backend.aclose()

    try:
        asyncio.run(run())
        asyncio.run(in_the_way())
    finally:
        server.working_on(True)
        server.follows_work = False
    urgent, background = min(19, base + URGENT_NICE), min(19, base + BACKGROUND_NICE)
    assert seen["fired"] == {urgent}
    assert seen["ahead"] == seen["ahead, then wanted"] == seen["ahead, nothing waiting"] == ({background} if allowed else {urgent})
    assert seen["wanted"] == {urgent}, "a reply made ahead stayed in the background after its trigger fired"
    assert seen["ahead, a trigger waiting"] == {urgent}, "a reply made ahead stayed in the background in a raised hand's way"


@pytest.mark.slow
def test_a_reply_made_ahead_looks_for_more_candidates_only_while_it_would_be_ready_in_time(llm_server: str) -> None:
    """Best of three for a prepared reply, but no candidate that would end after ``ready_by_sec``."""
    config = GatewayConfig(candidates=3, deadline_sec=60)

    def first_ok(response: m.LLMResponse) -> int:
        return next(i for i, a in enumerate(response.attempts) if a.verdict == "ok")

    # (a roomy deadline: on a loaded machine one attempt took 8 s, and a second needs twice the last one's time left)
    roomy = respond(llm_server, trigger("no_answer"), config, kind="prepared", record=False, deadline_sec=60, ready_by_sec=60)
    pressed = respond(llm_server, trigger("no_answer"), config, kind="prepared", record=False, deadline_sec=60, ready_by_sec=0.0)
    assert not (roomy.fallback_used and pressed.fallback_used), "the model passed nothing: the test proves nothing"
    if not roomy.fallback_used and first_ok(roomy) < len(config.reply_temperatures) - 1:
        assert len(roomy.attempts) > first_ok(roomy) + 1, "time to spare, but no second candidate"
    if not pressed.fallback_used:
        assert len(pressed.attempts) == first_ok(pressed) + 1, "a candidate after the first that passed, with no time for it"


# faults ---------------------------------------------------------------------

def test_the_candidate_said_is_marked_when_a_later_one_was_refused() -> None:
    """Best of three: the first passes, the two looked for after it are refused; the record shows which was said."""
    server = FaultServer()
    server.script = ["ok", "answer", "answer"]
    try:
        response = respond(server.endpoint, trigger("no_answer", quiz=context(accepted_answers=["12"])),
                           GatewayConfig(candidates=3, reply_temperatures=(0.5, 0.8, 1.1), deadline_sec=30), kind="prepared",
                           record=False, ready_by_sec=30)
    finally:
        server.close()
    assert not response.fallback_used and response.text == response.attempts[0].raw.strip()
    assert [a.verdict for a in response.attempts] == ["ok", "gives_answer", "gives_answer"]
    assert [a.chosen for a in response.attempts] == [True, False, False]


@pytest.mark.parametrize(
    ("mode", "verdict"),
    [("stall", "timeout"), ("http500", "backend_error"), ("garbage", "bad_response"),
     ("long", "too_long"), ("field_name", "field_name"), ("answer", "gives_answer")],
)
def test_each_fault_ends_in_a_fallback_within_the_deadline(mode: str, verdict: str) -> None:
    server = FaultServer(mode)
    try:
        started = time.monotonic()
        response = respond(server.endpoint, trigger("no_answer", quiz=context(accepted_answers=["12"])))
        elapsed = time.monotonic() - started
    finally:
        server.close()
    assert response.fallback_used and response.text in PHRASES["no_answer"]
    # From the trigger's arrival (building the responder, which reads and checks the voice file, comes before).
    assert response.total_sec <= CONFIG.deadline_sec + 0.5 and elapsed <= CONFIG.deadline_sec + 3.0
    assert response.attempts and all(a.verdict == verdict for a in response.attempts), [a.verdict for a in response.attempts]
    if mode != "stall":
        assert [a.temperature for a in response.attempts] == list(CONFIG.reply_temperatures)


def test_gateway_survives_its_backend_going_away_and_coming_back() -> None:
    server = FaultServer("ok")
    port = server.port

    async def go() -> list[m.LLMResponse]:
        backend = Backend(server.endpoint)
        responder = Responder(CONFIG, backend)
        out = [await responder.respond(trigger("head_turned", id="t-1"), "marty-1")]
        server.close()
        out.append(await responder.respond(trigger("head_turned", id="t-2"), "marty-1"))
        revived = FaultServer("ok", port=port)
        try:
            out.append(await responder.respond(trigger("hand_raised", id="t-3"), "marty-1"))
        finally:
            revived.close()
            await backend.aclose()
        return out

    before, gone, back = asyncio.run(go())
    assert not before.fallback_used
    assert gone.fallback_used and {a.verdict for a in gone.attempts} == {"backend_error"}
    assert not back.fallback_used and back.text in OK_ANSWERS


def test_a_type_with_its_own_shorter_deadline_falls_back_at_it_and_the_others_wait_the_whole_one() -> None:
    """Issue 30: a host may answer a raised hand sooner (gateway.deadlines): its fallback line at 1.5 s, not the
    model's after 2 s of silence; a trigger without a deadline of its own still gives the model the whole one."""
    model = FaultServer("slow")
    model.slow_sec = 2.0  # a model busy with other robots' work: its good reply comes after 2 s
    config = convert({"deadlines": {"hand_raised": 1.5, "head_turned": 1.5}}, GatewayConfig, "gateway")

    async def go() -> list[m.LLMResponse]:
        backend = Backend(model.endpoint)
        responder = Responder(config, backend)
        out = [await responder.respond(trigger(kind), f"marty-{n}") for n, kind in enumerate(("hand_raised", "head_turned", "no_answer"))]
        await backend.aclose()
        return out

    try:
        hand, head, nudge = asyncio.run(go())
    finally:
        model.close()
    assert config.deadline_for("hand_raised") == config.deadline_for("head_turned") == 1.5
    assert config.deadline_for("no_answer") == config.deadline_sec == 3.0
    for fired in (hand, head):
        assert fired.fallback_used and fired.text  # something fitting to say, at its deadline
        assert 1.4 <= fired.total_sec <= 1.5 + 0.3
    assert not nudge.fallback_used and nudge.text in OK_ANSWERS and nudge.total_sec >= 2.0
    assert all(CONFIG.deadline_for(kind) == CONFIG.deadline_sec for kind in m.TRIGGER_TYPES)  # by default: one deadline
    for bad, field in (({"hand_up": 1.0}, "gateway.deadlines.hand_up"), ({"hand_raised": 0}, "gateway.deadlines.hand_raised")):
        with pytest.raises(ConfigError, match=field):
            convert({"deadlines": bad}, GatewayConfig, "gateway")
    assert convert({"deadline_sec": 1.0, "deadlines": {"hand_raised": 2.0}}, GatewayConfig, "gateway").deadline_for("hand_raised") == 1.0


def test_a_slow_robot_never_holds_up_another() -> None:
    stalling, fine = FaultServer("stall"), FaultServer("ok")

    async def go() -> tuple[float, float]:
        slow_backend, fast_backend = Backend(stalling.endpoint), Backend(fine.endpoint)
        slow, fast = Responder(CONFIG, slow_backend), Responder(CONFIG, fast_backend)
        started = time.monotonic()
        slow_task = asyncio.create_task(slow.respond(trigger(), "marty-1"))
        await fast.respond(trigger(), "marty-2")
        fast_done = time.monotonic() - started
        await slow_task
        await slow_backend.aclose()
        await fast_backend.aclose()
        return fast_done, time.monotonic() - started

    try:
        fast_done, slow_done = asyncio.run(go())
    finally:
        stalling.close()
        fine.close()
    assert fast_done < 1.0 < slow_done


# the service ----------------------------------------------------------------

@pytest.mark.slow
def test_gateway_process_with_no_configuration_answers_triggers(router, open_peer, spawn) -> None:
    gateway = spawn("gateway", "--connect", router, "--robot-id", "gpu-host")
    gateway.wait_stderr("gateway serving every robot", timeout=120)
    bus = Bus(open_peer(), "engagement", "marty-1")
    other = Bus(open_peer(), "engagement", "marty-2")
    inbox: Inbox[Received] = Inbox()
    stray: Inbox[Received] = Inbox()
    bus.subscribe(topics.RESPONSE, inbox.put)
    other.subscribe(topics.RESPONSE, stray.put)
    triggers = bus.publisher(topics.TRIGGER)

    def answered() -> Received | None:
        triggers.put(trigger("hand_raised", id=f"t-{time.monotonic_ns()}"))
        deadline = time.monotonic() + 5
        while (item := inbox.get(max(0.0, deadline - time.monotonic()))) is not None:
            if not item.msg.partial:  # a streamed first sentence may come ahead of the whole reply
                return item
        return None

    first = wait_for(answered, timeout=30, what="a response from the gateway")
    assert first.key == topics.RESPONSE.key("marty-1")
    assert first.msg.robot_id == "marty-1" and first.msg.backend_id == "llama.cpp-embedded"
    # A model reply: the last attempt passed, or its first sentence was said before the attempt failed (marked chosen).
    assert first.msg.fallback_used or first.msg.attempts[-1].verdict == "ok" or first.msg.attempts[-1].chosen
    assert stray.get(0.5) is None, "a response reached another robot"
    # A stop lets the answers under way finish (up to the deadline each), then exits cleanly.
    assert gateway.stop(timeout=CONFIG.deadline_sec + 10) == 0


def test_requests_queue_for_a_single_stream_backend_and_still_meet_the_deadline() -> None:
    server = FaultServer("stall")

    async def go() -> list[m.LLMResponse]:
        backend = Backend(server.endpoint)
        responder = Responder(CONFIG, backend)  # no endpoint configured: one request in flight at a time
        try:
            return list(
                await asyncio.gather(responder.respond(trigger(id="t-a"), "marty-1"), responder.respond(trigger(id="t-b"), "marty-2"))
            )
        finally:
            await backend.aclose()

    try:
        started = time.monotonic()
        first, second = asyncio.run(go())
        elapsed = time.monotonic() - started
    finally:
        server.close()
    limit = CONFIG.deadline_for(first.trigger_type)
    assert max(first.total_sec, second.total_sec) <= limit + 0.5 and elapsed <= limit + 3.0
    assert first.fallback_used and second.fallback_used
    assert max(first.queued_sec, second.queued_sec) >= limit - 0.5
    assert "deadline" in {first.fallback_reason, second.fallback_reason}


def _model_servers() -> set[int]:
    """Pids of this process's llama.cpp server children, read from /proc."""
    import os
    from pathlib import Path

    found = set()
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
            command = (stat.parent / "cmdline").read_bytes()
        except (OSError, ValueError, IndexError):
            continue
        if ppid == os.getpid() and b"llama_cpp.server" in command:
            found.add(int(stat.parent.name))
    return found


@pytest.mark.slow
def test_a_config_error_after_the_model_servers_started_stops_them_all(open_peer, tmp_path) -> None:
    """The embedded servers (the main one, one per ``own_server`` type) start before the voice file is read;
    the file's error stops them all (one ExitStack)."""
    import threading

    from heedful.services.gateway.serve import run
    from heedful.shared.errors import ConfigError

    before = _model_servers()
    started: list[int] = []

    def watch() -> None:  # sees the servers while they run, so the test shows they did start
        while not stopped.is_set():
            started.extend(_model_servers() - before - set(started))
            stopped.wait(0.05)

    stopped = threading.Event()
    watcher = threading.Thread(target=watch, daemon=True)
    watcher.start()
    bus = Bus(open_peer(), "gateway", "gw-config-test")
    try:
        with pytest.raises(ConfigError, match="no such voice file"):
            run(GatewayConfig(voice=str(tmp_path / "missing.toml")), bus, threading.Event())
    finally:
        stopped.set()
        watcher.join()
    want = 1 + len(dict.fromkeys(GatewayConfig().own_server))
    assert len(started) == want, f"the main server and those of {GatewayConfig().own_server} should have started first"
    assert not _model_servers() - before, "a model server was left running"


def test_a_gateway_whose_model_server_is_dead_says_so_on_the_bus_and_is_ready_once_it_answers(router, open_peer, spawn) -> None:
    from heedful.shared.bus import free_port

    port = free_port()
    gateway = spawn("gateway", "--connect", router, "--robot-id", "gpu-host", "--endpoint", f"http://127.0.0.1:{port}/v1")
    watcher = Bus(open_peer(), "monitor", "laptop", alive=False)
    status: Inbox[Received] = Inbox()
    watcher.subscribe(topics.GATEWAY_STATUS, status.put, robot_id="gpu-host")

    def latest(state: str, up: bool) -> Received | None:
        item = status.get(0.5)
        return item if item is not None and item.msg.state == state and item.msg.backends[0].up == up else None

    # The process loads the checker's embedding model first: slow on a loaded machine.
    down = wait_for(lambda: latest("starting", False), timeout=120, what="a status saying the model server is down")
    assert down.msg.gateway_id == "gpu-host" and down.msg.backends[0].detail
    gateway.wait_stderr("does not answer", timeout=10)
    assert not any("ready" in line for line in gateway.stderr), "ready with a dead model server"
    revived = FaultServer("ok", port=port)
    try:
        wait_for(lambda: latest("serving", True), timeout=60, what="a status saying the model server answers")
        gateway.wait_stderr("gateway ready", timeout=10)
        revived.close()
        wait_for(lambda: latest("degraded", False), timeout=20, what="a status saying the model server went away")
    finally:
        revived.close()
    assert gateway.stop(timeout=10) == 0


def _hand_made_ahead(server: FaultServer, config: GatewayConfig, *, fires_in: float, wait: float,
                     said_since: Callable[[Prepared, str], None] | None = None) -> tuple[list[m.PreparedReply], m.LLMResponse | None]:
    """A raised hand announced as anticipated (firing in ``fires_in``), its reply made ahead on ``server``, then the hand
    fired and its prepared reply taken (waiting up to ``wait``): what was made ahead, and what was taken.
    ``said_since`` says something to the robot between the making and the taking."""

    async def go() -> tuple[list[m.PreparedReply], m.LLMResponse | None]:
        backend = Backend(server.endpoint)
        await backend.discover_model()
        ready: list[m.PreparedReply] = []
        prepared = Prepared(Responder(config, backend), on_ready=lambda _robot, reply: ready.append(reply))
        now = time.time()
        hand = m.PendingTrigger(id="t-hand", robot_id="marty-1", type="hand_raised", observation=trigger().observation, quiz=context(),
                                fires_at=now + fires_in, t=now, anticipated=True)
        try:
            prepared.announce(hand, "marty-1")
            deadline = time.monotonic() + 30
            while not ready and time.monotonic() < deadline:
                await asyncio.sleep(0.05)
            if ready and said_since is not None:
                said_since(prepared, ready[0].text)
            fired = trigger("hand_raised", id="t-fired", observation=trigger().observation, quiz=context(), pending_id="t-hand")
            return ready, (await prepared.take(fired, "marty-1", wait=wait, received=time.time())).reply
        finally:
            await backend.aclose()

    return asyncio.run(go())


def test_an_anticipated_reply_that_came_out_a_fallback_is_made_again_and_a_fired_hand_takes_it() -> None:
    """Issue 25: a hand is announced while the question is open, maybe long before it goes up; a reply made
    ahead that came out a fallback is made again rather than afresh when the hand goes up."""
    server = FaultServer("field_name")  # every output names a sensor field: refused, then a fallback
    server.ok_after = len(CONFIG.reply_temperatures)  # the first making's attempts, one per temperature; then good replies

    try:
        ready, taken = _hand_made_ahead(server, GatewayConfig(strategy="fewshot_chat"), fires_in=1.0, wait=1.0)
    finally:
        server.close()
    assert [r.pending_id for r in ready] == ["t-hand"] and ready[0].text in OK_ANSWERS
    assert taken is not None and taken.prepared and taken.text == ready[0].text


def test_a_fired_trigger_that_gives_up_on_its_reply_still_being_made_counts_that_wait_as_the_models() -> None:
    """Issue 30: a hand raised while its reply is made ahead waits for it; when it is not ready in time a fresh
    one is made, and the wait is handed on (``Taken.waited_sec``) for that reply's record, apart from its own time."""
    server = FaultServer("slow")
    server.slow_sec = 3.0

    async def go() -> tuple[float, float, object]:
        backend = Backend(server.endpoint)
        await backend.discover_model()
        prepared = Prepared(Responder(GatewayConfig(strategy="fewshot_chat", deadline_sec=10), backend))
        now = time.time()
        hand = m.PendingTrigger(id="t-hand", robot_id="marty-1", type="hand_raised", observation=trigger().observation, quiz=context(),
                                fires_at=now + 20.0, t=now, anticipated=True)
        try:
            prepared.announce(hand, "marty-1")
            deadline = time.monotonic() + 10
            while not server.requests and time.monotonic() < deadline:  # the preparation is in the model
                await asyncio.sleep(0.02)
            fired = trigger("hand_raised", id="t-fired", observation=trigger().observation, quiz=context(), pending_id="t-hand")
            started = time.monotonic()
            taken = await prepared.take(fired, "marty-1", wait=0.6, received=time.time())
            return taken.waited_sec, time.monotonic() - started, taken.reply
        finally:
            await backend.aclose()

    try:
        waited, took, reply = asyncio.run(go())
    finally:
        server.close()
    assert reply is None, "a reply 3 s from ready was not given up on at 0.6 s"
    assert 0.5 <= waited <= took, (waited, took)


def test_best_of_several_says_a_reply_that_is_no_near_copy_and_tries_again_while_every_one_is() -> None:
    """Issue 26: the small base model copies its few-shot examples. Of candidates that pass, one that is no
    near-copy of a voice-file example (the report's rule) is said; while every one is, more are asked for."""
    from heedful.services.tools.report.story import near_copy
    from heedful.shared.voice import builtin

    examples = builtin()
    config = GatewayConfig(strategy="fewshot_chat", candidates=3, deadline_sec=30)
    server = FaultServer()
    try:
        server.script = ["copy", "copy", "copy", "ok"]
        again = respond(server.endpoint, trigger("no_answer"), config, kind="prepared", record=False, ready_by_sec=30)
        server.requests.clear()
        server.script = ["copy", "ok", "copy"]
        fresh = respond(server.endpoint, trigger("no_answer"), config, kind="prepared", record=False, ready_by_sec=30)
        server.requests.clear()
        server.script = ["copy"]
        fired = respond(server.endpoint, trigger("no_answer"), config, deadline_sec=30)
    finally:
        server.close()
    assert [a.verdict for a in again.attempts] == ["ok"] * 4, [(a.verdict, a.raw) for a in again.attempts]
    assert [near_copy(a.raw.strip(), examples) for a in again.attempts] == [True, True, True, False]
    assert again.text == again.attempts[3].raw.strip() and again.attempts[3].chosen
    assert len(fresh.attempts) == 3, "a fresh candidate passed: no try beyond the temperatures"
    assert fresh.text == fresh.attempts[1].raw.strip() and not near_copy(fresh.text, examples)
    # A fired trigger takes the first that passes (one candidate): a copy is said rather than waited past.
    assert len(fired.attempts) == 1 and not fired.fallback_used and near_copy(fired.text, examples)


def test_of_several_candidates_one_that_says_no_sentence_said_already_this_session_is_said() -> None:
    """Issue 26: no sentence is said twice in one session while another fitting one is at hand. Two candidates
    pass; the one with a sentence the robot said earlier this session (in another reply) gives way to the other,
    which ranks within ``FRESH_MARGIN`` of it, either way round; no more candidates are asked for on its account."""
    config = GatewayConfig(strategy="fewshot_chat", candidates=2, deadline_sec=30)
    server = FaultServer()
    first, second = GOOD["no_answer"][0], GOOD["no_answer"][1]  # the server's first and second candidates, no near-copies
    quiet = trigger("no_answer")

    async def go(said_before: str) -> m.LLMResponse:
        server.requests.clear()
        backend = Backend(server.endpoint)
        await backend.discover_model()
        try:
            responder = Responder(config, backend)
            responder.remember("marty-1", said_before, quiet.quiz)
            return await responder.respond(quiet, "marty-1", kind="prepared", record=False, ready_by_sec=30)
        finally:
            await backend.aclose()

    try:
        # Each time, an earlier reply ended with the last sentence of one candidate.
        after_first = asyncio.run(go("Well done on the last one. " + first.split(". ", 1)[1]))
        after_second = asyncio.run(go("Good thinking. " + second.split(". ", 1)[1]))
    finally:
        server.close()
    for made in (after_first, after_second):
        assert [a.verdict for a in made.attempts] == ["ok", "ok"], [(a.verdict, a.raw) for a in made.attempts]
    assert (after_first.text, after_second.text) == (second, first)


def test_when_every_candidate_is_a_near_copy_one_that_repeats_no_sentence_said_this_session_is_said() -> None:
    """Issue 26: no sentence is said twice in one session while another fitting one is at hand, also when every
    passing candidate is a near-copy of an example (a demo said "Go ahead, I am listening." to both raised hands,
    though "... Go ahead, I am all ears." had passed too); with every candidate repeating, the best is said."""
    from heedful.services.gateway.attempts import Judged, pick

    again = Judged("ok", text="I see you want to say something. Go ahead, I am listening.", rank=0.9, copy=True, repeats=True)
    other = Judged("ok", text="I see you want to say something. Go ahead, I am all ears.", rank=0.5, copy=True)
    assert pick([(again, 0), (other, 1)])[0] is other
    assert pick([(other, 1), (again, 0)])[0] is other
    worse = Judged("ok", text="Go ahead, I am listening.", rank=0.4, copy=True, repeats=True)
    assert pick([(worse, 1), (again, 0)])[0] is again, "with every candidate repeating, the best is said"
    fresh = Judged("ok", text="Your hand is up! What would you like to ask?", rank=0.85)
    assert pick([(again, 0), (other, 1), (fresh, 2)])[0] is fresh


def test_work_of_a_robot_s_session_before_never_empties_the_record_of_the_one_going_on() -> None:
    """Issue 26: what was said this session stays known while work of the robot's session before (a reply made
    ahead then, resumed after a restart) is checked; that work reads the old session's record."""
    from heedful.services.gateway.responder import SaidThisSession

    said = SaidThisSession()
    old, new = context(session_id="s-old"), context(session_id="s-new")
    line = "Have another look at the question. Take your time."
    said.add("marty-1", old, "Well done, that was quick.")
    said.add("marty-1", new, line)
    assert said.said("marty-1", new, line) and not said.said("marty-1", new, "Well done, that was quick.")
    assert said.said("marty-1", old, "Well done, that was quick.") and not said.said("marty-1", old, line)
    assert said.said("marty-1", new, line)  # the old session's check left the new one's record as it was
    assert said.repeats_a_sentence("marty-1", None, "Good try. Take your time.")  # no session named: the one going on
    assert not said.said("marty-2", new, line)


def test_a_reply_made_ahead_whose_trigger_fires_stops_looking_for_more_candidates() -> None:
    """Issue 30: a hand raised while its reply is still being made ahead (best of three) takes the first
    candidate that passed; the one being written is dropped, not waited for."""
    server = FaultServer("slow")
    server.slow_sec = 2.0  # each candidate takes 2 s

    async def go() -> m.LLMResponse | None:
        backend = Backend(server.endpoint)
        await backend.discover_model()
        prepared = Prepared(Responder(GatewayConfig(strategy="fewshot_chat", candidates=3, deadline_sec=10), backend))
        now = time.time()
        hand = m.PendingTrigger(id="t-hand", robot_id="marty-1", type="hand_raised", observation=trigger().observation, quiz=context(),
                                fires_at=now + 20.0, t=now, anticipated=True)
        try:
            prepared.announce(hand, "marty-1")
            deadline = time.monotonic() + 30
            while len(server.requests) < 2 and time.monotonic() < deadline:  # the first passed; the second is being written
                await asyncio.sleep(0.02)
            assert len(server.requests) == 2, "the preparation never asked for a second candidate"
            fired = trigger("hand_raised", id="t-fired", observation=trigger().observation, quiz=context(), pending_id="t-hand")
            return (await prepared.take(fired, "marty-1", wait=8.0, received=time.time())).reply
        finally:
            await backend.aclose()

    try:
        taken = asyncio.run(go())
    finally:
        server.close()
    assert taken is not None and taken.prepared and taken.text in OK_ANSWERS
    assert [a.verdict for a in taken.attempts] == ["ok"], [a.verdict for a in taken.attempts]


def test_a_reply_made_ahead_that_now_repeats_a_sentence_said_since_gives_way_to_another_of_its_candidates() -> None:
    """Issue 26: no sentence said twice in a session while another fitting one is at hand. A reply made ahead is
    checked for repeats when it is made; a sentence said after that (to the hand before) is looked for when it is
    taken, and another passing candidate of the same making is said instead (a demo said "Go ahead, I am listening."
    to two raised hands)."""
    server = FaultServer("ok")  # three good hand replies, in turn

    def said_since(prepared: Prepared, text: str) -> None:  # to the robot: a reply ending with the prepared one's last sentence
        prepared.responder.remember("marty-1", f"Well done for asking. {sentences(text)[-1]}", context())

    try:
        ready, taken = _hand_made_ahead(server, GatewayConfig(strategy="fewshot_chat", candidates=3, deadline_sec=10), fires_in=20.0,
                                        wait=8.0, said_since=said_since)
    finally:
        server.close()
    assert len(server.requests) >= 2, "the preparation made one candidate only"
    assert taken is not None and taken.prepared and taken.text in OK_ANSWERS
    assert sentences(ready[0].text)[-1] not in taken.text, taken.text
    assert sum(a.chosen for a in taken.attempts) == 1, [(a.verdict, a.chosen) for a in taken.attempts]


def test_a_reply_made_ahead_looks_for_no_more_candidates_while_other_work_waits_for_the_model() -> None:
    """Issue 30: best of three is a luxury; another robot's trigger waiting for the one slot is not."""
    server = FaultServer("slow")
    server.slow_sec = 1.0

    async def go() -> tuple[m.LLMResponse, m.LLMResponse]:
        backend = Backend(server.endpoint)
        await backend.discover_model()
        responder = Responder(GatewayConfig(strategy="fewshot_chat", candidates=3, deadline_sec=10), backend)
        try:
            ahead = asyncio.create_task(responder.respond(trigger("no_answer", id="t-ahead"), "marty-1", kind="prepared", record=False,
                                                          deadline_sec=20, ready_by_sec=20))
            while not server.requests:  # the preparation holds the slot
                await asyncio.sleep(0.02)
            fired = await responder.respond(trigger("head_turned", id="t-fired", robot_id="marty-2"), "marty-2", deadline_sec=10)
            return await ahead, fired
        finally:
            await backend.aclose()

    try:
        ahead, fired = asyncio.run(go())
    finally:
        server.close()
    assert not fired.fallback_used and fired.queued_sec > 0.5, "the fired trigger did not wait for the preparation's slot"
    assert [a.verdict for a in ahead.attempts] == ["ok"], [a.verdict for a in ahead.attempts]
