"""Common mistakes end in one clear line that names what to do, never a traceback;
a process that cannot reach its router says so (FIRST_WARNING_SEC after its first try) and keeps trying."""

from __future__ import annotations

import os
import pty
import select
import socket
import subprocess
import sys
import time
from pathlib import Path

import zenoh

from heedful.shared import topics
from heedful.shared.bus import Bus, free_port
from heedful.shared.sessions import SessionStore

from .conftest import REPO, wait_for
from .test_sessions import make_session


def heedful(env: dict[str, str], *args: str, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    """Run ``heedful ARGS`` to its end (stdin is not a terminal)."""
    return subprocess.run([sys.executable, "-m", "heedful.services.cli", *args], env=env, capture_output=True, text=True,
                          timeout=timeout, cwd=REPO, stdin=subprocess.DEVNULL)


def one_clear_line(result: subprocess.CompletedProcess[str], *words: str) -> str:
    """The run failed with a message holding ``words`` and no traceback; returns stderr."""
    assert result.returncode != 0, result
    assert "Traceback" not in result.stderr, result.stderr
    for word in words:
        assert word in result.stderr, f"{word!r} not in {result.stderr!r}"
    return result.stderr


def start_router(endpoint: str, env: dict[str, str]) -> subprocess.Popen[str]:
    return subprocess.Popen([sys.executable, "-m", "heedful.services.cli", "router", "--listen", endpoint], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, text=True, cwd=REPO)


def stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()


# the router is not there --------------------------------------------------------

def test_tap_as_a_client_with_no_router_says_so_in_5_s_then_connects_when_it_comes(spawn, heedful_env) -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    tap = spawn("tap", "--mode", "client", "--connect", endpoint)
    # Said FIRST_WARNING_SEC after the first try (the 5 s bound is measured, not timed here: the machine is shared).
    line = tap.wait_stderr("cannot reach the router", timeout=30)
    assert endpoint in line and "heedful router" in line and "still trying" in line
    assert tap.proc.poll() is None, "tap gave up instead of trying again"
    assert not any("Traceback" in line for line in tap.stderr)
    router = start_router(endpoint, heedful_env)
    try:
        tap.wait_stderr("reached the router", timeout=20)
        conf = zenoh.Config()
        conf.insert_json5("mode", '"client"')
        conf.insert_json5("connect/endpoints", f'["{endpoint}"]')
        conf.insert_json5("scouting/multicast/enabled", "false")
        with zenoh.open(conf) as session:
            bus = Bus(session, "quiz", "marty-1")
            from heedful.shared import messages as m

            pause = bus.publisher(topics.QUIZ_PAUSE)
            line = wait_for(lambda: pause.put(m.QuizPause(paused=True, t=time.time())) or tap.lines.get(timeout=0.3),
                            timeout=20, what="the message through tap once the router came")
            assert "quiz.pause" in line
            bus.close()
    finally:
        stop(router)
    assert tap.stop() == 0


def test_a_service_is_ready_only_once_it_reaches_its_router(spawn, heedful_env) -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    service = spawn("engagement", "--connect", endpoint, "--robot-id", "marty-1")
    line = service.wait_stderr("cannot reach the router", timeout=30)
    assert endpoint in line
    assert not any("ready" in line for line in service.stderr), service.stderr
    router = start_router(endpoint, heedful_env)
    try:
        service.wait_stderr("engagement ready for robot marty-1", timeout=20)
        ready = next(i for i, line in enumerate(service.stderr) if "ready for robot" in line)
        reached = next(i for i, line in enumerate(service.stderr) if "reached the router" in line)
        assert reached < ready, service.stderr
        # The router goes: the service says so and keeps running; it comes back: said too.
        stop(router)
        service.wait_stderr("lost the router", timeout=10)
        assert service.proc.poll() is None
        router = start_router(endpoint, heedful_env)
        service.wait_stderr("reached the router at", timeout=20)
    finally:
        stop(router)
    assert service.stop() == 0


def test_an_endpoint_without_a_port_is_named_with_the_fix(heedful_env) -> None:
    for args in (["tap", "--mode", "client", "--connect", "tcp/127.0.0.1"], ["engagement", "--connect", "tcp/127.0.0.1"],
                 ["router", "--listen", "tcp/127.0.0.1"]):
        text = one_clear_line(heedful(heedful_env, *args, timeout=30), "'tcp/127.0.0.1' has no port", "tcp/127.0.0.1:7447")
        assert "Unable to connect" not in text


# each tool's own mistakes --------------------------------------------------------

def test_tap_with_a_bad_key_pattern_shows_a_good_one(heedful_env) -> None:
    result = heedful(heedful_env, "tap", "heedful/**/", timeout=30)
    one_clear_line(result, "'heedful/**/' is not a key pattern", "'heedful/**'")
    assert result.returncode == 2


def test_the_dashboards_port_taken_names_another(heedful_env) -> None:
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        result = heedful(heedful_env, "dashboard", "--port", str(port), timeout=30)
    one_clear_line(result, f"127.0.0.1:{port} is already in use", f"--port {port + 1}")


def test_a_scenario_with_a_toml_syntax_error_says_where(tmp_path: Path, heedful_env) -> None:
    bad = tmp_path / "child.toml"
    bad.write_text('seed = 3\n[[stretch]\nfrom = 0\nstate = "attentive"\n')
    for command in ("student", "demo"):
        one_clear_line(heedful(heedful_env, command, "--scenario", str(bad), timeout=30),
                       f"{bad} is not valid TOML", "line 2", "default.toml")


def test_an_unknown_session_id_names_the_nearest(tmp_path: Path, heedful_env) -> None:
    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path))
    store = SessionStore(tmp_path / "sessions")
    make_session(store, "s-0003cccc", time.time(), tmp_path / "speech-out")
    for args in (["eval", "latency", "s-0003cccd"], ["sessions", "export", "s-0003cccd"], ["report", "s-0003cccd"],
                 ["replay", "s-0003cccd"], ["sessions", "export", "s-0003cccd", "--mcap", str(tmp_path / "x.mcap")],
                 ["sessions", "delete", "s-0003cccd", "--yes"]):
        result = heedful(env, *args)
        one_clear_line(result, "no session 's-0003cccd'", "nearest: s-0003cccc")
        assert result.stdout.strip() == "", f"{args}: {result.stdout!r}"
    one_clear_line(heedful(env, "sessions", "export", "nothere"), "ids look like s-", "the newest is s-0003cccc")
    assert store.ids() == ["s-0003cccc"]


def test_replay_plot_without_a_grid_and_ros2_without_mcap_are_refused(heedful_env) -> None:
    one_clear_line(heedful(heedful_env, "replay", "s-0003cccc", "--plot", "grid.png"), "--plot draws a grid's figure", "--grid")
    one_clear_line(heedful(heedful_env, "sessions", "export", "s-0003cccc", "--ros2"), "--ros2", "--mcap FILE")


# delete and purge guard ----------------------------------------------------------

def test_purge_refuses_nonsense_and_asks_before_it_removes(tmp_path: Path, heedful_env) -> None:
    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path))
    store = SessionStore(tmp_path / "sessions")
    make_session(store, "s-0005eeee", time.time() - 40 * 86400, tmp_path / "speech-out")
    make_session(store, "s-0006ffff", time.time(), tmp_path / "speech-out")
    for nonsense in ("-3", "nan", "inf", "soon"):
        one_clear_line(heedful(env, "sessions", "purge", "--older-than", nonsense), "--older-than")
    assert store.ids() == ["s-0005eeee", "s-0006ffff"]
    asked = heedful(env, "sessions", "purge", "--older-than", "30")  # no terminal to ask on, no --yes
    assert asked.returncode == 1 and "s-0005eeee" in asked.stdout and "s-0006ffff" not in asked.stdout
    assert "--yes" in asked.stderr and store.ids() == ["s-0005eeee", "s-0006ffff"]
    done = heedful(env, "sessions", "purge", "--older-than", "30", "--yes")
    assert done.returncode == 0 and "deleted s-0005eeee" in done.stdout and store.ids() == ["s-0006ffff"]
    assert "nothing to purge" in heedful(env, "sessions", "purge", "--older-than", "30", "--yes").stdout


def talk_on_a_terminal(env: dict[str, str], args: list[str], answer: str) -> tuple[int, str]:
    """Run ``heedful ARGS`` on a pseudo-terminal, answer its question, return (exit code, what it showed)."""
    main, child = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "heedful.services.cli", *args], env=env, cwd=REPO,
                            stdin=child, stdout=child, stderr=child)
    os.close(child)
    shown, deadline, answered = b"", time.monotonic() + 60, False
    try:
        while time.monotonic() < deadline:
            ready, _, _ = select.select([main], [], [], 0.2)
            if ready:
                try:
                    chunk = os.read(main, 4096)
                except OSError:
                    break
                if not chunk:
                    break
                shown += chunk
                if not answered and b"[y/N]" in shown:
                    os.write(main, answer.encode() + b"\n")
                    answered = True
            elif proc.poll() is not None:
                break
        return proc.wait(timeout=10), shown.decode(errors="replace")
    finally:
        os.close(main)
        stop(proc)


def test_delete_shows_the_session_and_asks_on_a_terminal(tmp_path: Path, heedful_env) -> None:
    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path))
    store = SessionStore(tmp_path / "sessions")
    make_session(store, "s-0007abcd", time.time(), tmp_path / "speech-out")
    code, shown = talk_on_a_terminal(env, ["sessions", "delete", "s-0007abcd"], "n")
    assert code == 1 and "s-0007abcd  marty-1" in shown and "nothing removed" in shown
    assert store.ids() == ["s-0007abcd"]
    code, shown = talk_on_a_terminal(env, ["sessions", "delete", "s-0007abcd"], "y")
    assert code == 0 and "deleted s-0007abcd and 1 voice files" in shown
    assert store.ids() == []


def test_sessions_are_listed_and_picked_by_when_they_started(tmp_path: Path, heedful_env) -> None:
    env = dict(heedful_env, HEEDFUL_DATA=str(tmp_path))
    store = SessionStore(tmp_path / "sessions")
    now = time.time()
    # Ids are random: the newest here sorts first by name.
    for session_id, ago in (("s-0000aaaa", 60), ("s-ffff0000", 3 * 3600), ("s-8888bbbb", 86400)):
        make_session(store, session_id, now - ago, tmp_path / "speech-out")
    assert store.ids() == ["s-8888bbbb", "s-ffff0000", "s-0000aaaa"] and store.latest() == "s-0000aaaa"
    listed = [line.split()[0] for line in heedful(env, "sessions", "list").stdout.splitlines()]
    assert listed == ["s-8888bbbb", "s-ffff0000", "s-0000aaaa"]
    bench = subprocess.run([sys.executable, str(REPO / "tests" / "bench" / "voice.py")], env=env, capture_output=True,
                           text=True, timeout=60, cwd=REPO)
    assert "sessions: s-0000aaaa" in bench.stdout, bench.stdout + bench.stderr


def test_help_groups_every_command_once_by_where_it_runs(heedful_env) -> None:
    from heedful.services.cli import COMMANDS

    shown = heedful(heedful_env, "--help").stdout
    headings = [line for line in shown.splitlines() if line.endswith(":") and not line.startswith(" ")]
    assert any("robot" in h for h in headings) and any("GPU host" in h for h in headings) and any("laptop" in h for h in headings)
    listed = [line.split()[0] for line in shown.splitlines() if line.startswith("  ")]
    assert sorted(listed) == sorted(COMMANDS), "a command is missing from the help, or listed twice"
    robot = shown[shown.index("on the robot"):shown.index("on the GPU host")]
    assert "  sensing " in robot and "  dashboard " not in robot
    assert "other commands" not in shown, "a command is in no group: add it to services/cli.py's GROUPS"
