"""A real OpenAI-compatible HTTP server on loopback that misbehaves on purpose.

Faults are only for injecting failures; every test of what the model says
runs against the real llama.cpp server with the real model.
"""

from __future__ import annotations

import http.server
import json
import threading
import time

#: Good replies per moment (the checker judges a reply by the moment it answers), rotating: the gateway rightly refuses a repeat.
GOOD: dict[str, tuple[str, ...]] = {
    "hand_raised": ("I see your hand up! What would you like to ask me?", "Yes, your hand is up. Go ahead, I am listening.",
                    "You have a question? Tell me, I am all ears."),
    "head_turned": ("Please look over here and tell me your question.", "Eyes on me, then tell me what you would like to try.",
                    "Can you look back at me? You are doing really well."),
    "no_answer": ("Take your time. Tell me your best guess when you are ready.", "No rush. What do you think the answer might be?",
                  "Have a think, then tell me what you would try."),
    "face_absent": ("Are you still there? Come back when you are ready!", "I cannot see you right now. Please come back to me.",
                    "Where did you go? I will wait for you here."),
    "struggling": ("That one was tricky. Shall we try it together, one step at a time?",
                   "Hard ones make our brains grow. Let us take it slowly.", "You are doing fine. Let us look at it again together."),
    "no_movement": ("You have been very still. Shall we stretch our arms?", "Are you okay? Let us wiggle our fingers together.",
                    "Time for a little stretch, then we keep going!"),
}
OK_ANSWERS = tuple(reply for replies in GOOD.values() for reply in replies)


def _moment(body: dict) -> str:
    """Which trigger a request is for, from the situation line of its prompt (the built-in voice's)."""
    from heedful.shared.voice import builtin

    text = json.dumps(body)
    voice = builtin()
    for kind in GOOD:
        if voice.of(kind).situation[:40] in text:
            return kind
    return "head_turned"


def _example(kind: str, number: int) -> str:
    """The built-in voice's examples of ``kind``, rotating."""
    from heedful.shared.voice import builtin

    examples = builtin().of(kind).examples
    return examples[number % len(examples)].reply


class FaultServer:
    """Serves ``/v1/chat/completions`` in one of several modes, switchable at run time."""

    MODES = ("ok", "slow", "pause", "stall", "http500", "garbage", "long", "field_name", "answer", "copy")

    def __init__(self, mode: str = "ok", port: int = 0) -> None:
        self.mode = mode
        #: How long "slow" takes before answering well, and "pause" between a good reply's first sentence and the rest.
        self.slow_sec = 0.3
        self.requests: list[dict] = []
        #: When set, requests after this many are answered well whatever the mode (a fault that passes).
        self.ok_after: int | None = None
        #: When set, the modes of the requests in order (the last stands for any after): a reply that passes, then faults.
        self.script: list[str] = []
        self.stop_stalling = threading.Event()
        server = self

        class Handler(http.server.BaseHTTPRequestHandler):
            def log_message(self, *_args: object) -> None:
                pass

            def do_GET(self) -> None:
                self._send(200, {"object": "list", "data": [{"id": "fault-model"}]})

            def do_POST(self) -> None:
                body = json.loads(self.rfile.read(int(self.headers.get("content-length", 0))))
                server.requests.append(body)
                mode = server.mode if server.ok_after is None or len(server.requests) <= server.ok_after else "ok"
                if server.script:
                    mode = server.script[min(len(server.requests), len(server.script)) - 1]
                if mode == "stall":
                    server.stop_stalling.wait(30)
                    return
                if mode == "slow":
                    time.sleep(server.slow_sec)
                    mode = "ok"
                pause = server.slow_sec if mode == "pause" else 0.0
                if mode == "pause":
                    mode = "ok"
                if mode == "http500":
                    self._send(500, {"error": "model crashed"})
                    return
                if mode == "garbage":
                    self.send_response(200)
                    self.send_header("content-type", "text/event-stream")
                    self.end_headers()
                    self.wfile.write(b"data: {this is not json\n\n")
                    return
                text = {
                    # Good answers rotate: the gateway rightly refuses a repeat.
                    "ok": GOOD[_moment(body)][(len(server.requests) - 1) % 3],
                    # What the small base model does most: a voice-file example of the moment, word for word.
                    "copy": _example(_moment(body), len(server.requests) - 1) if mode == "copy" else "",
                    "long": " ".join(["wonderful"] * 200),
                    "field_name": "Your gaze_on_robot looks low, so please look at me now.",
                    "answer": "Great effort! The answer is twelve, so say twelve.",
                }[mode]
                self.send_response(200)
                self.send_header("content-type", "text/event-stream")
                self.end_headers()
                try:
                    words = text.split(" ")
                    for i, word in enumerate(words):
                        chunk = {"choices": [{"index": 0, "delta": {"content": word + " "}, "finish_reason": None}]}
                        self.wfile.write(f"data: {json.dumps(chunk)}\n\n".encode())
                        if pause and i > 0 and words[i - 1][-1:] in ".!?":
                            self.wfile.flush()
                            time.sleep(pause)  # the first sentence is out (the next has begun); the rest comes late
                            pause = 0.0
                    done = {"choices": [{"index": 0, "delta": {}, "finish_reason": "stop"}]}
                    self.wfile.write(f"data: {json.dumps(done)}\n\ndata: [DONE]\n\n".encode())
                except (BrokenPipeError, ConnectionResetError):
                    pass  # the gateway gave up on this request (deadline, or a newer one of the same robot)

            def _send(self, status: int, payload: dict) -> None:
                data = json.dumps(payload).encode()
                self.send_response(status)
                self.send_header("content-type", "application/json")
                self.send_header("content-length", str(len(data)))
                self.end_headers()
                self.wfile.write(data)

        http.server.ThreadingHTTPServer.allow_reuse_address = True
        self._server = http.server.ThreadingHTTPServer(("127.0.0.1", port), Handler)
        self._server.daemon_threads = True
        self.port = self._server.server_port
        self._thread = threading.Thread(target=self._server.serve_forever, daemon=True)
        self._thread.start()

    @property
    def endpoint(self) -> str:
        return f"http://127.0.0.1:{self.port}/v1"

    def close(self) -> None:
        self.stop_stalling.set()
        self._server.shutdown()
        self._server.server_close()
