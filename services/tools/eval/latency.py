"""Table II from session logs: average question speech, feedback speech, STT
and LLM response time, per platform."""

from __future__ import annotations

import collections
import statistics
from collections.abc import Iterable

from heedful.services.tools.report.figures import facts
from heedful.shared.sessions import SessionStore

METRICS = ("Avg TTS Question (s)", "Avg TTS Feedback (s)", "Avg STT (s)", "Avg LLM Response (s)")


def table(session_ids: Iterable[str], store: SessionStore | None = None) -> dict[str, dict[str, tuple[float | None, int]]]:
    """{platform: {metric: (average, n)}}; a session's platform comes from its start record."""
    store = store or SessionStore()
    pooled: dict[str, dict[str, list[float]]] = collections.defaultdict(lambda: {k: [] for k in METRICS})
    for session_id in session_ids:
        records = list(store.records(session_id))
        platform = next((r["msg"].get("platform") for r in records if r["msg"].get("message") == "session.started"), "") or "unknown"
        f = facts(records)
        for metric, values in zip(METRICS, (f.question_speech, f.feedback_speech, f.stt_sec, f.llm_sec), strict=True):
            pooled[platform][metric] += values
    return {p: {k: (statistics.fmean(v) if v else None, len(v)) for k, v in metrics.items()} for p, metrics in pooled.items()}


def render(result: dict[str, dict[str, tuple[float | None, int]]]) -> str:
    platforms = sorted(result)
    lines = ["Metric".ljust(24) + "".join(p[:22].rjust(24) for p in platforms)]
    for metric in METRICS:
        cells = []
        for p in platforms:
            value, n = result[p][metric]
            cells.append((f"{value:.2f} (n={n})" if value is not None else "–").rjust(24))
        lines.append(metric.ljust(24) + "".join(cells))
    lines.append("Paper (PC / Pi 5): question 3.91 / 5.44, feedback 1.72 / 3.29, STT 0.93 (Whisper) / 0.08 (Vosk), LLM 0.89 / 0.54")
    return "\n".join(lines)
