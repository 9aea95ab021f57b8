"""The HTML report: the session's story (every question, trigger and turn of talk),
who made the robot's replies, the paper's latency table and the plots, in one
file; beside it ``report.csv`` with the story's rows. A section with nothing
to show is left out, not shown empty."""

from __future__ import annotations

import base64
import html
import io
import platform
import time
import urllib.parse
from pathlib import Path
from typing import Any

from heedful.shared.sessions import SessionStore, private_write
from heedful.shared.voice import Voice, chosen

from .figures import Facts, facts
from .story import SAW, Row, Story, plain, tell

COLOURS = {"hand_raised": "#d62728", "face_absent": "#7f7f7f", "no_answer": "#ff7f0e", "head_turned": "#1f77b4", "no_movement": "#2ca02c",
           "struggling": "#9467bd"}
#: Trigger types as short plot labels (no field names on a teacher's page).
SHORT = {"hand_raised": "hand raised", "face_absent": "face out of view", "no_answer": "no answer",
         "head_turned": "looked away", "no_movement": "sat still", "struggling": "stuck"}


def _label(text: str) -> str:
    """Bus text as a plot label: a ``$`` would start matplotlib's maths markup."""
    return text.replace("$", r"\$")


def _png(fig: Any) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode()


def _verdict_label(verdict: str) -> str:
    return "fitting, said" if verdict == "ok" else plain(verdict).removeprefix("the model's reply ")


def figures(f: Facts) -> list[tuple[str, Any]]:
    """The plots that have something to show, as (title, matplotlib figure); the caller closes them.

    Trigger names sit on the y axis of a lane per type, never as text over the
    plot, so no two labels can overlap however close the triggers are.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    plots = (_seen_plot(f, plt), _timing_plot(f, plt), _replies_plot(f, plt), _quiz_plot(f, plt))
    return [plot for plot in plots if plot is not None]


def _seen_plot(f: Facts, plt: Any) -> tuple[str, Any] | None:
    """Gaze, face and hand over time, with a lane per trigger type."""
    from matplotlib.ticker import FuncFormatter, MultipleLocator

    clock = FuncFormatter(lambda seconds, _pos: _clock(max(0.0, seconds)))
    if f.gaze or f.triggers:
        fig, (gaze_ax, lanes) = plt.subplots(2, 1, figsize=(10, 4.2), sharex=True, gridspec_kw={"height_ratios": [3, 2]})
        if f.gaze:
            gaze_ax.plot([t for t, _ in f.gaze], [g for _, g in f.gaze], color="#1f77b4", lw=1.2, label="gaze on the robot")
        absent = [t for t, present in f.face if not present]
        if absent:
            gaze_ax.scatter(absent, [0.02] * len(absent), marker="|", color="#7f7f7f", s=80, label="no face seen")
        if f.hands:
            gaze_ax.scatter(f.hands, [0.98] * len(f.hands), marker="^", color="#d62728", s=20, label="hand up")
        gaze_ax.set_ylim(0, 1.05)
        gaze_ax.set_ylabel("gaze on robot")
        if gaze_ax.get_legend_handles_labels()[0]:
            gaze_ax.legend(loc="upper center", bbox_to_anchor=(0.5, 1.22), ncol=3, fontsize=8, frameon=False)
        kinds = list(SHORT)
        for t, kind in f.triggers:
            lane = kinds.index(kind) if kind in kinds else len(kinds)
            lanes.scatter([t], [lane], marker="v", s=60, color=COLOURS.get(kind, "black"))
            gaze_ax.axvline(t, color=COLOURS.get(kind, "black"), ls=":", lw=0.8)
        lanes.set_yticks(range(len(kinds)), [SHORT[k] for k in kinds], fontsize=8)
        lanes.set_ylim(-0.6, len(kinds) - 0.4)
        lanes.grid(axis="y", color="#eee")
        lanes.set_xlabel("time into the session (minutes:seconds, as in the table)")
        lanes.xaxis.set_major_formatter(clock)
        span = max([t for t, _ in f.gaze] + [t for t, _ in f.triggers] + [1.0])
        lanes.xaxis.set_major_locator(MultipleLocator(30 if span <= 300 else 60 if span <= 900 else 300))
        fig.align_ylabels()
        return (("What the robot saw, and when it stepped in", fig))
    return None


def _timing_plot(f: Facts, plt: Any) -> tuple[str, Any] | None:
    """How long the robot took: trigger to first sound, and the model end to end."""
    from matplotlib.ticker import MaxNLocator

    timed = [(data, title, colour) for data, title, colour in (
        (f.trigger_to_speech, "trigger to the robot's first sound (s)", "#9467bd"),
        (f.llm_sec, "the model's reply, end to end (s)", "#8c564b"),
    ) if data]
    if timed:
        fig, axes = plt.subplots(1, len(timed), figsize=(5 * len(timed), 2.8), squeeze=False)
        for ax, (data, title, colour) in zip(axes[0], timed, strict=True):
            ax.hist(data, bins=12, color=colour)
            ax.set_title(title, fontsize=9)
            ax.set_ylabel("replies", fontsize=8)
            ax.yaxis.set_major_locator(MaxNLocator(integer=True))
        fig.tight_layout()
        return (("How long the robot took", fig))
    return None


def _replies_plot(f: Facts, plt: Any) -> tuple[str, Any] | None:
    """The checks' verdicts on the model's replies, and model or fallback per trigger."""
    from matplotlib.ticker import MaxNLocator

    if f.verdicts or f.outcome_by_trigger:
        fig, axes = plt.subplots(1, 2, figsize=(11, 3.2), gridspec_kw={"width_ratios": [3, 2]})
        verdicts = sorted(f.verdicts.items(), key=lambda kv: -kv[1])
        axes[0].barh([_label(_verdict_label(k)) for k, _ in verdicts] or ["none"], [v for _, v in verdicts] or [0], color="#17becf")
        axes[0].invert_yaxis()
        axes[0].tick_params(axis="y", labelsize=8)
        axes[0].set_title("every reply the model wrote, as the checks judged it", fontsize=9)
        axes[0].xaxis.set_major_locator(MaxNLocator(integer=True))
        kinds = [k for k in SHORT if k in f.outcome_by_trigger] + sorted(set(f.outcome_by_trigger) - set(SHORT))
        names = [_label(SHORT.get(k, k)) for k in kinds]
        made = [f.outcome_by_trigger[k]["validated"] for k in kinds]
        fell = [f.outcome_by_trigger[k]["fallback"] for k in kinds]
        axes[1].barh(names, made, color="#2ca02c", label="the model's reply")
        axes[1].barh(names, fell, left=made, color="#ff7f0e", label="a fallback")
        axes[1].invert_yaxis()
        axes[1].tick_params(axis="y", labelsize=8)
        axes[1].xaxis.set_major_locator(MaxNLocator(integer=True))
        # Below the bars, never over them.
        axes[1].legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
        axes[1].set_title("what the robot said, by trigger", fontsize=9)
        fig.tight_layout()
        return (("The model's replies and the fallbacks", fig))
    return None


def _quiz_plot(f: Facts, plt: Any) -> tuple[str, Any] | None:
    """The level over the questions, each answer right or wrong."""
    if f.levels:
        fig, ax = plt.subplots(figsize=(10, 2.6))
        ax.step([n for n, _ in f.levels], [lv for _, lv in f.levels], where="post", color="black", label="level")
        for n, ok in f.answers:
            ax.scatter([n], [0.6], marker="o" if ok else "x", color="#2ca02c" if ok else "#d62728", s=30)
        ax.set_ylim(0.4, 3.4)
        ax.set_yticks([1, 2, 3])
        ax.set_ylabel("level")
        ax.set_xlabel("question (o right, x wrong)")
        return (("The quiz: level and answers", fig))
    return None


def _clock(seconds: float) -> str:
    return f"{int(seconds // 60)}:{int(seconds % 60):02d}"


def _row_html(row: Row) -> str:
    e = html.escape
    seconds = "" if row.seconds is None else f"{row.seconds:.1f} s"
    return (f'<tr class="{row.kind}"><td>{_clock(row.at_sec)}</td><td>{e(row.what)}</td><td>{e(row.child)}</td>'
            f"<td>{e(row.outcome)}</td><td>{e(row.robot)}</td><td>{e(row.how)}</td><td>{seconds}</td></tr>")


def _summary(f: Facts, story: Story) -> str:
    questions = story.of("question")
    right = sum(ok for _, ok in f.answers)
    wrong = len(f.answers) - right
    unanswered = max(0, len(questions) - len(f.answers))
    counts = {k: sum(1 for _, kind in f.triggers if kind == k) for k in SHORT}
    triggers = ", ".join(f"{SHORT[k]} {n}" for k, n in counts.items() if n) or "none"
    made = story.made_by()
    talk = len(story.of("talk"))
    parts = [f"{len(questions)} question{'s' if len(questions) != 1 else ''}: {right} right, {wrong} wrong"
             + (f", {unanswered} not answered" if unanswered else "") + "."]
    parts.append(f"The robot stepped in {len(story.of('trigger'))} times ({triggers}).")
    parts.append(f"The child spoke up {talk} time{'s' if talk != 1 else ''} besides answering." if talk else "The child only answered.")
    replies = made["model"] + made["copy"] + made["fallback"]
    if replies:
        parts.append(f"The robot's {replies} replies to triggers and questions: {made['model']} the model's own, "
                     f"{made['copy']} {'near-copy' if made['copy'] == 1 else 'near-copies'} of a voice-file example, "
                     f"{made['fallback']} {'fallback' if made['fallback'] == 1 else 'fallbacks'}.")
    return " ".join(parts)


def _fallbacks(f: Facts) -> str:
    if not f.fallback_reasons:
        return ""
    e = html.escape
    reasons = "".join(
        f"<tr><td>{e(plain(r.split(':', 1)[1]) if ':' in r else plain(r))}</td>"
        f"<td>{e('the gateway' if r.startswith('gateway') else 'the robot')}</td>"
        f"<td>{n}</td></tr>"
        for r, n in sorted(f.fallback_reasons.items(), key=lambda x: -x[1])
    )
    phrases = "".join(f"<tr><td>{e(p)}</td><td>{n}</td></tr>" for p, n in sorted(f.fallback_phrases.items(), key=lambda x: -x[1]))
    times = sum(f.fallback_reasons.values())
    return (
        f"<h2>Fallbacks</h2><p>{times} time{'s' if times != 1 else ''} the robot answered a trigger with a prepared phrase "
        f"from the voice file instead of the model's reply.</p>"
        f"<table><tr><th>Why</th><th>Chosen by</th><th>Times</th></tr>{reasons}</table>"
        f"<table><tr><th>Phrase</th><th>Times</th></tr>{phrases}</table>"
    )


def page(session_id: str, meta: dict[str, Any], records: list[dict[str, Any]], voice: Voice | None) -> tuple[str, Story]:
    """The report's HTML and its story, from a session's records."""
    import matplotlib.pyplot as plt

    e = html.escape
    f = facts(records)
    story = tell(records, voice)
    made = story.made_by()
    started = meta.get("started_at", f.t0)
    length = max((r["at"] for r in records), default=started) - started
    rows = "".join(f"<tr><td>{e(m)}</td><td>{v}</td><td>{n}</td></tr>" for m, v, n in f.table_ii() if n)
    latency = (f"<h2>Latency, as in the paper's Table II</h2><table><tr><th>Metric</th><th>This session ({e(platform.machine())})</th>"
               f"<th>n</th></tr>{rows}</table><p class=\"small\">The paper's figures (PC / Raspberry Pi 5): TTS question 3.91 / 5.44 s, "
               f"TTS feedback 1.72 / 3.29 s, STT 0.93 (Whisper) / 0.08 (Vosk) s, LLM response 0.89 / 0.54 s.</p>") if rows else ""
    made_table = ("<h2>Who made the robot's replies</h2><table><tr><th>The model's own</th><th>Near-copies of a voice-file example</th>"
                  f"<th>Fallbacks</th></tr><tr><td>{made['model']}</td><td>{made['copy']}</td><td>{made['fallback']}</td></tr></table>"
                  "<p class=\"small\">Replies to triggers and to the child's questions. A near-copy is a reply whose words are "
                  "at least 80% those of one example reply in the voice file.</p>") if sum(made.values()) else ""
    timeline = (f'<h2 id="story">What happened, step by step</h2><p class="small">Every question, every time the robot stepped in, and '
                f'every turn of talk. The same rows as a spreadsheet: <a download="{e(session_id)}.csv" '
                f'href="data:text/csv;charset=utf-8,{urllib.parse.quote(story.csv())}">download the CSV</a> '
                f'(also <code>report.csv</code> beside this page).</p>'
                f'<table id="timeline"><tr><th>When</th><th>What happened</th><th>The child</th><th>Outcome</th>'
                f"<th>The robot said</th><th>How the robot's words were made</th><th>Time taken</th></tr>"
                f"{''.join(_row_html(r) for r in story.rows)}</table>"
                '<p class="small">Time taken: for a question, how long the child took to answer; for a trigger, until the '
                "robot's first sound; for a question the child asked, how long the reply took.</p>") if story.rows else ""
    plots = []
    for title, fig in figures(f):
        plots.append(f'<h2>{e(title)}</h2><img alt="{e(title)}" src="data:image/png;base64,{_png(fig)}">')
        plt.close(fig)
    started_text = time.strftime("%Y-%m-%d %H:%M", time.localtime(started)) if started else "?"
    body = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>heedful session {e(session_id)}</title>
<style>body{{font-family:system-ui,sans-serif;max-width:1200px;margin:2em auto;color:#222;padding:0 1em}}
table{{border-collapse:collapse;margin:0.5em 0 1em}}td,th{{border:1px solid #ccc;padding:4px 8px;text-align:left;vertical-align:top}}
th{{background:#f4f4f4}}img{{max-width:100%;display:block;margin:0.5em 0 1.5em}}.small{{color:#666;font-size:90%}}
#timeline{{font-size:92%}}#timeline td:first-child{{white-space:nowrap}}
tr.question td:first-child{{border-left:4px solid #444}}tr.trigger td:first-child{{border-left:4px solid #d62728}}
tr.talk td:first-child{{border-left:4px solid #1f77b4}}</style></head><body>
<h1>Session {e(session_id)}</h1>
<p class="small">robot {e(meta.get('robot_id', '?'))} · bank {e(meta.get('bank', '?'))} · started {started_text} ·
{length / 60:.1f} minutes · {len(records)} records · model {e(f.backend or 'none')}</p>
<p id="summary">{e(_summary(f, story))}</p>
{timeline}
{made_table}
{_fallbacks(f)}
{latency}
{''.join(plots)}
<p class="small">Only derived numbers, transcripts and the robot's responses are recorded: no camera frame, no audio.
This page holds what the child said: keep it with the session's records.</p>
</body></html>"""
    return body, story


def render(session_id: str, store: SessionStore | None = None, voice: Voice | None = None) -> Path:
    """Write ``report.html`` and ``report.csv`` into the session's folder and return the page's path."""
    store = store or SessionStore()
    records = list(store.records(store.require(session_id)))
    if not records:
        raise FileNotFoundError(f"session {session_id} has no records")
    body, story = page(session_id, store.meta(session_id), records, voice or chosen())
    folder = store.folder(session_id)
    # Both hold the child's words: the owner's only (private_write), also when an older report was readable by others.
    for name, text in (("report.csv", story.csv()), ("report.html", body)):
        with private_write(folder / name) as out:
            out.write(text.encode("utf-8"))
    return folder / "report.html"


__all__ = ["COLOURS", "SAW", "figures", "page", "render"]
