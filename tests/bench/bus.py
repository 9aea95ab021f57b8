"""Bus benchmark (not a test): Observation latency and throughput between two
processes on loopback, and msgspec against the standard json module.

    ./run bench bus [--messages N]

Figures are compared as ratios within one run: the machine is shared and noisy.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import socket
import statistics
import time
import timeit

import msgspec
import zenoh

from heedful.shared import messages as m
from heedful.shared import topics


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def config(mode: str, listen: list[str], connect: list[str]) -> zenoh.Config:
    conf = zenoh.Config()
    conf.insert_json5("mode", f'"{mode}"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("listen/endpoints", json.dumps(listen))
    conf.insert_json5("connect/endpoints", json.dumps(connect))
    return conf


def sample(t: float) -> m.Observation:
    return m.Observation(
        face_detected=True, gaze_on_robot=0.82, head_yaw_deg=-7.3, head_pitch_deg=4.1, head_moving=False,
        body_detected=True, hand_raised=False, hand_raise_side="none", no_movement_sec=2.5, speech_energy=0.05,
        window_start=t - 5, window_end=t, frames=150,
    )


def echo(endpoint: str, ready: mp.Event, done: mp.Event) -> None:
    """The second process: sends every observation straight back."""
    with zenoh.open(config("peer", [], [endpoint])) as session:
        back = session.declare_publisher("bench/pong")
        session.declare_subscriber("bench/ping", lambda s: back.put(s.payload))
        ready.set()
        done.wait()


def latency(session: zenoh.Session, count: int) -> list[float]:
    """Round trips through the echo process, one at a time; one-way is half."""
    encoder = msgspec.msgpack.Encoder()
    decoder = topics.OBSERVATION.decoder
    import queue

    replies: queue.Queue[bytes] = queue.Queue()
    session.declare_subscriber("bench/pong", lambda s: replies.put(s.payload.to_bytes()))
    ping = session.declare_publisher("bench/ping")
    # Warm up until the route exists.
    while True:
        ping.put(encoder.encode(sample(time.time())))
        try:
            replies.get(timeout=0.2)
            break
        except queue.Empty:
            continue
    times = []
    for _ in range(count):
        start = time.perf_counter()
        ping.put(encoder.encode(sample(time.time())))
        decoder.decode(replies.get(timeout=5))
        times.append((time.perf_counter() - start) / 2)
    return times


def throughput(session: zenoh.Session, count: int) -> float:
    """Observations per second through the echo process, sent back to back."""
    import threading

    encoder = msgspec.msgpack.Encoder()
    payload = encoder.encode(sample(time.time()))
    seen = 0
    all_back = threading.Event()

    def on_reply(_s: zenoh.Sample) -> None:
        nonlocal seen
        seen += 1
        if seen >= count:
            all_back.set()

    session.declare_subscriber("bench/pong", on_reply)
    ping = session.declare_publisher("bench/ping", congestion_control=zenoh.CongestionControl.BLOCK)
    time.sleep(0.5)
    start = time.perf_counter()
    for _ in range(count):
        ping.put(payload)
    all_back.wait(timeout=60)
    return seen / (time.perf_counter() - start)


def codec() -> tuple[float, float]:
    """Seconds per encode+decode round trip: msgspec msgpack and stdlib json."""
    obs = sample(time.time())
    encoder, decoder = msgspec.msgpack.Encoder(), topics.OBSERVATION.decoder
    as_dict = msgspec.to_builtins(obs)
    n = 20000
    t_msgspec = timeit.timeit(lambda: decoder.decode(encoder.encode(obs)), number=n) / n
    t_json = timeit.timeit(lambda: json.loads(json.dumps(as_dict)), number=n) / n
    return t_msgspec, t_json


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--messages", type=int, default=2000)
    args = parser.parse_args()
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    ctx = mp.get_context("spawn")
    ready, done = ctx.Event(), ctx.Event()
    with zenoh.open(config("router", [endpoint], [])) as session:
        peer = ctx.Process(target=echo, args=(endpoint, ready, done))
        peer.start()
        ready.wait(30)
        times = latency(session, args.messages)
        rate = throughput(session, args.messages * 5)
        done.set()
        peer.join(10)
    q = statistics.quantiles(times, n=100)
    t_msgspec, t_json = codec()
    print(f"Observation between two processes on loopback ({args.messages} round trips, one-way = half):")
    print(f"  latency p50 {q[49] * 1e6:8.1f} us   p99 {q[98] * 1e6:8.1f} us")
    print(f"  throughput {rate:10.0f} messages/s (echoed back, {args.messages * 5} sent)")
    print(
        f"  payload    {len(msgspec.msgpack.encode(sample(0)))} bytes msgpack, {len(json.dumps(msgspec.to_builtins(sample(0))))} bytes json"
    )
    print("encode+decode per message:")
    print(f"  msgspec msgpack (typed, validated) {t_msgspec * 1e6:6.2f} us")
    print(f"  stdlib json (untyped dict)         {t_json * 1e6:6.2f} us")
    print(f"  json / msgspec ratio               {t_json / t_msgspec:6.1f}x")


if __name__ == "__main__":
    main()
