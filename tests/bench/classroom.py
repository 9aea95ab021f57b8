"""A classroom on one host (not a test; issue 30): N simulated robots, 1 and 2 gateways, the embedded model.

    .venv/bin/python tests/bench/classroom.py                       # N = 1, 5, 10, 20, 30; 1 and 2 gateways
    .venv/bin/python tests/bench/classroom.py --robots 10 --gateways 2 --seconds 40
    .venv/bin/python tests/bench/classroom.py --robots 10 --gateways 2 --kill   # kill one gateway half-way
    .venv/bin/python tests/bench/classroom.py --robots 10 --gateways 1 --slots 2  # two embedded servers per gateway
    .venv/bin/python tests/bench/classroom.py --routing   # what QueryTarget.BEST_MATCHING does with two gateways

Each robot is the real engagement state machine (``EngagementManager``) fed
by the student simulator's child (``services/tools/student``, the demo's
scenario, each robot at its own offset in it, looped) at 4 Hz, with speech
taken to last 2 s; all robots live in this one process, on one Zenoh session
to a real router on loopback. The gateways are real ``heedful gateway``
processes, each with its own embedded llama.cpp server (default settings).

Per row: triggers/s; trigger -> reply ready (the first speakable response,
partial or whole) p50/p95, for hand raises and head turns and for all;
fallbacks (the gateway's, and the robot's own when no response came in its
5 s); work shed before the model, by kind; CPU per gateway (its process and
its model servers, in cores) and per reply; the gateway's overhead beyond the
backend (arrival at the robot minus time in the model and queued for it), p50
and p99, for hand raises and head turns (one raised while its reply was being
made ahead may first wait for that one: that making's time, counted apart), and the same
in its parts: the bus to the gateway, the gateway's own time beyond the
model (its checks of each reply, by far the most of it), the bus back;
those served from a reply made ahead (issue 25) are shown apart, trigger
to arrival whole, as their model time came before the trigger.
With ``--kill``: triggers answered twice, triggers without any answer or
fallback, and how long after the kill the killed gateway's robots were first
answered by the other. The machine is shared: the load is printed with each row.
"""

from __future__ import annotations

import argparse
import collections
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

import zenoh  # noqa: E402

from heedful.services.engagement.config import EngagementConfig  # noqa: E402
from heedful.services.engagement.manager import EngagementManager  # noqa: E402
from heedful.services.gateway.ownership import owner_of  # noqa: E402
from heedful.services.tools.student.__main__ import Child  # noqa: E402
from heedful.services.tools.student.scenario import load_scenario  # noqa: E402
from heedful.shared import messages as m  # noqa: E402
from heedful.shared import topics  # noqa: E402
from heedful.shared.bus import Bus, free_port  # noqa: E402

ACTIVE = ("hand_raised", "head_turned")
SPEECH_SEC = 2.0
RATE_HZ = 4.0


def loopback(mode: str, *, listen: list[str] | None = None, connect: list[str] | None = None) -> zenoh.Config:
    import json

    conf = {
        "mode": mode,
        "scouting": {"multicast": {"enabled": False}},
        "listen": {"endpoints": listen or []},
        "connect": {"endpoints": connect or []},
    }
    return zenoh.Config.from_json5(json.dumps(conf))


def cpu_seconds(pid: int) -> float:
    """User + system CPU seconds of ``pid`` and its children (the embedded servers)."""
    tick = os.sysconf("SC_CLK_TCK")
    total = 0.0
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(stat.parent.name) == pid or int(fields[1]) == pid:
            total += (int(fields[11]) + int(fields[12])) / tick
    return total


class Gateway:
    """One ``heedful gateway`` process."""

    def __init__(self, name: str, router: str, data: Path, slots: int) -> None:
        self.name = name
        config = data / f"{name}.toml"
        config.write_text(f"[gateway]\nembedded_slots = {slots}\n")
        env = dict(os.environ, HEEDFUL_DATA=str(data / name), HEEDFUL_ZENOH_CONFIG=str(REPO / "zenoh.json5"))
        env.pop("HEEDFUL_CONFIG", None)
        # A restarted gateway (after --kill) writes a new log: the killed one's stays to be read.
        logs = (data / f"{name}{f'.{i}' if i else ''}.log" for i in range(100))
        self.log = open(next(log for log in logs if not log.exists()), "w+")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "heedful.services.cli", "gateway", "--connect", router, "--robot-id", name, "--config", str(config)],
            stdout=self.log,
            stderr=subprocess.STDOUT,
            env=env,
            cwd=REPO,
        )

    def wait_serving(self, timeout: float = 300.0) -> None:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            self.log.seek(0)
            if "gateway serving" in self.log.read():
                return
            if self.proc.poll() is not None:
                raise SystemExit(f"{self.name} exited; see {self.log.name}")
            time.sleep(0.5)
        raise SystemExit(f"{self.name} did not start in {timeout:.0f} s")

    def stop(self) -> None:
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()


@dataclass
class Fired:
    robot: str
    kind: str
    at: float
    ready: float | None = None
    finals: list[m.LLMResponse] = field(default_factory=list)
    arrived: float | None = None
    robot_fallback: bool = False
    #: When the robot stopped waiting for a response (answered, fell back, or dropped it).
    closed: float | None = None


class Robot:
    """One robot: the real engagement state machine fed by a simulated child."""

    def __init__(self, robot_id: str, session: zenoh.Session, offset: float, seed: int, bench: Bench) -> None:
        scenario = load_scenario("default")
        self.robot_id = robot_id
        self.child = Child(scenario)
        self.child.rng = random.Random(seed)
        self.length = max(s.start for s in scenario.stretch) + 20.0
        self.offset = offset
        self.manager = EngagementManager(EngagementConfig(), robot_id)
        self.bus = Bus(session, "engagement", robot_id, alive=False)
        self.out = {t: self.bus.publisher(t) for t in (topics.TRIGGER, topics.PENDING)}
        self.inbox: collections.deque[m.Message] = collections.deque()
        self.bench = bench
        for topic in (topics.RESPONSE, topics.PREPARED):
            self.bus.subscribe(topic, self._received)
        self.speaking: list[tuple[float, str]] = []
        # Each robot's quiz at its own pace: a new question every 25 s, not all at the same moment.
        self.question_at = time.time() - random.Random(seed).uniform(0, 25.0)

    def _received(self, item) -> None:  # noqa: ANN001
        now = time.time()
        msg = item.msg
        if isinstance(msg, m.LLMResponse):
            fired = self.bench.fired.get(msg.trigger_id)
            if fired is not None:
                if fired.ready is None:
                    fired.ready = now
                if not msg.partial:
                    fired.finals.append(msg)
                    fired.arrived = fired.arrived or now
        self.inbox.append(msg)  # the deque is safe between Zenoh's thread and the loop

    def step(self, now: float, t0: float) -> None:
        t = (now - t0 + self.offset) % self.length
        out = []
        while self.inbox:
            out += self.manager.handle(self.inbox.popleft(), now)
        if now - self.question_at > 25.0:  # a new question every 25 s, so no_answer can fire
            self.question_at = now
            out += self.manager.handle(
                m.QuizContext(
                    session_id="s-0000beef",
                    state="waiting",
                    question="What is 7 plus 5?",
                    accepted_answers=["12"],
                    topic="addition",
                    level=1,
                    spoken_at=now,
                    t=now,
                ),
                now,
            )
        out += self.manager.handle(self.child.observation(t, now), now)
        for done_at, say_id in [s for s in self.speaking if s[0] <= now]:
            self.speaking.remove((done_at, say_id))
            out += self.manager.handle(m.SpeechState(say_id=say_id, state="finished", priority="engagement", requested_at=now, t=now), now)
        for trigger_id, fired in self.bench.fired.items():
            if fired.robot == self.robot_id and fired.closed is None and trigger_id not in self.manager.pending:
                fired.closed = now
        for msg in out:
            if isinstance(msg, m.Trigger):
                self.bench.fired[msg.id] = Fired(self.robot_id, msg.type, time.time())
                self.out[topics.TRIGGER].put(msg)
            elif isinstance(msg, m.PendingTrigger):
                self.out[topics.PENDING].put(msg)
            elif isinstance(msg, m.SayRequest):
                if msg.fallback == "response_timeout" and msg.about in self.bench.fired:
                    self.bench.fired[msg.about].robot_fallback = True
                self.manager.handle(
                    m.SpeechState(say_id=msg.id, state="started", priority="engagement", requested_at=now, started_at=now, t=now), now
                )
                self.speaking.append((now + SPEECH_SEC, msg.id))


class Bench:
    """Robots and the statuses of the gateways."""

    def __init__(self, session: zenoh.Session) -> None:
        self.session = session
        self.fired: dict[str, Fired] = {}
        self.shed: dict[str, dict[str, int]] = {}
        self._status = session.declare_subscriber(topics.GATEWAY_STATUS.every_robot(), self._on_status)

    def _on_status(self, sample: zenoh.Sample) -> None:
        status = topics.GATEWAY_STATUS.decoder.decode(sample.payload.to_bytes())
        self.shed[status.gateway_id] = dict(status.shed)

    def streaming(self, owner: str, names: set[str]) -> bool:
        """Whether ``owner`` has a reply under way whose first sentence is out and whose whole is not."""
        return any(f.ready is not None and not f.finals and owner_of(f.robot, names) == owner for f in list(self.fired.values()))

    def run(
        self, robots: list[Robot], seconds: float, kill: Gateway | None = None, names: set[str] | None = None
    ) -> tuple[float, float | None]:
        """Step the robots at 4 Hz for ``seconds``; with ``kill``, SIGKILL it after half-way, once it has a reply
        streaming (at three quarters at the latest). Returns (start, kill time)."""
        t0 = time.time()
        killed_at = None
        while (now := time.time()) - t0 < seconds:
            due = now - t0 >= seconds / 2 and (self.streaming(kill.name, names or set()) or now - t0 >= 0.75 * seconds) if kill else False
            if kill is not None and killed_at is None and due:
                kill.proc.send_signal(signal.SIGKILL)
                killed_at = time.time()
            for robot in robots:
                robot.step(now, t0)
            time.sleep(max(0.0, 1 / RATE_HZ - (time.time() - now)))
        # Let the last answers (or the robots' fallbacks) come in; what fires now is not counted.
        end = time.time() + EngagementConfig().response_timeout_sec + 1.5
        while time.time() < end:
            for robot in robots:
                robot.step(time.time(), t0)
            time.sleep(1 / RATE_HZ)
        return t0, killed_at


def pct(values: list[float], q: float) -> float:
    if not values:
        return float("nan")
    values = sorted(values)
    return values[min(len(values) - 1, int(round(q * (len(values) - 1))))]


def row(
    bench: Bench,
    fired: list[Fired],
    seconds: float,
    gateways: list[Gateway],
    cpu: dict[str, float],
    shed0: dict[str, dict[str, int]],
    label: str,
) -> None:
    replies = [f for f in fired if f.finals]
    ready = [f.ready - f.at for f in fired if f.ready is not None]
    active = [f.ready - f.at for f in fired if f.ready is not None and f.kind in ACTIVE]
    gateway_fallbacks = sum(f.finals[0].fallback_used for f in replies)
    robot_fallbacks = sum(f.robot_fallback and not f.finals for f in fired)
    fallback_pct = 100 * (gateway_fallbacks + robot_fallbacks) / max(1, len(fired))
    # Hand raises and head turns only: a timed trigger may first wait for its reply being prepared (time in the model, not in the gateway).
    # A reply made ahead (issue 25) has its model time before the trigger: it is shown apart, trigger to arrival whole.
    ahead = [1000 * (f.arrived - f.at) for f in replies if f.arrived is not None and f.kind in ACTIVE and f.finals[0].prepared]
    timed = [(f, f.finals[0]) for f in replies
             if f.arrived is not None and f.kind in ACTIVE and f.finals[0].attempts and not f.finals[0].prepared]
    # A hand raised while its reply was being made ahead first waits for that one (``prepared_wait_sec``): its
    # making's time, shown apart below, not this reply's gateway time.
    overhead = [1000 * (f.arrived - f.at - r.backend_sec - r.queued_sec - r.prepared_wait_sec) for f, r in timed]  # type: ignore[operator]
    waits = [1000 * r.prepared_wait_sec for _, r in timed if r.prepared_wait_sec]
    # The same overhead in its three parts, each from one clock (one machine): robot -> gateway on the bus, the gateway's
    # own time beyond the model (prompt, checks, its loop), gateway -> robot on the bus.
    parts = {
        "bus to the gateway": [1000 * (r.received_at - f.at) for f, r in timed],
        "in the gateway beyond the model": [1000 * (r.total_sec - r.backend_sec - r.queued_sec - r.prepared_wait_sec) for f, r in timed],
        # Of the gateway's own: the waits for checks once the model was done (the rest is the prompt, the slot, its loop).
        "of it waiting for checks": [1000 * sum(a.check_sec for a in r.attempts) for f, r in timed],
        "bus back": [1000 * (f.arrived - r.t) for f, r in timed],  # type: ignore[operator]
    }
    shed: collections.Counter[str] = collections.Counter()
    for name, counts in bench.shed.items():
        for kind, n in counts.items():
            shed[kind] += n - shed0.get(name, {}).get(kind, 0)
    load = os.getloadavg()[0]
    cores = {g.name: cpu[g.name] / seconds for g in gateways}
    per_reply = sum(cpu.values()) / max(1, len(replies))
    print(
        f"{label:<16} {len(fired) / seconds:6.2f} {pct(active, 0.5):6.2f} {pct(active, 0.95):6.2f}"
        f" {pct(ready, 0.5):6.2f} {pct(ready, 0.95):6.2f}"
        f" {fallback_pct:5.0f}% ({gateway_fallbacks}+{robot_fallbacks}/{len(fired)})"
        f"  {' '.join(f'{k}={v}' for k, v in sorted(shed.items()) if v) or '-':<24}"
        f" {' '.join(f'{c:.2f}' for c in cores.values()):<10} {per_reply:6.2f}"
        f" {pct(overhead, 0.5):6.1f} {pct(overhead, 0.99):7.1f}  {load:4.1f}",
        flush=True,
    )
    shown = ", ".join(f"{k} {pct(v, 0.5):.1f}/{pct(v, 0.99):.1f}" for k, v in parts.items())
    print(f"  overhead parts, ms p50/p99 (n={len(timed)}, made when fired): {shown}; first waited for the reply being made ahead:"
          f" {len(waits)}, ms p50/p99 {pct(waits, 0.5):.0f}/{pct(waits, 0.99):.0f}")
    print(f"  hand raises and head turns served from a reply made ahead: {len(ahead)} of {len(active)}, trigger -> reply at the robot"
          f" ms p50/p99 {pct(ahead, 0.5):.1f}/{pct(ahead, 0.99):.1f} (the bus both ways, the check against the fired snapshot,"
          " and any wait for a reply still being made)")


def routing(queries: int = 100) -> None:
    """What Zenoh's own routing does with two gateways' complete queryables (why ownership.py hashes instead)."""
    router = f"tcp/127.0.0.1:{free_port()}"
    with zenoh.open(loopback("router", listen=[router])):
        peers = [zenoh.open(loopback("peer", connect=[router], listen=["tcp/127.0.0.1:0"])) for _ in range(2)]
        hits: collections.Counter[str] = collections.Counter()

        def answer(name: str):  # noqa: ANN202
            def on_query(query: zenoh.Query) -> None:
                hits[name] += 1
                query.reply(str(query.key_expr), name.encode())
                query.drop()

            return on_query

        queryables = [
            peer.declare_queryable(topics.RESPONSE_REQUEST.every_robot(), answer(f"gw-{i}"), complete=True) for i, peer in enumerate(peers)
        ]
        time.sleep(1.0)
        with zenoh.open(loopback("client", connect=[router])) as client:
            for target in ("BEST_MATCHING", "ALL_COMPLETE"):
                hits.clear()
                replies = 0
                for i in range(queries):
                    replies += sum(
                        r.ok is not None
                        for r in client.get(
                            topics.RESPONSE_REQUEST.key(f"table-{i % 30:02d}"), target=getattr(zenoh.QueryTarget, target), timeout=2.0
                        )
                    )
                print(f"QueryTarget.{target}: {queries} queries for 30 robots reached {dict(hits)}; {replies} replies")
        for queryable in queryables:
            queryable.undeclare()
        for peer in peers:
            peer.close()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, action="append", help="N (repeatable; default 1, 5, 10, 20, 30)")
    parser.add_argument("--gateways", type=int, action="append", help="gateways (repeatable; default 1 and 2)")
    parser.add_argument("--seconds", type=float, default=45.0, help="seconds per row")
    parser.add_argument("--slots", type=int, default=1, help="embedded servers per gateway (its parallel slots)")
    parser.add_argument("--kill", action="store_true", help="kill one of the gateways half-way through each row")
    parser.add_argument("--routing", action="store_true", help="only measure Zenoh's QueryTarget routing between two queryables")
    args = parser.parse_args()
    if args.routing:
        routing()
        return
    # Stopped (kill, timeout): the finally below stops the gateways, which would go on serving nobody otherwise.
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))
    counts = args.robots or [1, 5, 10, 20, 30]
    gateway_counts = args.gateways or [1, 2]
    router = f"tcp/127.0.0.1:{free_port()}"
    data = Path(tempfile.mkdtemp(prefix="heedful-classroom-"))
    print(f"classroom bench: {args.seconds:.0f} s per row, slots {args.slots}, embedded model, {os.cpu_count()} cores; logs in {data}")
    print(
        f"{'robots/gateways':<16} {'trig/s':>6} {'act50':>6} {'act95':>6} {'all50':>6} {'all95':>6} {'fallbacks':>16}  "
        f"{'shed':<24} {'cores/gw':<10} {'cpu/r':>6} {'ovh50':>6} {'ovh99ms':>7}  load"
    )
    with (
        zenoh.open(loopback("router", listen=[router])),
        zenoh.open(loopback("peer", connect=[router], listen=["tcp/127.0.0.1:0"])) as session,
    ):
        bench = Bench(session)
        for n_gateways in gateway_counts:
            gateways: list[Gateway] = []
            try:
                gateways.extend(Gateway(f"gw-{i}", router, data, args.slots) for i in range(1, n_gateways + 1))
                for gateway in gateways:
                    gateway.wait_serving()
                time.sleep(1.0)
                for n in counts:
                    robots = [Robot(f"table-{n:02d}-{i:02d}", session, offset=i * 37.0, seed=i, bench=bench) for i in range(n)]
                    time.sleep(0.5)
                    before = {g.name: cpu_seconds(g.proc.pid) for g in gateways}
                    shed0 = {k: dict(v) for k, v in bench.shed.items()}
                    bench.fired.clear()
                    victim = gateways[0] if args.kill and len(gateways) > 1 else None
                    started, killed = bench.run(robots, args.seconds, kill=victim, names={g.name for g in gateways})
                    cpu = {g.name: cpu_seconds(g.proc.pid) - before[g.name] for g in gateways if g.proc.poll() is None}
                    fired = [f for f in bench.fired.values() if f.at <= started + args.seconds]
                    live = [g for g in gateways if g.proc.poll() is None]
                    row(bench, fired, args.seconds, live, cpu, shed0, f"{n}/{n_gateways}")
                    if killed is not None:
                        report_kill(fired, killed, [g.name for g in gateways], victim.name, [g for g in gateways if g is not victim])  # type: ignore[union-attr]
                        gateways[0] = Gateway(victim.name, router, data, args.slots)  # type: ignore[union-attr]
                        gateways[0].wait_serving()
                    for robot in robots:
                        robot.bus.close()
            finally:
                signal.signal(signal.SIGTERM, signal.SIG_IGN)  # a second one must not cut the clean-up short
                for gateway in gateways:
                    gateway.stop()
                signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))


def moved_after(survivors: list[Gateway], victim: str, killed: float) -> float | None:
    """Seconds from the kill to the survivor's log line saying the victim left (its robots are then the survivor's)."""
    import datetime

    for gateway in survivors:
        gateway.log.seek(0)
        for line in gateway.log.read().splitlines():
            if f"gateway {victim} left" in line:
                stamp = datetime.datetime.strptime(line[:23], "%Y-%m-%d %H:%M:%S,%f").timestamp()
                return stamp - killed
    return None


def report_kill(fired: list[Fired], killed: float, names: list[str], victim: str, survivors: list[Gateway]) -> None:
    """Twice, lost and moved for a row with a killed gateway; each trigger that ended without a whole reply, and why."""
    owner = {f.robot: owner_of(f.robot, set(names)) for f in fired}
    twice = sum(len(f.finals) > 1 for f in fired)
    # Lost: no whole reply and no robot fallback. A trigger the robot dropped for a raised hand is not lost: it says so
    # in its log, and the hand's own trigger is answered.
    unanswered = [f for f in fired if not f.finals and not f.robot_fallback]
    dropped = [f for f in unanswered if f.ready is None and f.closed is not None]
    lost = [f for f in unanswered if f not in dropped]
    theirs = [f for f in fired if owner[f.robot] == victim and f.at >= killed]
    served = sum(bool(f.finals) for f in theirs)
    in_flight = [f for f in fired if owner[f.robot] == victim and f.at < killed and (f.arrived or killed + 1) > killed]
    streaming = [f for f in in_flight if f.ready is not None and f.ready < killed]
    moved = moved_after(survivors, victim, killed)
    print(
        f"  kill of {victim}: answered twice {twice}, lost {len(lost)} of {len(fired)} ({len(dropped)} dropped by the robot for a"
        f" raised hand); its robots moved {moved if moved is None else f'{moved:.2f} s'} after the kill; their {len(theirs)} later"
        f" triggers: {served} answered by the survivor; in flight at the kill: {len(in_flight)}, {len(streaming)} of them streaming"
        f" ({sum(bool(f.finals) for f in in_flight)} answered by the survivor, {sum(bool(f.finals) for f in streaming)} of those"
        f" streaming; {sum(f.robot_fallback and not f.finals for f in in_flight)} robot fallbacks)"
    )
    for f in unanswered:
        why = ("first sentence only, no whole reply" if f.ready is not None else
               "still waiting at the end" if f.closed is None else f"dropped by the robot after {f.closed - f.at:.2f} s")
        print(f"    no answer: {f.kind} on {f.robot} (owner {owner[f.robot]}) at kill{f.at - killed:+.2f} s: {why}")


if __name__ == "__main__":
    main()
