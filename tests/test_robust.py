"""One bad message never stops a service (issue 17, items 5 to 7): the contract
says what the services need, handlers survive, what grows is bounded, and the
gateway is fair between robots."""

from __future__ import annotations

import json
import time
import tracemalloc
from pathlib import Path

import msgspec
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from heedful.services.logger.recorder import Recorder
from heedful.services.marty.actions import GestureServer
from heedful.services.marty.driver import SimDriver
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.fallbacks import Fallbacks
from heedful.shared.messages._base import SESSION_ID_PATTERN
from heedful.shared.sessions import SessionStore

from .conftest import wait_for
from .fault_server import FaultServer
from .samples import T0, context, observation, trigger

ENCODE = msgspec.msgpack.encode


def refused(topic: topics.Topic, value: object) -> bool:
    """Whether ``topic``'s decoder refuses ``value`` (a dict, encoded as the wire would carry it)."""
    try:
        topic.decoder.decode(ENCODE(value))
    except msgspec.ValidationError:
        return True
    return False


def as_dict(msg: m.Message) -> dict:
    return msgspec.to_builtins(msg)


# 5. the contract --------------------------------------------------------------

@pytest.mark.parametrize("field, value", [
    ("no_movement_sec", float("inf")), ("window_end", float("inf")), ("window_start", float("nan")),
    ("head_yaw_deg", float("-inf")), ("frames", 10**15),
])
def test_the_contract_refuses_non_finite_and_unbounded_numbers(field, value) -> None:
    bad = as_dict(observation()) | {field: value}
    assert refused(topics.OBSERVATION, bad), f"{field}={value} passed the contract"


def test_the_contract_bounds_every_float_the_services_compute_with() -> None:
    answer = {"message": "quiz.answer", "session_id": "s-1f3a", "question_id": "q-1", "text": "x", "source": "speech",
              "kind": "number", "value": float("inf"), "t": T0}
    assert refused(topics.ANSWER, answer)
    attempt = {"number": 1, "temperature": float("inf"), "raw": "", "verdict": "ok", "elapsed_sec": 0.1}
    response = {"message": "llm.response", "id": "r-1", "trigger_id": "t-1", "robot_id": "marty-1", "trigger_type": "hand_raised",
                "mode": "grounded", "text": "Hi!", "fallback_used": False, "attempts": [attempt], "backend_id": "b", "model": "m",
                "received_at": T0, "total_sec": 0.5, "backend_sec": 0.4, "t": T0}
    assert refused(topics.RESPONSE, response)
    assert refused(topics.QUIZ_CONTEXT, as_dict(context()) | {"t": float("inf")})
    assert refused(topics.TRIGGER, as_dict(trigger()) | {"t": 1e300})


def test_the_contract_bounds_every_string_list_and_dict() -> None:
    assert refused(topics.RESPONSE, {**as_dict(m.LLMResponse(
        id="r-1", trigger_id="t-1", robot_id="marty-1", trigger_type="hand_raised", mode="grounded", text="Hi!", fallback_used=False,
        backend_id="b", model="m", received_at=T0, total_sec=0.5, backend_sec=0.4, t=T0)),
        "prompt": [{"role": "user", "content": "x" * 100_000}]})
    assert refused(topics.QUIZ_CONTEXT, as_dict(context()) | {"accepted_answers": ["12"] * 10_000})
    assert refused(topics.QUIZ_CONTEXT, as_dict(context()) | {"topic": "x" * 10_000})
    assert refused(topics.GESTURE_CANCEL, {"message": "robot.cancel", "goal_id": "g" * 10_000, "t": T0})
    info = as_dict(m.ServiceInfo(service="x", robot_id="marty-1", version="1", pid=1, started_at=T0, t=T0))
    decoder = msgspec.msgpack.Decoder(m.ServiceInfo)
    with pytest.raises(msgspec.ValidationError):
        decoder.decode(ENCODE(info | {"counters": {f"c{i}": i for i in range(5000)}}))


#: Ids the contract must refuse: each once reached the logger's store and killed it.
ODD_SESSION_IDS = ["marty.1", "s-../../etc", "S-ABCDEF", "s-zzzzzz", "s-" + "0" * 40, "s-abcd\n", "s-ab/cd", ""]


def session_started(session_id: str) -> dict:
    return {"message": "session.started", "session_id": session_id, "bank": "maths", "t": T0}


@pytest.mark.parametrize("session_id", ODD_SESSION_IDS)
def test_an_odd_session_id_is_refused_by_the_contract_and_by_the_store(session_id, tmp_path) -> None:
    assert refused(topics.SESSION_STARTED, session_started(session_id)), f"the contract let {session_id!r} through"
    with pytest.raises(ValueError):
        SessionStore(tmp_path).folder(session_id)


#: Ids that look like what the contract allows, and some that almost do: every one the contract accepts is checked by the store.
SESSION_ID_LIKE = st.one_of(
    st.from_regex(SESSION_ID_PATTERN),
    st.from_regex(r"\As-[0-9a-fA-F./\\\n_-]{0,36}\Z"),
    st.text(alphabet="s-0123456789abcdef\n./", max_size=36),
)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(session_id=SESSION_ID_LIKE)
def test_a_session_id_the_contract_accepts_is_a_plain_folder_of_the_store(session_id, tmp_path) -> None:
    # Once a robot could kill a classroom's logger with an id the store refused.
    if refused(topics.SESSION_STARTED, session_started(session_id)):
        return
    store = SessionStore(tmp_path)
    folder = store.folder(session_id)  # raises if the store refuses what the contract let through
    assert folder.parent == store.root and folder.name == session_id and session_id.isprintable(), repr(session_id)




def test_the_store_check_ran_on_ids_the_contract_accepts(tmp_path) -> None:
    """The property above must not pass by refusing everything: real ids, and the shortest and longest, reach the store."""
    from heedful.quiz.bank import builtin
    from heedful.quiz.engine import QuizEngine
    from heedful.services.quiz.flow import QuizConfig, QuizFlow

    made = [QuizFlow(QuizEngine(builtin()), QuizConfig()).session_id for _ in range(5)]
    for session_id in [*made, "s-0000", "s-" + "f" * 32]:
        assert not refused(topics.SESSION_STARTED, session_started(session_id)), f"the contract refused a real id {session_id!r}"
        assert SessionStore(tmp_path).folder(session_id).name == session_id


@pytest.mark.parametrize("robot_id", ["Marty-1", "marty/2", "marty*", "a" * 70, "marty.1"])
def test_a_robot_id_the_contract_accepts_is_a_valid_key_chunk(robot_id) -> None:
    assert refused(topics.TRIGGER, as_dict(trigger()) | {"robot_id": robot_id})


def test_a_message_that_makes_the_quiz_fail_is_reported_and_the_quiz_goes_on(router, open_peer, spawn) -> None:
    bus = Bus(open_peer(), "tester", "marty-1")
    said: Inbox[Received] = Inbox()
    contexts: Inbox[Received] = Inbox()
    bus.subscribe(topics.QUIZ_SAY, said.put)
    bus.subscribe(topics.QUIZ_CONTEXT, contexts.put)
    quiz = spawn("quiz", "--connect", router, "--robot-id", "marty-1", "--seed", "3")
    question = said.get(30)
    assert question is not None, quiz.stderr[-20:]
    transcripts = bus.publisher(topics.TRANSCRIPT)
    # Well-typed, and once enough to kill the quiz (OverflowError in the number parser).
    transcripts.put(m.Transcript(text="9" * 400, confidence=0.9, start=T0, end=T0 + 1, engine="test", t=time.time()))
    transcripts.put(
        m.Transcript(text="1" * 400 + " point " + "5" * 400, confidence=0.9, start=T0, end=T0 + 1, engine="test", t=time.time())
    )
    time.sleep(0.5)
    assert quiz.proc.poll() is None, quiz.stderr[-20:]
    # ... and it still answers: a typed "I don't know" moves the quiz on.
    typed = bus.publisher(topics.TYPED_ANSWER)
    wait_for(lambda: typed.put(m.TypedAnswer(text="I don't know", t=time.time())) or any(
        isinstance(i.msg, m.QuizContext) and i.msg.state == "feedback" for i in iter(lambda: contexts.get(0.2), None)),
        timeout=20, what="the quiz to take an answer after the bad transcripts")


def test_a_session_id_the_store_would_refuse_never_reaches_the_logger(tmp_path, router, open_peer, spawn, heedful_env) -> None:
    logger = spawn("logger", "--connect", router, "--robot-id", "marty-1")
    logger.wait_stderr("recording", timeout=20)
    raw = open_peer()
    time.sleep(0.5)
    raw.put(
        topics.SESSION_STARTED.key("marty-1"),
        ENCODE({"message": "session.started", "session_id": "marty.1", "bank": "b", "t": time.time()}),
    )
    bus = Bus(open_peer(), "tester", "marty-1")
    started = bus.publisher(topics.SESSION_STARTED)
    folder = Path(heedful_env["HEEDFUL_DATA"]) / "sessions" / "s-00aa11bb"
    wait_for(lambda: started.put(m.SessionStarted(session_id="s-00aa11bb", bank="b", t=time.time())) or folder.exists(),
             timeout=10, what="the logger to record a good session after a bad one")
    assert logger.proc.poll() is None, logger.stderr[-20:]


# 6. what grows is bounded -----------------------------------------------------

def test_marty_remembers_a_bounded_number_of_cancels() -> None:
    results: list[m.GestureResult] = []
    server = GestureServer(SimDriver(lambda status: None), {"nod": [{"do": "get_ready", "ms": 10}]}, allow_walking=False,
                           feedback=lambda f: None, result=results.append)
    try:
        for i in range(20_000):
            server.cancel(m.GestureCancel(goal_id=f"g-{i}", t=T0))
        assert len(server._cancel) <= 64  # noqa: SLF001 - the bound is the point
        for i in range(100):  # a flood of goals: a bounded queue, the rest rejected at once
            server.submit(m.GestureGoal(id=f"flood-{i}", gesture="nod", t=T0))
        assert server._goals.qsize() <= 16  # noqa: SLF001
        assert sum(r.outcome == "rejected" for r in results) >= 100 - 17
    finally:
        server.close()


def test_the_gateway_history_and_fallback_rotations_forget_the_oldest_robots() -> None:
    from heedful.services.gateway.responder import History

    history = History(3, robots=50)
    for i in range(10_000):
        history[f"robot-{i}"].append("Hello there, let us carry on!")
    assert len(history) == 50 and "robot-9999" in history
    fallbacks = Fallbacks()
    for i in range(20_000):
        fallbacks.next(f"robot-{i}", "hand_raised")
    assert len(fallbacks._bags) <= 5000 and len(fallbacks._last) <= 5000  # noqa: SLF001


def test_a_huge_message_is_logged_as_a_stub_and_the_ring_is_bounded(tmp_path) -> None:
    store = SessionStore(tmp_path)
    recorder = Recorder(store, pre_session_sec=1e6)
    key = topics.RESPONSE.key("marty-1")
    huge = m.LLMResponse(id="r-1", trigger_id="t-1", robot_id="marty-1", trigger_type="hand_raised", mode="grounded", text="Hi!",
                         fallback_used=False, backend_id="b", model="m", received_at=T0, total_sec=0.5, backend_sec=0.4, t=T0,
                         prompt=[m.ChatMessage(role="user", content="x" * 15_000)] * 60)
    line = msgspec.json.encode({"key": key, "at": T0, "msg": huge})
    assert len(line) > 800_000
    for i in range(3000):
        recorder.record(key, T0 + i * 1e-3, line, huge)
    assert sum(len(ring) for ring in recorder.ring.values()) <= 500
    assert max(len(line) for _, line in recorder.ring["marty-1"]) < 1000
    started = m.SessionStarted(session_id="s-0123abcd", bank="b", t=T0 + 3)
    recorder.record(topics.SESSION_STARTED.key("marty-1"), T0 + 3, msgspec.json.encode({"key": "k", "at": T0 + 3, "msg": started}), started)
    recorder.record(key, T0 + 4, line, huge)
    recorder.close()
    log = (store.folder("s-0123abcd") / "log.jsonl").read_bytes()
    assert len(log) < 600 * 1000, "the session log holds the huge message"
    stub = json.loads(log.splitlines()[-1])
    assert stub["msg"] == {"message": "llm.response", "truncated": True, "bytes": len(line)}


def test_finalising_a_long_session_streams_in_bounded_memory(tmp_path) -> None:
    store = SessionStore(tmp_path)
    folder = store.folder("s-00ff00ff")
    folder.mkdir(parents=True)
    (folder / "meta.json").write_text(json.dumps({"session_id": "s-00ff00ff", "robot_id": "marty-1", "bank": "b", "started_at": T0}))
    obs = msgspec.to_builtins(observation())
    with (folder / "log.jsonl").open("wb") as f:
        for i in range(40_000):
            key = topics.OBSERVATION.key("marty-1") if i % 2 else topics.TRANSCRIPT.key("marty-1")
            f.write(msgspec.json.encode({"key": key, "at": T0 + i, "msg": obs | {"note": "n" * 300}}) + b"\n")
    size = (folder / "log.jsonl").stat().st_size
    tracemalloc.start()
    try:
        path = store.finalise("s-00ff00ff", end_reason="finished")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    print(f"finalising a {size / 1e6:.1f} MB log peaked at {peak / 1e6:.2f} MB of Python memory")
    assert peak < size / 10, f"finalising held {peak / 1e6:.1f} MB for a {size / 1e6:.1f} MB log"
    from heedful.shared.sessions import SessionDocument

    document = msgspec.json.decode(path.read_bytes(), type=SessionDocument)
    assert document.counts["observations"] == 20_000 and len(document.observations) == 20_000
    assert document.end_reason == "finished" and document.ended_at == T0 + 39_999


# 7. fairness at the gateway ---------------------------------------------------

@pytest.fixture
def slow_backend():
    server = FaultServer("slow")
    try:
        yield server
    finally:
        server.close()


def test_one_robot_flooding_triggers_cannot_starve_another(tmp_path, slow_backend, router, open_peer, spawn) -> None:
    config = tmp_path / "host.toml"
    config.write_text("[gateway]\nmax_concurrent = 1\ndeadline_sec = 6.0\ndeadlines = { hand_raised = 6.0 }\n")
    slow_backend.slow_sec = 1.0  # one backend slot, one second an answer: 40 triggers would take 40 s
    gateway = spawn("gateway", "--connect", router, "--robot-id", "gpu-host", "--config", str(config), "--endpoint", slow_backend.endpoint)
    gateway.wait_stderr("gateway ready", timeout=30)
    flooder, other = Bus(open_peer(), "tester", "marty-1"), Bus(open_peer(), "tester", "marty-2")
    answered: Inbox[Received] = Inbox()
    other.subscribe(topics.RESPONSE, answered.put)
    time.sleep(0.5)
    flood = flooder.publisher(topics.TRIGGER)
    for i in range(40):
        flood.put(trigger("hand_raised", id=f"t-flood-{i}", robot_id="marty-1", t=time.time()))

    def triggers_in() -> int:
        for reply in flooder.session.get(topics.info_key("gpu-host", "gateway"), timeout=2):
            if reply.ok is not None:
                return msgspec.msgpack.decode(reply.ok.payload.to_bytes(), type=m.ServiceInfo).counters.get("received.trigger", 0)
        return 0

    wait_for(lambda: triggers_in() >= 20, timeout=5, what="marty-1's flood to reach the gateway")
    other.publisher(topics.TRIGGER).put(trigger("hand_raised", id="t-other", robot_id="marty-2", t=time.time()))
    response = answered.get(15)
    assert response is not None and response.msg.trigger_id == "t-other"
    print(f"marty-2's response after marty-1's 40 triggers: {response.msg.total_sec:.1f} s, fallback {response.msg.fallback_used}")
    assert not response.msg.fallback_used, f"marty-2 was starved: {response.msg.fallback_reason} after {response.msg.total_sec:.1f} s"


def test_a_query_answers_only_for_the_robot_of_its_key(router, open_peer, spawn) -> None:
    backend = FaultServer("ok")
    try:
        gateway = spawn("gateway", "--connect", router, "--robot-id", "gpu-host", "--endpoint", backend.endpoint)
        gateway.wait_stderr("gateway ready", timeout=30)
        session = open_peer()
        time.sleep(0.5)
        forged = m.ResponseRequest(id="r-1", robot_id="marty-1", trigger=trigger(robot_id="marty-1", t=time.time()), t=time.time())
        replies = list(session.get(topics.RESPONSE_REQUEST.key("marty-2"), payload=ENCODE(forged), timeout=10))
        assert replies and all(r.ok is None for r in replies), "marty-2's key answered for marty-1"
        own = list(session.get(topics.RESPONSE_REQUEST.key("marty-1"), payload=ENCODE(forged), timeout=10))
        assert own and own[0].ok is not None
        assert topics.RESPONSE.decoder.decode(own[0].ok.payload.to_bytes()).robot_id == "marty-1"
    finally:
        backend.close()
