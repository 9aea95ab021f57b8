"""Trigger snapshots to evaluate: a scenario set for every trigger type (with
its cues: ``struggling``'s signs, ``tired`` on some ``no_movement``), and the
triggers of recorded sessions."""

from __future__ import annotations

import random
import time
import uuid
from collections.abc import Iterable

import msgspec

from heedful.quiz.bank import builtin
from heedful.shared import messages as m
from heedful.shared.sessions import SessionStore

LOOKS: dict[str, dict[str, object]] = {
    "hand_raised": dict(hand_raised=True, hand_raise_side="right"),
    "face_absent": dict(face_detected=False, gaze_on_robot=0.0, head_yaw_deg=0.0, head_pitch_deg=0.0, body_detected=False),
    "no_answer": dict(),
    "head_turned": dict(gaze_on_robot=0.12, head_yaw_deg=-47.5),
    "no_movement": dict(no_movement_sec=14.2, head_moving=False),
    "struggling": dict(),
}


def _struggling(rng: random.Random, question_text: str) -> tuple[dict[str, object], dict[str, object], list[m.Cue]]:
    """A child finding it hard, one of the ways the trigger sees it: (observation, quiz context, cues) changes."""
    hard: list[m.Cue] = rng.choice([["wrong_streak"], ["slowing"], ["wrong_streak", "slowing"]])
    shows: list[m.Cue] = rng.choice([["frowning"], ["quiet"], ["frowning", "quiet"]])
    streak = rng.choice([2, 3, 4]) if "wrong_streak" in hard else rng.choice([0, 1])
    wrong = [m.PastAnswer(question=question_text, given=str(rng.randint(1, 40)), correct=False)] * min(streak, 3)
    quiz = dict(wrong_streak=streak, recent_answers=wrong, median_answer_sec=round(rng.uniform(3, 8), 1),
                answer_time_ratio=round(rng.uniform(1.6, 3.5), 2) if "slowing" in hard else round(rng.uniform(0.7, 1.3), 2))
    obs = dict(frowning=round(rng.uniform(0.55, 0.95), 2)) if "frowning" in shows else {}
    return obs, quiz, hard + shows


def _tired(rng: random.Random) -> dict[str, object]:
    """A still child whose eyes close or who yawns (the ``tired`` cue), about one time in three."""
    return rng.choice([dict(eyes_closed_sec=round(rng.uniform(1.2, 4), 1)), dict(yawning=True)])


def scenario_set(per_type: int, seed: int = 1) -> list[m.Trigger]:
    """``per_type`` varied snapshots of each trigger type, with quiz contexts from the default bank."""
    rng = random.Random(seed)
    questions = builtin().questions
    out = []
    now = time.time()
    for kind in m.TRIGGER_TYPES:
        for _ in range(per_type):
            question = rng.choice(questions)
            base = dict(face_detected=True, gaze_on_robot=round(rng.uniform(0.7, 0.98), 2), head_yaw_deg=round(rng.uniform(-8, 8), 1),
                        head_pitch_deg=round(rng.uniform(-10, 5), 1), head_moving=rng.random() < 0.4, body_detected=True,
                        hand_raised=False, hand_raise_side="none", no_movement_sec=round(rng.uniform(0.2, 4), 1),
                        speech_energy=round(rng.uniform(0, 0.2), 2), window_start=now - 5, window_end=now, frames=75)
            base.update(LOOKS[kind])
            quiz: dict[str, object] = {}
            cues: list[m.Cue] = []
            if kind == "struggling":
                seen, quiz, cues = _struggling(rng, question.text)
                base.update(seen)
            elif kind == "no_movement" and rng.random() < 1 / 3:
                base.update(_tired(rng))
                cues = ["tired"]
            context = m.QuizContext(session_id="s-eval0000", state="waiting", question_id=question.id, question=question.text,
                                    topic=question.topic, level=question.level, asked_at=now - 20, spoken_at=now - 17,
                                    accepted_answers=list(question.answers), t=now, **quiz)  # type: ignore[arg-type]
            out.append(m.Trigger(id=f"t-{uuid.uuid4().hex[:12]}", robot_id="eval", type=kind, priority=m.PRIORITY[kind],  # type: ignore[arg-type]
                                 observation=m.Observation(**base), quiz=context, t=now, cues=cues))  # type: ignore[arg-type]
    return out


def from_sessions(session_ids: Iterable[str], store: SessionStore | None = None) -> list[m.Trigger]:
    """The triggers recorded in sessions, with their snapshots."""
    store = store or SessionStore()
    out = []
    for session_id in session_ids:
        for record in store.records(session_id):
            if record["msg"].get("message") == "engagement.trigger":
                out.append(msgspec.convert(record["msg"], m.Trigger))
    return out
