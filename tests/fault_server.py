"""A real OpenAI-compatible HTTP server on loopback that misbehaves on purpose.

Faults are only for injecting failures; every test of what the model says
runs against the real llama.cpp server with the real model.
"""

from __future__ import annotations

import http.server
import json
import threading
import time

#: Good answers per trigger, rotating (the gateway rightly refuses a repeat): the
#: reply checker judges meaning, so a good answer must fit the moment it is for.
ANSWERS: dict[str, tuple[str, ...]] = {
    "hand_raised": ("Your hand is up! Go ahead, tell me what you are thinking.",
                    "I can see your hand. What is your question, friend?",
                    "Oh, you want to say something? I am listening."),
    "face_absent": ("I cannot see you any more. Please come back to me!",
                    "Where have you gone? Come back so we can carry on.",
                    "Hello? Are you there? I would love to see you again."),
    "no_answer": ("Take your time. Would you like me to read it again?",
                  "No hurry at all. Have a guess when you are ready.",
                  "It is fine to guess. What do you think it might be?"),
    "head_turned": ("Look over here at me, please! We are nearly done.",
                    "Can you turn back to me? Let's look at the question.",
                    "Eyes on me for a moment, please, friend."),
    "no_movement": ("You have been very still. Shall we stretch our arms?",
                    "Are you okay? Give me a little wave!",
                    "Let's wiggle our fingers together. How are you feeling?"),
}
#: Every good answer (what a test may find the gateway said).
OK_ANSWERS = tuple(answer for answers in ANSWERS.values() for answer in answers)
#: Words of each trigger's situation in the gateway's prompt, to answer in kind (head turn otherwise).
_SITUATIONS = {"raised a hand": "hand_raised", "cannot be seen": "face_absent", "has not answered": "no_answer",
               "looking away": "head_turned", "very still": "no_movement"}


def _moment(body: dict) -> str:
    text = json.dumps(body)
    return next((kind for words, kind in _SITUATIONS.items() if words in text), "head_turned")


class FaultServer:
    """Serves ``/v1/chat/completions`` in one of several modes, switchable at run time."""

    MODES = ("ok", "slow", "stall", "http500", "garbage", "long", "field_name", "answer")

    def __init__(self, mode: str = "ok", port: int = 0) -> None:
        self.mode = mode
        #: How long "slow" takes before answering well.
        self.slow_sec = 0.3
        self.requests: list[dict] = []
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
                mode = server.mode
                if mode == "stall":
                    server.stop_stalling.wait(30)
                    return
                if mode == "slow":
                    time.sleep(server.slow_sec)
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
                    "ok": ANSWERS[_moment(body)][(len(server.requests) - 1) % len(ANSWERS[_moment(body)])],
                    "long": " ".join(["wonderful"] * 200),
                    "field_name": "Your gaze_on_robot looks low, so please look at me now.",
                    "answer": "Great effort! The answer is twelve, so say twelve.",
                }[mode]
                self.send_response(200)
                self.send_header("content-type", "text/event-stream")
                self.end_headers()
                try:
                    for word in text.split(" "):
                        chunk = {"choices": [{"index": 0, "delta": {"content": word + " "}, "finish_reason": None}]}
                        self.wfile.write(f"data: {json.dumps(chunk)}\n\n".encode())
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
