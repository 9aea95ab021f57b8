"""One valid message of every type on the bus, for round-trip tests."""

from __future__ import annotations

import time

from heedful.shared import messages as m
from heedful.shared import topics

T0 = 1_760_000_000.0


def observation(**changes: object) -> m.Observation:
    """A frontal, attentive child; override any field."""
    base = dict(
        face_detected=True, gaze_on_robot=0.9, head_yaw_deg=3.5, head_pitch_deg=-2.0,
        head_moving=False, body_detected=True, hand_raised=False, hand_raise_side="none",
        no_movement_sec=1.5, speech_energy=0.1, window_start=T0, window_end=T0 + 5, frames=150,
    )
    base.update(changes)
    return m.Observation(**base)  # type: ignore[arg-type]


def context(**changes: object) -> m.QuizContext:
    base = dict(
        session_id="s-1f3a", state="waiting", question_id="q-add-1-01", question="What is 7 + 5?",
        topic="addition", level=1, asked_at=T0, spoken_at=T0 + 2,
        recent_answers=[m.PastAnswer(question="What is 2 + 2?", given="4", correct=True)],
        correct=1, answered=1, t=T0 + 3,
    )
    base.update(changes)
    return m.QuizContext(**base)  # type: ignore[arg-type]


def trigger(kind: str = "head_turned", **changes: object) -> m.Trigger:
    base = dict(id="t-0001", robot_id="marty-1", type=kind, priority=m.PRIORITY[kind],
                observation=observation(gaze_on_robot=0.1, head_yaw_deg=-48.0), quiz=context(), t=T0 + 6)
    base.update(changes)
    return m.Trigger(**base)  # type: ignore[arg-type]


def one_of_each() -> dict[topics.Topic, m.Message]:
    """A sample message for every fixed topic."""
    attempt = m.Attempt(number=1, temperature=0.7, raw="Hey there, look back at me!", verdict="ok", first_token_sec=0.05, elapsed_sec=0.4)
    return {
        topics.OBSERVATION: observation(),
        topics.SPEECH_ENERGY: m.SpeechEnergy(energy=0.25, voiced=True, t=T0),
        topics.VOICE: m.VoiceActivity(state="started", start=T0 + 2.0, t=T0 + 2.1),
        topics.TRANSCRIPT: m.Transcript(
            text="fifty six", confidence=0.91, start=T0, end=T0 + 1.2, engine="vosk", latency_sec=0.08, t=T0 + 1.3
        ),
        topics.SPEECH_STATE: m.SpeechState(
            say_id="say-1",
            state="finished",
            priority="question",
            about="q-1",
            requested_at=T0,
            started_at=T0 + 0.2,
            ended_at=T0 + 3,
            first_audio_sec=0.2,
            t=T0 + 3,
        ),
        topics.TRIGGER: trigger(),
        topics.PENDING: m.PendingTrigger(
            id="t-0002",
            robot_id="marty-1",
            type="face_absent",
            observation=observation(face_detected=False),
            quiz=context(),
            fires_at=T0 + 2.5,
            t=T0,
        ),
        topics.SPEECH_PREPARE: m.SpeechPrepare(text="I can't see you right now. Can you come back?", about="t-0002", t=T0),
        topics.PREPARED: m.PreparedReply(
            pending_id="t-0002",
            robot_id="marty-1",
            type="face_absent",
            text="I can't see you right now. Can you come back?",
            made_sec=0.8,
            t=T0,
        ),
        topics.GATEWAY_STATUS: m.GatewayStatus(
            gateway_id="gpu-host",
            state="degraded",
            robots=["marty-1"],
            shed={"keep_warm": 2},
            t=T0,
            backends=[m.BackendHealth(backend_id="llama.cpp-embedded", up=False, detail="ConnectError", since=T0, slots=1)],
        ),
        topics.GATEWAY_DRAIN: m.DrainRequest(t=T0),
        topics.ENGAGEMENT_SAY: m.SayRequest(
            id="say-2", text="I see your hand! What would you like to ask?", priority="engagement", about="t-0001", t=T0
        ),
        topics.STOP_SPEECH: m.StopSpeech(reason="hand_raised", t=T0),
        topics.ENGAGEMENT_SETTINGS: m.EngagementSettings(config={"face_absent_sec": 3.0, "cooldown_sec": {"hand_raised": 15.0}}, t=T0),
        topics.RESPONSE_REQUEST: m.ResponseRequest(id="r-1", robot_id="marty-1", trigger=trigger(), mode="ungrounded", t=T0),
        topics.RESPONSE: m.LLMResponse(
            id="resp-1",
            trigger_id="t-0001",
            robot_id="marty-1",
            trigger_type="head_turned",
            mode="grounded",
            text="Hey there, look back at me!",
            fallback_used=False,
            attempts=[attempt],
            prompt=[m.ChatMessage(role="system", content="You are Marty."), m.ChatMessage(role="user", content="...")],
            backend_id="llama.cpp@127.0.0.1",
            model="SmolLM2-135M-Instruct",
            received_at=T0,
            total_sec=0.45,
            backend_sec=0.4,
            t=T0 + 0.45,
        ),
        topics.QUIZ_CONTEXT: context(),
        topics.QUESTION: m.QuestionAsked(
            session_id="s-1f3a", question_id="q-add-1-01", number=1, text="What is 7 + 5?", topic="addition", level=1, t=T0
        ),
        topics.QUIZ_SAY: m.SayRequest(id="say-3", text="What is 7 + 5?", priority="question", about="q-add-1-01", t=T0),
        topics.ANSWER: m.AnswerHeard(
            session_id="s-1f3a", question_id="q-add-1-01", text="twelve", source="speech", kind="number", value=12.0, t=T0
        ),
        topics.RESULT: m.AnswerResult(
            session_id="s-1f3a",
            question_id="q-add-1-01",
            correct=True,
            given="12",
            expected="12",
            feedback="Yes, 12!",
            response_sec=4.2,
            t=T0,
        ),
        topics.LEVEL: m.LevelChange(session_id="s-1f3a", old=1, new=2, reason="three_correct", t=T0),
        topics.TYPED_ANSWER: m.TypedAnswer(text="12", t=T0),
        topics.QUESTION_REQUEST: m.QuestionRequest(
            id="ask-1", robot_id="marty-1", utterance="Is it more than ten?", quiz=context(), hint="Start at 7 and count on 5.", t=T0
        ),
        topics.QUESTION_REPLY: m.QuestionReply(
            id="rep-1",
            request_id="ask-1",
            robot_id="marty-1",
            source="model",
            text="Good question! Try counting on from seven on your fingers.",
            attempts=[attempt],
            received_at=T0,
            total_sec=0.6,
            backend_sec=0.5,
            t=T0 + 0.6,
        ),
        topics.QUIZ_PAUSE: m.QuizPause(paused=True, reason="teacher", t=T0),
        topics.SAFEGUARDING_ALERT: m.SafeguardingAlert(id="al-1", session_id="s-1234abcd", question_id="add-1-01", concern="distress",
                                                       recognised_by="meaning", score=0.71, raised_at=T0, t=T0),
        topics.ALERT_CLEAR: m.AlertClear(alert_id="al-1", t=T0),
        topics.GESTURE_GOAL: m.GestureGoal(id="g-1", gesture="celebrate", reason="quiz.result", t=T0),
        topics.GESTURE_CANCEL: m.GestureCancel(goal_id="g-1", t=T0),
        topics.ESTOP: m.EmergencyStop(reason="teacher pressed stop", t=T0),
        topics.GESTURE_FEEDBACK: m.GestureFeedback(goal_id="g-1", step=1, steps=3, command="eyes wide", t=T0),
        topics.GESTURE_RESULT: m.GestureResult(goal_id="g-1", outcome="succeeded", t=T0),
        topics.ROBOT_STATUS: m.RobotStatus(connection="simulated", method="sim", battery=0.8, t=T0),
        topics.SESSION_STARTED: m.SessionStarted(session_id="s-1f3a", bank="maths-7-14", t=T0),
        topics.SESSION_ENDED: m.SessionEnded(session_id="s-1f3a", reason="finished", t=time.time()),
    }
