"""The robot's voice end to end (issue 15): the real gateway on the real
embedded model, the real engagement service and the real speech-out over
Zenoh. A face_absent trigger announced ahead fires and its prepared reply is
spoken; one whose face comes back is cancelled and nothing is said. And the
first sentence of a two-sentence reply reaches the bus before the rest."""

from __future__ import annotations

import asyncio
import threading
import time
from pathlib import Path

import pytest

from heedful.services.gateway.backend import Backend
from heedful.services.gateway.config import GatewayConfig
from heedful.services.gateway.responder import Responder, sentences
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.voice import load

from .conftest import service_counters, wait_for
from .samples import context, observation, trigger

VOICE_FILE = Path(__file__).parents[1] / "quiz" / "voice" / "default.toml"


class Camera:
    """Publishes an observation five times a second, face seen or not, as sensing would."""

    def __init__(self, bus: Bus) -> None:
        self.publish = bus.publisher(topics.OBSERVATION).put
        self.face = True
        self.hand = False
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while not self._stop.wait(0.2):
            now = time.time()
            seen = dict(face_detected=True, gaze_on_robot=0.9, body_detected=True) if self.face else \
                dict(face_detected=False, gaze_on_robot=0.0, body_detected=False)
            self.publish(observation(**seen, hand_raised=self.hand, no_movement_sec=0.0, window_start=now - 1, window_end=now))

    def close(self) -> None:
        self._stop.set()
        self._thread.join(2)


def collect(inbox: Inbox[Received], until: float) -> list[m.Message]:
    out = []
    while time.monotonic() < until:
        item = inbox.get(max(0.0, until - time.monotonic()))
        if item is not None:
            out.append(item.msg)
    return out


def voice_services(spawn, router: str, host: Path, voice: Path) -> tuple:  # noqa: ANN001
    """The real gateway (on the embedded model), speech-out and engagement, serving."""
    gateway = spawn("gateway", "--connect", router, "--robot-id", "gpu-host", "--config", str(host))
    speech = spawn("speech-out", "--connect", router, "--robot-id", "marty-1", "--wav-dir", str(voice))
    engagement = spawn("engagement", "--connect", router, "--robot-id", "marty-1", "--config", str(host))
    gateway.wait_stderr("gateway serving every robot", timeout=240)
    speech.wait_stderr("speaking with", timeout=60)
    engagement.wait_stderr("engagement ready", timeout=60)  # it reads the quiz's context from then on
    return gateway, speech, engagement


@pytest.mark.slow
def test_a_pending_trigger_is_spoken_from_its_prepared_reply_and_a_cancelled_one_says_nothing(tmp_path, router, open_peer, spawn) -> None:
    host = tmp_path / "host.toml"
    # A longer lead and deadline than the defaults, so the preparation finishes
    # on a loaded test machine: this checks what is said, not how fast.
    host.write_text("[engagement]\nface_absent_sec = 7.0\npending_lead_sec = 6.0\nresponse_timeout_sec = 12.0\n"
                    "[gateway]\ndeadline_sec = 8.0\n")
    gateway, speech, engagement = voice_services(spawn, router, host, tmp_path / "voice")
    bus = Bus(open_peer(), "sensing", "marty-1")
    seen: Inbox[Received] = Inbox()
    for topic in (topics.PENDING, topics.TRIGGER, topics.RESPONSE, topics.ENGAGEMENT_SAY, topics.SPEECH_STATE,
                  topics.PREPARED, topics.SPEECH_PREPARE):
        bus.subscribe(topic, seen.put)
    camera = Camera(bus)
    try:
        # Cancelled: the face goes (announced after 1 s), and is back before it fires.
        camera.face = False

        def announcement() -> m.PendingTrigger | None:
            item = seen.get(0.2)
            return item.msg if item is not None and isinstance(item.msg, m.PendingTrigger) else None

        announced = wait_for(announcement, timeout=20, what="a pending face_absent")
        assert announced.type == "face_absent" and announced.state == "pending"
        camera.face = True
        after = collect(seen, time.monotonic() + 9.0)  # past when it would have fired
        assert [(p.id, p.state) for p in after if isinstance(p, m.PendingTrigger)] == [(announced.id, "cancelled")]
        assert not [x for x in after if isinstance(x, (m.Trigger, m.SayRequest, m.SpeechState))], "a cancelled trigger was spoken to"
        assert not [x for x in after if isinstance(x, m.SpeechPrepare)], "the sound of a cancelled trigger's reply was made"

        # Fired: the face stays away; the reply prepared ahead is the one spoken.
        camera.face = False
        got = collect(seen, time.monotonic() + 20.0)
        pending = next(p for p in got if isinstance(p, m.PendingTrigger) and p.state == "pending")
        fired = next(t for t in got if isinstance(t, m.Trigger))
        assert fired.type == "face_absent" and fired.pending_id == pending.id
        response = next(r for r in got if isinstance(r, m.LLMResponse) and r.trigger_id == fired.id and not r.partial)
        assert response.prepared and response.prepared_sec is not None, "not the prepared reply:\n" + "\n".join(gateway.stderr[-15:])
        assert response.total_sec < 0.5, "a prepared reply is served at once"
        said = next(s for s in got if isinstance(s, m.SayRequest) and s.about == fired.id)
        assert response.text.startswith(said.text) and not said.fallback
        # Made ahead, and its sound too, before the trigger fired.
        ahead = next(r for r in got if isinstance(r, m.PreparedReply) and r.pending_id == pending.id)
        voiced = next(r for r in got if isinstance(r, m.SpeechPrepare) and r.about == pending.id)
        assert ahead.text == response.text and voiced.text == said.text and voiced.t <= fired.t
        started = next(s for s in got if isinstance(s, m.SpeechState) and s.say_id == said.id and s.state == "started")
        assert started.first_audio_sec is not None
        assert (tmp_path / "voice" / f"{said.id}.wav").stat().st_size > 1000
        # Idle again after a face_absent reply: the server is made to read the hand-raise prompt again.
        wait_for(lambda: service_counters(bus.session, "gpu-host", "gateway").get("kept_warm", 0) >= 1, timeout=20,
                 what="the hand-raise prompt kept warm")
    finally:
        camera.close()
    assert gateway.stop() == 0 and engagement.stop() == 0 and speech.stop() == 0


@pytest.mark.slow
def test_a_raised_hand_is_answered_at_once_from_the_reply_made_while_the_question_was_open(tmp_path, router, open_peer, spawn) -> None:
    """Issue 25: a hand fires the moment it goes up, so its reply is made while the question is open."""
    host = tmp_path / "host.toml"
    # No nudge for a slow answer while the reply is made on a loaded machine: only the hand may fire.
    host.write_text("[engagement]\nresponse_timeout_sec = 12.0\nhand_response_timeout_sec = 12.0\nno_answer_sec = 300.0\n"
                    "[gateway]\ndeadline_sec = 8.0\n")
    gateway, speech, engagement = voice_services(spawn, router, host, tmp_path / "voice")
    bus = Bus(open_peer(), "sensing", "marty-1")
    quiz = Bus(open_peer(), "quiz", "marty-1")
    seen: Inbox[Received] = Inbox()
    for topic in (topics.PENDING, topics.TRIGGER, topics.RESPONSE, topics.ENGAGEMENT_SAY, topics.PREPARED, topics.SPEECH_PREPARE):
        bus.subscribe(topic, seen.put)
    camera = Camera(bus)
    try:
        now = time.time()
        asking = quiz.publisher(topics.QUIZ_CONTEXT)
        assert asking.wait_for_subscribers(10), "nobody reads the quiz's context"
        asking.put(context(asked_at=now, spoken_at=now, t=now))
        got: list[m.Message] = []
        deadline = time.monotonic() + 60.0

        def hands() -> list[m.PendingTrigger]:
            return [p for p in got if isinstance(p, m.PendingTrigger) and p.type == "hand_raised" and p.state == "pending"]

        while time.monotonic() < deadline and not any(isinstance(x, m.SpeechPrepare) and x.about in {h.id for h in hands()} for x in got):
            got += collect(seen, time.monotonic() + 0.5)
        assert hands(), "the hand was not announced while the question was open"
        hand = hands()[0]
        assert hand.anticipated and hand.quiz is not None and hand.quiz.topic == "addition"
        ahead = next((r for r in got if isinstance(r, m.PreparedReply) and r.pending_id == hand.id), None)
        assert ahead is not None, "no reply made ahead for the hand:\n" + "\n".join(gateway.stderr[-15:])
        assert next(r for r in got if isinstance(r, m.SpeechPrepare) and r.about == hand.id).text == ahead.text
        assert not [x for x in got if isinstance(x, (m.Trigger, m.SayRequest))], "nothing fires before the hand goes up"
        camera.hand = True
        got = collect(seen, time.monotonic() + 10.0)
        fired = next(t for t in got if isinstance(t, m.Trigger))
        assert fired.type == "hand_raised" and fired.pending_id == hand.id
        response = next(r for r in got if isinstance(r, m.LLMResponse) and r.trigger_id == fired.id and not r.partial)
        assert response.prepared and response.text == ahead.text, "not the reply made ahead:\n" + "\n".join(gateway.stderr[-15:])
        assert response.total_sec < 0.5, "a reply made ahead is served at once"
        said = next(s for s in got if isinstance(s, m.SayRequest) and s.about == fired.id)
        assert response.text.startswith(said.text) and not said.fallback
    finally:
        camera.close()
    assert gateway.stop() == 0 and engagement.stop() == 0 and speech.stop() == 0


TWO_SENTENCES = '''
  { topic = "addition", reply = "I can see that your hand is up high. What would you like to ask me?" },
  { topic = "fractions", reply = "Thank you for putting your hand up so nicely. Go ahead, I am listening." },
  { topic = "times tables", reply = "I can see your hand is up in the air. Do you have a question for me?" },
  { topic = "subtraction", reply = "I spotted your hand up there, well done. Tell me what you are thinking." },
  { topic = "division", reply = "Thanks for putting your hand up for me. What would you like to say?" },
  { topic = "money", reply = "I can see a hand in the air right now. Ask me anything about this question." },
'''


@pytest.mark.slow
def test_the_first_sentence_is_handed_on_before_the_rest_is_written(llm_server: str, tmp_path: Path) -> None:
    """Examples of two sentences, the first long enough to be said alone, so
    the real model writes such replies; each first sentence is handed on
    while the model still writes, and the final reply starts with it."""
    text = VOICE_FILE.read_text()
    start = text.index("examples = [", text.index("[hand_raised]")) + len("examples = [")
    end = text.index("]", start)
    path = tmp_path / "voice.toml"
    path.write_text(text[:start] + TWO_SENTENCES + text[end:])
    voice = load(path)

    async def go() -> list[tuple[list[tuple[str, float]], m.LLMResponse, float]]:
        """(sentences handed on with their time, the response, when its attempts began)."""
        backend = Backend(llm_server)
        await backend.discover_model()
        responder = Responder(GatewayConfig(deadline_sec=30), backend, voice=voice)
        runs = []
        for n in range(6):
            handed: list[tuple[str, float]] = []
            began = time.monotonic()
            response = await responder.respond(trigger("hand_raised", id=f"t-{n}"), f"marty-{n}",
                                               on_sentence=lambda s, handed=handed: handed.append((s, time.monotonic())))
            runs.append((handed, response, began))
        await backend.aclose()
        return runs

    runs = asyncio.run(go())
    streamed = [run for run in runs if run[0]]
    assert streamed, f"no reply came in two sentences: {[r.text for _, r, _ in runs]}"
    for handed, response, began in streamed:
        (first, at), = handed
        assert response.text.startswith(first) and len(sentences(first)) == 1
        writing = sum(a.elapsed_sec for a in response.attempts)
        assert at - began < writing - 0.01, "the first sentence was handed on only when the model had finished"
        assert not response.fallback_used
