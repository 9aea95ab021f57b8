"""The monitor's drawing (rich) of the classroom's state (``..classroom``),
apart from the bus, so a test can feed it messages and read what it draws.

Text from the bus (a response, a question, a status) is drawn as plain
``Text``, never parsed as markup: a ``[`` in a reply cannot break the screen."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from rich.console import Group
from rich.panel import Panel
from rich.table import Table
from rich.text import Text

from ..classroom import SERVICES, Classroom, Robot


def bar(value: float, width: int = 20) -> str:
    """A bar of ``width`` cells, filled in proportion to ``value`` in 0..1."""
    filled = int(round(max(0.0, min(1.0, value)) * width))
    return "█" * filled + "·" * (width - filled)


@dataclass
class Dashboard:
    """Draws a :class:`Classroom` as one panel per robot."""

    classroom: Classroom = field(default_factory=Classroom)

    def _panel(self, robot_id: str, robot: Robot) -> Panel:
        grid = Table.grid(padding=(0, 2))
        grid.add_column(style="bold")
        grid.add_column()
        up = Text()
        for service in SERVICES:
            up.append(f"{service} ", style="green" if service in robot.alive else "red dim")
        grid.add_row("services", up)
        obs = robot.observation
        if obs is not None:
            grid.add_row("gaze", f"{bar(obs.gaze_on_robot)} {obs.gaze_on_robot:.2f}")
            grid.add_row("face / body", f"{'yes' if obs.face_detected else 'NO'} / {'yes' if obs.body_detected else 'NO'}"
                                        f"   yaw {obs.head_yaw_deg:+.0f}°  pitch {obs.head_pitch_deg:+.0f}°")
            grid.add_row("hand", f"up ({obs.hand_raise_side})" if obs.hand_raised else "down")
            grid.add_row("still for", f"{bar(obs.no_movement_sec / 20)} {obs.no_movement_sec:.0f} s")
        triggers = ", ".join(f"{kind} ({time.time() - t:.0f} s ago)" for t, kind in robot.triggers) or "none yet"
        grid.add_row("triggers", triggers)
        if robot.response is not None:
            r = robot.response
            verdict = f"fallback ({r.fallback_reason})" if r.fallback_used else f"validated, attempt {len(r.attempts)}"
            grid.add_row(
                "last response", Text.assemble(r.text, "\n", (f"{r.trigger_type}: {verdict}, {r.total_sec:.1f} s, {r.model}", "dim"))
            )
        if robot.context is not None:
            c = robot.context
            grid.add_row(
                "quiz",
                Text(f"level {c.level} · {c.correct}/{c.answered} right · {c.state}{' (PAUSED)' if c.paused else ''} · {c.question}"),
            )
        if robot.status is not None:
            battery = f", battery {robot.status.battery:.0%}" if robot.status.battery is not None else ""
            grid.add_row("robot", Text(f"{robot.status.connection} ({robot.status.method}{battery})"))
        if robot.errors:
            grid.add_row("errors", Text(str(robot.errors), style="red"))
        return Panel(grid, title=f"[bold]{robot_id}[/bold]", border_style="cyan")

    def render(self) -> Group:
        """The whole screen: a header line, then a panel per robot."""
        room = self.classroom
        header = Text(
            f"heedful monitor · {len(room.robots)} robots · "
            f"gateway {'up on ' + ', '.join(sorted(room.gateways)) if room.gateways else 'DOWN'}"
        )
        return Group(header, *(self._panel(rid, r) for rid, r in sorted(room.robots.items())))
