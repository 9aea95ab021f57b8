"""Settings for a replay: ``name=value`` changes, grids of them, and the table and figure of a grid."""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import msgspec

from heedful.services.engagement.config import EngagementConfig
from heedful.shared import messages as m
from heedful.shared.config import convert
from heedful.shared.errors import ConfigError

from .engine import Fired, Session, pair, replay

#: A replayed trigger this close to a recorded one is the same trigger: the
#: replay takes each message when the session's clocks say it arrived, the
#: live service when it did, a few milliseconds (up to 0.12 s on a stalled
#: machine) apart, and a trigger waiting for the robot to stop talking moves with it.
SAME_SEC = 0.5


#: Short names a teacher can use; any field of ``[engagement]`` works too (``cooldown_sec.face_absent``).
ALIASES = {
    "face_absent": "face_absent_sec",
    "no_answer": "no_answer_sec",
    "no_movement": "no_movement_sec",
    "gaze": "gaze_threshold",
    "cooldown": "cooldown_sec",
    "wrong_streak": "struggling.wrong_streak",
    "slow_ratio": "struggling.slow_ratio",
    "frowning": "struggling.frowning",
    "quiet": "struggling.quiet_sec",
    "tired": "tired_eyes_closed_sec",
}


def parse_value(text: str, where: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ConfigError(where, f"{text!r} is not a number") from None


def changed(config: EngagementConfig, changes: dict[str, float]) -> EngagementConfig:
    """``config`` with ``changes`` (short or dotted names); a bad name or value names the field."""
    data = msgspec.to_builtins(config)
    for name, value in changes.items():
        path = ALIASES.get(name, name).split(".")
        if path == ["cooldown_sec"]:  # one value for every type's cooldown
            data["cooldown_sec"] = {kind: value for kind in data["cooldown_sec"]}
            continue
        table = data
        for part in path[:-1]:
            if not isinstance(table.get(part), dict):
                raise ConfigError(f"engagement.{name}", "no such table")
            table = table[part]
        if path[-1] not in table:
            raise ConfigError(f"engagement.{name}", f"no such setting; known: {', '.join([*ALIASES, *data])}")
        table[path[-1]] = value
    return convert(data, EngagementConfig, "engagement")


def parse_changes(items: Sequence[str]) -> dict[str, float]:
    """``["face_absent=2", "gaze=0.25"]`` as a dict."""
    out = {}
    for item in items:
        name, eq, value = item.partition("=")
        if not eq:
            raise ConfigError(item, "write NAME=VALUE")
        out[name] = parse_value(value, f"engagement.{name}")
    return out


def parse_grid(items: Sequence[str]) -> list[dict[str, float]]:
    """``["face_absent=2,3,5", "gaze=0.2,0.3"]`` as every combination (none without items)."""
    if not items:
        return []
    axes = []
    for item in items:
        name, eq, values = item.partition("=")
        if not eq or not values:
            raise ConfigError(item, "write NAME=V1,V2,...")
        axes.append([(name, parse_value(v, f"engagement.{name}")) for v in values.split(",")])
    return [dict(combo) for combo in itertools.product(*axes)]


@dataclass
class Row:
    """One setting of a grid, over every session."""

    label: str
    per_minute: dict[str, float]
    earlier: int
    later: int
    added: int
    dropped: int


def run_grid(sessions: list[tuple[Session, EngagementConfig]], grid: list[dict[str, float]], same_sec: float = 0.05) -> list[Row]:
    """Each setting's triggers per minute by type, and how they moved against each session's own settings.

    Both sides are replays on the same clock, so a trigger moved by more than ``same_sec`` moved.
    """
    minutes = sum(s.minutes for s, _ in sessions)
    baseline = [replay(session, config) for session, config in sessions]
    rows = []
    for changes in grid:
        counts = {kind: 0 for kind in m.TRIGGER_TYPES}
        earlier = later = added = dropped = 0
        for (session, config), base in zip(sessions, baseline, strict=True):
            fired = replay(session, changed(config, changes))
            for f in fired:
                counts[f.type] += 1
            for a, b in pair(base, fired):
                if a is None:
                    added += 1
                elif b is None:
                    dropped += 1
                elif b.t < a.t - same_sec:
                    earlier += 1
                elif b.t > a.t + same_sec:
                    later += 1
        label = " ".join(f"{k}={v:g}" for k, v in changes.items())
        rows.append(Row(label, {k: v / minutes for k, v in counts.items()}, earlier, later, added, dropped))
    return rows


def table(rows: list[Row]) -> str:
    """The grid as a text table."""
    kinds = list(m.TRIGGER_TYPES)
    width = max([len("setting"), *(len(r.label) for r in rows)])
    head = f"{'setting':<{width}}  " + "  ".join(f"{k:>11}" for k in kinds) + f"  {'all/min':>7}  earlier  later  new  gone"
    lines = ["triggers per minute by type; earlier/later/new/gone against the sessions' own settings", head]
    for r in rows:
        lines.append(f"{r.label:<{width}}  " + "  ".join(f"{r.per_minute[k]:>11.2f}" for k in kinds)
                     + f"  {sum(r.per_minute.values()):>7.2f}  {r.earlier:>7}  {r.later:>5}  {r.added:>3}  {r.dropped:>4}")
    return "\n".join(lines)


def plot(rows: list[Row], path: Path) -> Path:
    """The grid as a figure: triggers per minute by type for each setting."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    kinds = list(m.TRIGGER_TYPES)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.6 * len(rows) + 3), 4.5))
    bottom = [0.0] * len(rows)
    for kind in kinds:
        values = [r.per_minute[kind] for r in rows]
        ax.bar(range(len(rows)), values, bottom=bottom, label=kind)
        bottom = [b + v for b, v in zip(bottom, values, strict=True)]
    ax.set_xticks(range(len(rows)), [r.label for r in rows], rotation=45, ha="right", fontsize=8)
    ax.set_ylabel("triggers per minute")
    ax.set_title("What each setting would have fired")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def side_by_side(session: Session, fired: list[Fired], label: str) -> tuple[str, bool]:
    """What fired next to what ``label`` would fire; and whether they are the same triggers."""
    rows = pair(session.fired, fired)
    lines = [f"session {session.session_id} ({session.minutes:.1f} min): {len(session.fired)} fired; with {label}: {len(fired)}",
             f"{'time':>8}  {'fired':<12}  {'would fire':<12}  {'moved':>7}"]
    shifts = [abs(b.t - a.t) for a, b in rows if a and b]
    same = all(a and b for a, b in rows) and all(s <= SAME_SEC for s in shifts)
    for a, b in rows:
        t = (a or b).t - session.started_at  # type: ignore[union-attr]
        moved = f"{b.t - a.t:+.2f}s" if a and b else ""
        lines.append(f"{t:>7.1f}s  {(a.type if a else '-'):<12}  {(b.type if b else '-'):<12}  {moved:>7}")
    lines.append(f"same triggers as fired: {'yes' if same else 'no'}" + (f" (largest shift {max(shifts):.2f} s)" if shifts else ""))
    return "\n".join(lines), same
