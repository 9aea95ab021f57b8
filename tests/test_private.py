"""Private and locked down (issue 17, items 11 to 13): what a child said stays
out of the journal and inside the session's owner-only folder, deployments run
on real secrets with narrow access, and the tools that show bus text never
choke on it."""

from __future__ import annotations

import io
import json
import logging
import os
import stat
import time
from pathlib import Path

import msgspec
import numpy as np
import pytest
import zenoh
from rich.console import Console

from heedful.services.logger.recorder import Recorder
from heedful.services.tools.access.__main__ import main as access_main
from heedful.services.tools.access.__main__ import profile
from heedful.services.tools.monitor.dashboard import Dashboard
from heedful.services.tools.report.render import render
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Inbox, zenoh_config
from heedful.shared.errors import ConfigError
from heedful.shared.sessions import SessionStore

from .conftest import REPO, free_port, login, wait_for
from .samples import T0, observation, trigger

ENCODE = msgspec.msgpack.encode


def line(key: str, at: float, msg: m.Message) -> bytes:
    return msgspec.json.encode({"key": key, "at": at, "msg": msg})


def record(recorder: Recorder, topic: topics.Topic, at: float, msg: m.Message) -> None:
    key = topic.key("marty-1")
    recorder.record(key, at, line(key, at, msg), msg)


# 11. private ------------------------------------------------------------------

@pytest.mark.slow
def test_transcripts_and_the_robots_sentences_stay_out_of_the_journal_at_info(tmp_path, open_peer, caplog) -> None:
    from heedful.quiz.bank import resolve
    from heedful.quiz.engine import QuizEngine
    from heedful.services.quiz.flow import QuizConfig, QuizFlow
    from heedful.services.speech_in.__main__ import Listener
    from heedful.services.speech_in.config import SpeechInConfig
    from heedful.services.speech_in.recognizers import make_recognizer
    from heedful.services.speech_in.sources import to_16k
    from heedful.services.speech_in.vad import Utterance
    from heedful.services.speech_out.sinks import WavSink
    from heedful.services.speech_out.speaker import Speaker
    from heedful.services.speech_out.synth import PiperSynth
    from heedful.shared.bus import Bus

    caplog.set_level(logging.INFO)
    piper = PiperSynth("en_US-joe-medium")
    states: Inbox[m.SpeechState] = Inbox()
    speaker = Speaker(piper, WavSink(tmp_path, 20), states.put)
    speaker.say(m.SayRequest(id="say-1", text="Well done Ada, that was brilliant.", priority="feedback", t=time.time()))
    wait_for(lambda: (s := states.get(0.2)) is not None and s.state == "finished", timeout=30, what="the sentence to be said")
    speaker.close()

    listener = Listener(
        SpeechInConfig(engine="whisper"),
        make_recognizer("whisper", vosk_model="", whisper_model="faster-whisper-base", language="en"),
        Bus(open_peer(), "speech_in", "marty-1"),
    )
    audio = to_16k(np.concatenate(list(piper.chunks("My name is Sam and I live on Hill Street."))), piper.sample_rate)
    listener.recognise(Utterance(np.concatenate([np.zeros(8000, np.float32), audio, np.zeros(8000, np.float32)]), 0.0, 3.0), time.time())
    heard = listener.work  # noqa: F841 - the transcript went to the bus; what matters is the journal

    flow = QuizFlow(QuizEngine(resolve("maths-7-14"), seed=1), QuizConfig())
    question = next(msg for msg in flow.start(time.time()) if isinstance(msg, m.QuestionAsked))

    journal = "\n".join(r.getMessage() for r in caplog.records if r.levelno >= logging.INFO)
    assert "Ada" not in journal and "brilliant" not in journal
    assert "Sam" not in journal and "Hill Street" not in journal.title()
    assert question.text not in journal
    assert any("heard" in r.getMessage() for r in caplog.records), "speech-in said nothing at all of what it heard"


def test_session_folders_and_files_are_the_owners_only(tmp_path) -> None:
    old = os.umask(0o022)
    try:
        store = SessionStore(tmp_path / "sessions")
        recorder = Recorder(store)
        record(recorder, topics.SESSION_STARTED, T0, m.SessionStarted(session_id="s-5e55a0aa", bank="b", t=T0))
        record(
            recorder,
            topics.TRANSCRIPT,
            T0 + 1,
            m.Transcript(text="my name is Sam", confidence=0.9, start=T0, end=T0 + 1, engine="w", t=T0 + 1),
        )
        record(recorder, topics.SESSION_ENDED, T0 + 2, m.SessionEnded(session_id="s-5e55a0aa", reason="finished", t=T0 + 2))
        recorder.close()
    finally:
        os.umask(old)
    folder = store.folder("s-5e55a0aa")
    assert stat.S_IMODE(store.root.stat().st_mode) == 0o700
    assert stat.S_IMODE(folder.stat().st_mode) == 0o700
    for name in ("log.jsonl", "meta.json", "session.json"):
        assert stat.S_IMODE((folder / name).stat().st_mode) == 0o600, name


def test_the_units_keep_what_services_write_to_the_heedful_user() -> None:
    unit = (REPO / "deploy" / "systemd" / "heedful@.service").read_text().splitlines()
    assert "UMask=0077" in unit and "StateDirectoryMode=0700" in unit


def test_a_new_session_gets_nothing_from_before_the_pre_session_window(tmp_path) -> None:
    store = SessionStore(tmp_path)
    recorder = Recorder(store, pre_session_sec=10.0)
    old = m.Transcript(text="the last child's secret", confidence=0.9, start=T0, end=T0 + 1, engine="w", t=T0 + 1)
    record(recorder, topics.TRANSCRIPT, T0, old)
    record(recorder, topics.ENGAGEMENT_SAY, T0 + 1, m.SayRequest(id="say-old", text="Bye Ada!", priority="engagement", t=T0 + 1))
    # Nothing else arrives until the next session starts, long after.
    record(recorder, topics.SESSION_STARTED, T0 + 100, m.SessionStarted(session_id="s-0e0e0e0e", bank="b", t=T0 + 100))
    record(recorder, topics.SESSION_ENDED, T0 + 101, m.SessionEnded(session_id="s-0e0e0e0e", reason="finished", t=T0 + 101))
    # What came just before the next one (within the window) is kept.
    record(recorder, topics.OBSERVATION, T0 + 195, observation())
    record(recorder, topics.SESSION_STARTED, T0 + 200, m.SessionStarted(session_id="s-0f0f0f0f", bank="b", t=T0 + 200))
    recorder.close()
    assert [r["msg"]["message"] for r in store.records("s-0e0e0e0e")] == ["session.started", "session.ended"]
    assert [r["msg"]["message"] for r in store.records("s-0f0f0f0f")] == ["sensing.observation", "session.started"]


def test_voice_files_that_no_session_mentions_are_purged(tmp_path) -> None:
    store = SessionStore(tmp_path / "sessions")
    voice = tmp_path / "voice"
    voice.mkdir()
    recorder = Recorder(store)
    record(recorder, topics.SESSION_STARTED, time.time(), m.SessionStarted(session_id="s-1234abcd", bank="b", t=time.time()))
    record(
        recorder,
        topics.SPEECH_STATE,
        time.time(),
        m.SpeechState(say_id="say-kept", state="finished", priority="question", requested_at=T0, t=T0),
    )
    recorder.close()
    for name in ("say-kept", "say-orphan", "say-new-orphan"):
        (voice / f"{name}.wav").write_bytes(b"RIFF")
    hour_ago = time.time() - 7200
    for name in ("say-kept", "say-orphan"):
        os.utime(voice / f"{name}.wav", (hour_ago, hour_ago))
    assert store.purge(30, voice_dir=voice) == []
    # An orphan old enough goes; one just written (its session may not be logged yet) stays.
    assert sorted(p.stem for p in voice.iterdir()) == ["say-kept", "say-new-orphan"]


def test_the_demos_service_logs_go_with_the_session(tmp_path) -> None:
    from heedful.services.tools.demo.__main__ import keep_logs_with_session

    store = SessionStore(tmp_path / "sessions")
    run_dir = tmp_path / "demo" / "20260101-000000"
    run_dir.mkdir(parents=True)
    (run_dir / "speech_in.log").write_text("heard: my name is Sam\n")
    folder = store.folder("s-de30de30")
    folder.mkdir(parents=True)
    logs = keep_logs_with_session(run_dir, folder)
    assert (logs / "speech_in.log").exists() and not run_dir.exists()
    store.delete("s-de30de30")
    assert not any(tmp_path.rglob("*.log"))


# 12. locked down --------------------------------------------------------------

def test_access_writes_strong_random_logins_owner_only_and_they_work(tmp_path) -> None:
    out = tmp_path / "access"
    code = access_main(["--robots", "marty-1", "marty-2", "--out", str(out), "--no-tls", "--host", "127.0.0.1",
                        "--credentials", str(out / "credentials.txt")])
    assert code == 0
    assert stat.S_IMODE(out.stat().st_mode) == 0o700
    files = sorted(p.name for p in out.iterdir())
    assert files == ["credentials.txt", "gateway.json5", "laptop.json5", "marty-1.json5", "marty-2.json5", "router.json5"]
    assert all(stat.S_IMODE((out / name).stat().st_mode) == 0o600 for name in files)
    logins = dict(row.split(":", 1) for row in (out / "credentials.txt").read_text().splitlines())
    router_password = json.loads((out / "router.json5").read_text())["transport"]["auth"]["usrpwd"]["password"]
    secrets_ = [*logins.values(), router_password]
    assert len(set(secrets_)) == len(secrets_) and all(len(s) >= 32 for s in secrets_)
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    with zenoh.open(zenoh_config(out / "router.json5", listen=[endpoint])):
        with zenoh.open(zenoh_config(out / "marty-1.json5", connect=[endpoint])) as robot:
            assert robot.info.zid() is not None


def test_the_router_password_can_be_set(tmp_path) -> None:
    secret = tmp_path / "router-password"
    secret.write_text("a-long-router-password-of-our-own\n")
    assert access_main(["--robots", "marty-1", "--out", str(tmp_path / "a"), "--no-tls", "--router-password-file", str(secret)]) == 0
    config = json.loads((tmp_path / "a" / "router.json5").read_text())
    assert config["transport"]["auth"]["usrpwd"]["password"] == "a-long-router-password-of-our-own"
    secret.write_text("short\n")
    assert access_main(["--robots", "marty-1", "--out", str(tmp_path / "b"), "--no-tls", "--router-password-file", str(secret)]) == 2


def test_access_makes_tls_the_default() -> None:
    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"heedful-access-{os.getpid()}"
    assert access_main(["--robots", "marty-1", "--out", str(out)]) == 0
    router = json.loads((out / "router.json5").read_text())
    client = json.loads((out / "marty-1.json5").read_text())
    assert router["listen"]["endpoints"][0].startswith("tls/") and "tls" in router["transport"]["link"]
    assert client["connect"]["endpoints"][0].startswith("tls/") and client["transport"]["link"]["tls"]["root_ca_certificate"]
    for path in out.iterdir():
        path.unlink()
    out.rmdir()


@pytest.mark.parametrize("template", ["pi.json5", "gateway.json5", "laptop.json5"])
def test_a_placeholder_password_in_a_profile_is_refused_at_start(template, spawn) -> None:
    with pytest.raises(ConfigError, match="usrpwd.password"):
        zenoh_config(REPO / "deploy" / "zenoh" / template)
    service = spawn("engagement", "--zenoh-config", str(REPO / "deploy" / "zenoh" / template))
    assert service.proc.wait(timeout=30) == 2
    service.wait_stderr("placeholder", timeout=5)


def test_a_placeholder_in_the_routers_credentials_is_refused(tmp_path) -> None:
    credentials = tmp_path / "credentials.txt"
    credentials.write_text("marty-1:set-on-the-robot\n")
    config = profile(["marty-1"], listen=["tcp/127.0.0.1:0"], credentials=str(credentials), router_password="Kq3vZ8pLw2sN9dRt")
    (tmp_path / "router.json5").write_text(json.dumps(config))
    with pytest.raises(ConfigError, match="dictionary_file"):
        zenoh_config(tmp_path / "router.json5")


@pytest.fixture
def secured(tmp_path: Path):
    credentials = tmp_path / "credentials.txt"
    credentials.write_text("marty-1:pw-1\ngateway:pw-g\nlaptop:pw-l\n")
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    config = profile(["marty-1"], listen=[endpoint], credentials=str(credentials), router_password="pw-router-0123456789")
    with zenoh.open(zenoh.Config.from_json5(json.dumps(config))):
        yield endpoint


def test_the_gateway_may_publish_responses_but_never_triggers_or_speech(secured) -> None:
    with login(secured, "marty-1", "pw-1") as robot, login(secured, "gateway", "pw-g") as gateway:
        got: Inbox[str] = Inbox()
        robot.declare_subscriber("heedful/marty-1/**", lambda s: got.put(str(s.key_expr)))
        wait_for(lambda: gateway.put(topics.RESPONSE.key("marty-1"), b"r") or got.get(0.2), what="a response at the robot")
        while got.get(0.3) is not None:
            pass
        say = ENCODE(m.SayRequest(id="say-x", text="Hello from the gateway!", priority="engagement", t=time.time()))
        for _ in range(10):
            gateway.put(topics.TRIGGER.key("marty-1"), ENCODE(trigger()))
            gateway.put(topics.ENGAGEMENT_SAY.key("marty-1"), say)
        assert got.get(1.0) is None


def test_the_laptop_may_query_info_and_stop_the_robot_and_nothing_else(secured) -> None:
    with login(secured, "marty-1", "pw-1") as robot, login(secured, "laptop", "pw-l") as laptop:
        got: Inbox[str] = Inbox()
        robot.declare_subscriber("heedful/marty-1/**", lambda s: got.put(str(s.key_expr)))
        info_key = topics.info_key("marty-1", "engagement")
        queryable = robot.declare_queryable(info_key, lambda q: q.reply(info_key, b"info"))
        replies = wait_for(lambda: [r for r in laptop.get(info_key, timeout=1) if r.ok is not None], what="the laptop's info query")
        assert replies[0].ok.payload.to_bytes() == b"info"
        estop = ENCODE(m.EmergencyStop(reason="laptop", t=time.time()))
        wait_for(lambda: laptop.put(topics.ESTOP.key("marty-1"), estop) or got.get(0.2) == topics.ESTOP.key("marty-1"),
                 what="the laptop's emergency stop at the robot")
        while got.get(0.3) is not None:
            pass
        for _ in range(10):
            laptop.put(topics.GESTURE_GOAL.key("marty-1"), ENCODE(m.GestureGoal(id="g-1", gesture="dance", t=time.time())))
            laptop.put(topics.TRIGGER.key("marty-1"), ENCODE(trigger()))
            laptop.put(topics.TYPED_ANSWER.key("marty-1"), ENCODE(m.TypedAnswer(text="12", t=time.time())))
        assert got.get(1.0) is None
        queryable.undeclare()


# 13. tools that show bus text -------------------------------------------------

def test_the_monitor_draws_markup_characters_in_a_reply_as_text() -> None:
    dashboard = Dashboard()
    text = "[/dim] [bold red]Look[/] at [link=x]me[/link] \\[ ["
    dashboard.classroom.update(
        "marty-1",
        m.LLMResponse(
            id="r-1",
            trigger_id="t-1",
            robot_id="marty-1",
            trigger_type="hand_raised",
            mode="grounded",
            text=text,
            fallback_used=False,
            backend_id="b",
            model="[red]m",
            received_at=T0,
            total_sec=0.5,
            backend_sec=0.4,
            t=T0,
        ),
    )
    dashboard.classroom.update("marty-1", m.RobotStatus(connection="simulated", method="[/]", t=T0))
    console = Console(file=io.StringIO(), width=200, color_system=None)
    console.print(dashboard.render())
    assert "[bold red]Look[/]" in console.file.getvalue()


def test_the_report_copes_with_null_timings_and_odd_records(tmp_path) -> None:
    store = SessionStore(tmp_path)
    folder = store.folder("s-abcdef01")
    folder.mkdir(parents=True)
    (folder / "meta.json").write_text(json.dumps({"session_id": "s-abcdef01", "robot_id": "marty-1", "bank": "b", "started_at": T0}))
    rows = [
        {
            "key": "heedful/marty-1/gateway/response",
            "at": T0,
            "msg": {
                "message": "llm.response",
                "total_sec": None,
                "attempts": None,
                "trigger_type": "$x^$",
                "backend_id": "<b>",
                "model": None,
            },
        },
        {"key": "heedful/marty-1/speech_in/transcript", "at": T0 + 1, "msg": {"message": "speech.transcript", "latency_sec": None}},
        {
            "key": "heedful/marty-1/speech_out/state",
            "at": T0 + 2,
            "msg": {"message": "speech.state", "state": "finished", "priority": "question", "started_at": None, "ended_at": T0},
        },
        {"key": "heedful/marty-1/quiz/question", "at": T0 + 3, "msg": {"message": "quiz.question", "number": None, "level": 1}},
        {"key": "heedful/marty-1/sensing/observation", "at": T0 + 4, "msg": {"message": "sensing.observation", "gaze_on_robot": None}},
        {"key": "heedful/marty-1/engagement/trigger", "at": None, "msg": {"message": "engagement.trigger"}},
    ]
    (folder / "log.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows) + "[1, 2]\n")
    page = render("s-abcdef01", store).read_text()
    assert "&lt;b&gt;" in page and "<b>" not in page.split("<body>")[1].split("Latency")[0]
