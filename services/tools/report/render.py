"""The HTML report: four figures and the paper's latency table, in one file."""

from __future__ import annotations

import base64
import html
import io
import platform
import time
from pathlib import Path

from heedful.shared.sessions import SessionStore

from .figures import Facts, facts

COLOURS = {"hand_raised": "#d62728", "face_absent": "#7f7f7f", "no_answer": "#ff7f0e", "head_turned": "#1f77b4", "no_movement": "#2ca02c",
           "struggling": "#9467bd"}


def _label(text: str) -> str:
    """Bus text as a plot label: a ``$`` would start matplotlib's maths markup."""
    return text.replace("$", r"\$")


def _png(fig) -> str:  # noqa: ANN001 - a matplotlib figure
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode()


def _figures(f: Facts) -> list[tuple[str, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = []
    fig, ax = plt.subplots(figsize=(10, 3.2))
    if f.gaze:
        ax.plot([t for t, _ in f.gaze], [g for _, g in f.gaze], color="#1f77b4", lw=1.2, label="gaze on robot")
    absent = [t for t, present in f.face if not present]
    if absent:
        ax.scatter(absent, [0.02] * len(absent), marker="|", color="#7f7f7f", s=80, label="no face")
    if f.hands:
        ax.scatter(f.hands, [0.98] * len(f.hands), marker="^", color="#d62728", s=20, label="hand up")
    for t, kind in f.triggers:
        ax.axvline(t, color=COLOURS.get(kind, "black"), ls="--", lw=1)
        ax.text(t, 1.03, _label(kind.replace("_", " ")), rotation=35, fontsize=7, color=COLOURS.get(kind, "black"))
    ax.set_ylim(0, 1.15)
    ax.set_xlabel("seconds into the session")
    ax.set_ylabel("gaze on robot")
    ax.legend(loc="lower right", fontsize=7)
    out.append(("Engagement timeline", _png(fig)))
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 3))
    axes[0].hist(f.trigger_to_speech or [0], bins=12, color="#9467bd")
    axes[0].set_title("trigger to start of speech (s)", fontsize=9)
    axes[1].hist(f.llm_sec or [0], bins=12, color="#8c564b")
    axes[1].set_title("LLM response, end to end (s)", fontsize=9)
    out.append(("Latency", _png(fig)))
    plt.close(fig)

    fig, axes = plt.subplots(1, 2, figsize=(10, 3))
    verdicts = sorted(f.verdicts.items(), key=lambda kv: -kv[1])
    axes[0].barh([_label(k) for k, _ in verdicts] or ["none"], [v for _, v in verdicts] or [0], color="#17becf")
    axes[0].set_title("validator verdicts, every attempt", fontsize=9)
    kinds = sorted(f.outcome_by_trigger)
    axes[1].bar([_label(k) for k in kinds], [f.outcome_by_trigger[k]["validated"] for k in kinds], color="#2ca02c", label="validated")
    axes[1].bar([_label(k) for k in kinds], [f.outcome_by_trigger[k]["fallback"] for k in kinds], bottom=[f.outcome_by_trigger[k]["validated"] for k in kinds], color="#ff7f0e", label="fallback")
    axes[1].tick_params(axis="x", labelrotation=30, labelsize=7)
    axes[1].legend(fontsize=7)
    axes[1].set_title("what the robot said, by trigger", fontsize=9)
    out.append(("Validation and fallbacks", _png(fig)))
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(10, 2.6))
    if f.levels:
        ax.step([n for n, _ in f.levels], [lv for _, lv in f.levels], where="post", color="black", label="level")
    for n, ok in f.answers:
        ax.scatter([n], [0.6], marker="o" if ok else "x", color="#2ca02c" if ok else "#d62728", s=30)
    ax.set_ylim(0.4, 3.4)
    ax.set_yticks([1, 2, 3])
    ax.set_xlabel("question (o right, x wrong)")
    out.append(("Quiz progress", _png(fig)))
    plt.close(fig)
    return out


def render(session_id: str, store: SessionStore | None = None) -> Path:
    """Write ``report.html`` into the session's folder and return its path."""
    store = store or SessionStore()
    records = list(store.records(session_id))
    if not records:
        raise FileNotFoundError(f"session {session_id} has no records")
    f = facts(records)
    meta = store.meta(session_id)
    rows = "".join(f"<tr><td>{html.escape(m)}</td><td>{v}</td><td>{n}</td></tr>" for m, v, n in f.table_ii())
    figures = "".join(f'<h2>{html.escape(title)}</h2><img alt="{html.escape(title)}" src="data:image/png;base64,{png}">' for title, png in _figures(f))
    counts = {kind: sum(1 for _, k in f.triggers if k == kind) for kind in COLOURS}
    talk = "".join(
        f"<tr><td>{e.t:.1f}</td><td>{html.escape(e.said)}</td><td>{html.escape(e.kind.replace('_', ' '))}</td>"
        f"<td>{html.escape(e.reply)}</td><td>{html.escape(e.how)}{'' if e.seconds is None else f', {e.seconds:.2f} s'}</td></tr>"
        for e in f.conversation
    )
    conversation = (f"<h2>Conversation</h2><table><tr><th>s</th><th>The child said</th><th>Taken as</th><th>The robot said</th>"
                    f"<th>From</th></tr>{talk}</table>" if talk else "<h2>Conversation</h2><p>The child asked nothing this session.</p>")
    reasons = "".join(f"<tr><td>{html.escape(r)}</td><td>{n}</td></tr>" for r, n in sorted(f.fallback_reasons.items(), key=lambda x: -x[1]))
    phrases = "".join(f"<tr><td>{html.escape(p)}</td><td>{n}</td></tr>" for p, n in sorted(f.fallback_phrases.items(), key=lambda x: -x[1]))
    fallbacks = (f"<h2>Fallbacks</h2><p>{sum(f.fallback_reasons.values())} fallback phrases said; "
                 f"{f.prepared} replies were prepared before their trigger fired.</p>"
                 f"<table><tr><th>Why</th><th>Times</th></tr>{reasons}</table><br>"
                 f"<table><tr><th>Phrase</th><th>Times</th></tr>{phrases}</table>")
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>heedful session {html.escape(session_id)}</title>
<style>body{{font-family:system-ui,sans-serif;max-width:1100px;margin:2em auto;color:#222}}
table{{border-collapse:collapse}}td,th{{border:1px solid #ccc;padding:4px 10px;text-align:left}}img{{max-width:100%}}
.small{{color:#666;font-size:90%}}</style></head><body>
<h1>Session {html.escape(session_id)}</h1>
<p class="small">robot {html.escape(meta.get('robot_id', '?'))} · bank {html.escape(meta.get('bank', '?'))} ·
started {time.strftime('%Y-%m-%d %H:%M:%S', time.localtime(meta.get('started_at', f.t0)))} · {len(records)} records ·
model {html.escape(f.backend or 'none')}</p>
<p>Triggers: {', '.join(f'{k.replace("_", " ")} {v}' for k, v in counts.items())}.
Answers: {sum(ok for _, ok in f.answers)} right of {len(f.answers)}.</p>
<h2>Latency, as in the paper's Table II</h2>
<table><tr><th>Metric</th><th>This session ({html.escape(platform.machine())})</th><th>n</th></tr>{rows}</table>
<p class="small">The paper's figures (PC / Raspberry Pi 5): TTS question 3.91 / 5.44 s, TTS feedback 1.72 / 3.29 s,
STT 0.93 (Whisper) / 0.08 (Vosk) s, LLM response 0.89 / 0.54 s.</p>
{conversation}
{fallbacks}
{figures}
<p class="small">Only derived numbers, transcripts and the robot's responses are recorded: no camera frame, no audio.</p>
</body></html>"""
    path = store.folder(session_id) / "report.html"
    path.write_text(page, encoding="utf-8")
    return path
