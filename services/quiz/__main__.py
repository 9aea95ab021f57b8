"""``heedful quiz``: runs the adaptive quiz over the bus.

It says questions and feedback through speech-out, takes answers from
speech-in transcripts and from typed answers, obeys the teacher's pause and
resume (``quiz/pause``), and publishes the quiz context that grounds the LLM
prompts. ``--typed`` reads answers from this terminal.
"""

from __future__ import annotations

import argparse
import logging
import sys
import threading
import time
from collections.abc import Sequence
from concurrent.futures import ThreadPoolExecutor
from typing import TextIO

from heedful.quiz import bank as banks
from heedful.quiz.engine import QuizEngine
from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Presence, Received
from heedful.shared.config import override
from heedful.shared.service import Service
from heedful.shared.service import main as run_service

from .explainer import for_bank
from .flow import QuizConfig, QuizFlow

log = logging.getLogger(__name__)

#: How often the context is published even when nothing changes, for late joiners.
CONTEXT_EVERY_SEC = 1.0


class Console:
    """A terminal for typed answers: shows what the robot says, reads lines."""

    def __init__(self, stdin: TextIO, stdout: TextIO, inbox: Inbox[Received]) -> None:
        self._out = stdout
        self._inbox = inbox
        threading.Thread(target=self._read, args=(stdin,), daemon=True).start()

    def _read(self, stdin: TextIO) -> None:
        for line in stdin:
            if line.strip():
                self._inbox.put(Received("", "", m.TypedAnswer(text=line.strip(), t=time.time()), time.time()))

    def show(self, msg: m.Message) -> None:
        if isinstance(msg, m.SayRequest):
            self._out.write(f"robot: {msg.text}\n> ")
            self._out.flush()
        elif isinstance(msg, m.SessionEnded):
            self._out.write("(session finished)\n")
            self._out.flush()


def run(config: QuizConfig, bus: Bus, stop: threading.Event) -> None:
    """Run one session, then keep answering until ``stop``."""
    bank = banks.resolve(config.bank)
    # Safeguarding and the explanation bank (issue 27): the embedding model, the reply checker's
    # verdict on every bank sentence and the embedded asks are made while speech-out comes up.
    loading = ThreadPoolExecutor(1, thread_name_prefix="explainer")
    explainer = loading.submit(for_bank, bank, path=config.explanations)
    loading.shutdown(wait=False)
    flow = QuizFlow(QuizEngine(bank, seed=config.seed, level=config.start_level), config, robot_id=bus.robot_id)
    inbox: Inbox[Received] = Inbox()
    for topic in (topics.SPEECH_STATE, topics.TRANSCRIPT, topics.VOICE, topics.TYPED_ANSWER, topics.QUIZ_PAUSE, topics.TRIGGER,
                  topics.QUESTION_REPLY, topics.ALERT_CLEAR):
        bus.subscribe(topic, inbox.put)
    bus.watch("speech_out", inbox.put)
    publishers = bus.publishers(
        topics.SESSION_STARTED, topics.SESSION_ENDED, topics.QUESTION, topics.QUIZ_SAY,
        topics.QUIZ_CONTEXT, topics.ANSWER, topics.RESULT, topics.LEVEL, topics.QUESTION_REQUEST, topics.SAFEGUARDING_ALERT,
    )
    typed_publisher = bus.publisher(topics.TYPED_ANSWER)
    console = Console(sys.stdin, sys.stdout, inbox) if config.typed else None
    # The first question must reach speech-out: wait (bounded) until it is up
    # (its token comes after its subscriptions), then until the say key matches.
    if not config.typed:
        say = publishers[m.SayRequest]
        if not (bus.wait_for_service("speech_out", config.wait_for_speech_sec, stop)
                and say.wait_for_subscribers(config.wait_for_speech_sec, stop)):
            log.warning("speech-out is not up after %g s; starting anyway", config.wait_for_speech_sec)
    last_context = 0.0

    def publish(out: list[m.Message]) -> None:
        nonlocal last_context
        for msg in out:
            publishers.put(msg)
            if console:
                console.show(msg)
            if isinstance(msg, m.QuizContext):
                last_context = time.time()

    publish(flow.start(time.time()))
    while not stop.is_set():
        item = inbox.get(timeout=0.1)
        if flow.explainer is None and (explainer.done() or isinstance(item and item.msg, (m.Transcript, m.TypedAnswer))):
            # Nothing the child says is read before safeguarding is ready; a bad bank or list, or a
            # missing model, stops the quiz with its error.
            flow.explainer = explainer.result()
            log.info("safeguarding ready, with %d concepts to explain", len(flow.explainer.explanations.concept))
        now = time.time()
        if item is not None:
            with bus.handling(item.key):
                if isinstance(item.msg, Presence):
                    publish(flow.speaker_changed(item.msg.up, now))
                else:
                    if not item.key and isinstance(item.msg, m.TypedAnswer):
                        typed_publisher.put(item.msg)  # so the logger sees typed answers too
                    publish(flow.handle(item.msg, now))
        with bus.handling(""):
            publish(flow.tick(now))
            if now - last_context >= CONTEXT_EVERY_SEC:
                publish([flow.context(now)])
            publish(flow.alerts_again(now))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--bank", help="a shipped bank's name or a bank file (default maths-7-14)")
    parser.add_argument("--questions", type=int, help="questions in the session")
    parser.add_argument("--seed", type=int, help="make the session reproducible")
    parser.add_argument("--typed", action="store_true", help="type answers in this terminal")


def apply(config: QuizConfig, args: argparse.Namespace) -> QuizConfig:
    return override(config, bank=args.bank, questions=args.questions, seed=args.seed, typed=True if args.typed else None)


SERVICE = Service(name="quiz", summary="Run the adaptive quiz.", config_type=QuizConfig, run=run,
                  add_arguments=add_arguments, apply=apply)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful quiz``."""
    return run_service(SERVICE, argv)
