"""What the report measures, from a session's records (no plotting here; the story's rows are in story.py)."""

from __future__ import annotations

import statistics
from dataclasses import dataclass, field
from typing import Any


@dataclass
class Facts:
    """A session's numbers, ready to plot and tabulate."""

    t0: float = 0.0
    gaze: list[tuple[float, float]] = field(default_factory=list)
    face: list[tuple[float, bool]] = field(default_factory=list)
    hands: list[float] = field(default_factory=list)
    triggers: list[tuple[float, str]] = field(default_factory=list)
    trigger_to_speech: list[float] = field(default_factory=list)
    llm_sec: list[float] = field(default_factory=list)
    verdicts: dict[str, int] = field(default_factory=dict)
    outcome_by_trigger: dict[str, dict[str, int]] = field(default_factory=dict)
    levels: list[tuple[int, int]] = field(default_factory=list)
    answers: list[tuple[int, bool]] = field(default_factory=list)
    question_speech: list[float] = field(default_factory=list)
    feedback_speech: list[float] = field(default_factory=list)
    stt_sec: list[float] = field(default_factory=list)
    stt_engine: str = ""
    backend: str = ""
    #: Fallback phrases said, and why: (who chose it, reason) -> count, and phrase -> count.
    fallback_reasons: dict[str, int] = field(default_factory=dict)
    fallback_phrases: dict[str, int] = field(default_factory=dict)
    #: Replies prepared ahead for a pending trigger and used.
    prepared: int = 0
    #: While gathering: when each trigger fired, what each engagement say answers, the question's number.
    trigger_at: dict[str, float] = field(default_factory=dict)
    say_about: dict[str, str] = field(default_factory=dict)
    question_number: int = 0

    def table_ii(self) -> list[tuple[str, str, int]]:
        """The paper's Table II rows for this session: (metric, average, n)."""
        def avg(values: list[float]) -> str:
            return f"{statistics.fmean(values):.2f}" if values else "–"

        return [
            ("Avg TTS Question (s)", avg(self.question_speech), len(self.question_speech)),
            ("Avg TTS Feedback (s)", avg(self.feedback_speech), len(self.feedback_speech)),
            (f"Avg STT (s){' (' + self.stt_engine + ')' if self.stt_engine else ''}", avg(self.stt_sec), len(self.stt_sec)),
            ("Avg LLM Response (s)", avg(self.llm_sec), len(self.llm_sec)),
        ]


def _number(value: Any) -> float | None:
    """A finite number from a record, else ``None`` (a ``null`` timing, a string, a bool)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value or value in (float("inf"), float("-inf")):
        return None
    return float(value)


def facts(records: list[dict[str, Any]]) -> Facts:
    """Gather the report's numbers from a session's log records.

    Each record is looked at on its own: one that lacks a field or holds
    ``null`` where a number belongs is skipped, never the report."""
    out = Facts(t0=min((r["at"] for r in records), default=0.0))
    for record in records:
        try:
            _gather(out, record)
        except (KeyError, TypeError, ValueError, AttributeError):
            continue
    return out


def _gather(out: Facts, record: dict[str, Any]) -> None:  # noqa: C901 - one branch per message kind
    msg, t = record["msg"], record["at"] - out.t0
    kind = msg.get("message")
    if kind == "sensing.observation":
        gaze = _number(msg.get("gaze_on_robot"))
        if gaze is not None:
            out.gaze.append((t, gaze))
        out.face.append((t, bool(msg.get("face_detected"))))
        if msg.get("hand_raised"):
            out.hands.append(t)
    elif kind == "engagement.trigger":
        out.triggers.append((t, str(msg["type"])))
        out.trigger_at[str(msg["id"])] = record["at"]
    elif kind == "llm.response" and msg.get("partial"):
        return  # the first sentence of a reply; the full response follows
    elif kind == "llm.response":
        out.prepared += bool(msg.get("prepared"))
        if msg.get("fallback_used"):
            _count(out.fallback_reasons, f"gateway: {msg.get('fallback_reason') or 'unknown'}")
            _count(out.fallback_phrases, str(msg.get("text", "")))
        total = _number(msg.get("total_sec"))
        if total is not None:
            out.llm_sec.append(total)
        out.backend = f"{msg.get('backend_id', '')} ({msg.get('model', '')})"
        for attempt in msg.get("attempts") or []:
            verdict = str(attempt.get("verdict"))
            out.verdicts[verdict] = out.verdicts.get(verdict, 0) + 1
        per = out.outcome_by_trigger.setdefault(str(msg.get("trigger_type")), {"validated": 0, "fallback": 0})
        per["fallback" if msg.get("fallback_used") else "validated"] += 1
    elif kind == "speech.say" and msg.get("priority") == "engagement":
        out.say_about[str(msg["id"])] = str(msg.get("about", ""))
        # The gateway's own fallbacks are counted from its response; these are the robot's.
        if msg.get("fallback") and not str(msg["fallback"]).startswith("gateway"):
            _count(out.fallback_reasons, f"robot: {msg['fallback']}")
            _count(out.fallback_phrases, str(msg.get("text", "")))
    elif kind == "speech.state" and msg.get("state") == "started":
        about = out.say_about.get(str(msg.get("say_id"))) or str(msg.get("about", ""))
        started = _number(msg.get("started_at"))
        if about in out.trigger_at and started is not None:
            out.trigger_to_speech.append(started - out.trigger_at.pop(about))
    elif kind == "speech.state" and msg.get("state") == "finished":
        started, ended = _number(msg.get("started_at")), _number(msg.get("ended_at"))
        if started is not None and ended is not None:
            if msg.get("priority") == "question":
                out.question_speech.append(ended - started)
            elif msg.get("priority") == "feedback":
                out.feedback_speech.append(ended - started)
    elif kind == "speech.transcript":
        latency = _number(msg.get("latency_sec"))
        if latency is not None:
            out.stt_sec.append(latency)
        out.stt_engine = str(msg.get("engine") or "")
    elif kind == "quiz.question":
        out.question_number = int(msg["number"])
        out.levels.append((out.question_number, int(msg["level"])))
    elif kind == "quiz.result":
        out.answers.append((out.question_number, bool(msg.get("correct"))))


def _count(counts: dict[str, int], key: str) -> None:
    counts[key] = counts.get(key, 0) + 1
