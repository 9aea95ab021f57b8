"""``heedful student --scenario FILE``: a simulated child.

Publishes observations with the same shape and rate as ``heedful sensing``
(so the engagement service cannot tell the difference) and answers the
quiz's questions by typing, as the scenario says. ``--no-observations``
leaves the observations to real sensing (a camera or a video).
"""

from __future__ import annotations

import argparse
import logging
import random
import threading
import time
from collections.abc import Sequence

import msgspec

from heedful.shared import messages as m
from heedful.shared import topics
from heedful.shared.bus import Bus, Inbox, Received
from heedful.shared.config import Settings, override
from heedful.shared.service import Service
from heedful.shared.service import main as run_service

from .scenario import Scenario, Stretch, Talk, load_scenario

log = logging.getLogger(__name__)

class StudentConfig(Settings, frozen=True, kw_only=True):
    scenario: str = "default"
    observations: bool = True


class Child:
    """The simulated child's body, as the sensing service would see it."""

    def __init__(self, scenario: Scenario) -> None:
        self.scenario = scenario
        self.rng = random.Random(scenario.seed)
        self.still_since: float | None = None
        #: A hand raised for a question of the scenario's ``talk``, until this time.
        self.hand_until = 0.0
        self.absent_since: float | None = None
        #: Frowning at the current question (the scenario's ``answers.frown``).
        self.frowning = False

    def observation(self, t: float, wall: float) -> m.Observation:
        stretch = self.scenario.state_at(t)
        if wall < self.hand_until:
            stretch = Stretch(start=t, state="hand_up", side="right")
        state = stretch.state
        jitter = self.rng.uniform(-3, 3)
        if state == "still":
            self.still_since = self.still_since if self.still_since is not None else t
        else:
            self.still_since = None
        present = state != "absent"
        self.absent_since = None if present else (self.absent_since if self.absent_since is not None else t)
        yaw = {"looking_away": 52.0 + jitter}.get(state, 4.0 + jitter) if present else 0.0
        gaze = max(0.0, 1 - abs(yaw) / 45) if present else 0.0
        # Sleepy: eyes closed for 3 s of every 5 s, and a yawn in the window 5 s of every 8 s.
        sleepy = present and stretch.face == "sleepy"
        closed = (t - stretch.start) % 5.0 if sleepy else 0.0
        return m.Observation(
            face_detected=present,
            gaze_on_robot=gaze,
            head_yaw_deg=yaw,
            head_pitch_deg=(-5.0 + jitter / 2) if present else 0.0,
            head_moving=present and state not in ("still",) and self.rng.random() < 0.3,
            body_detected=present,
            hand_raised=state == "hand_up",
            hand_raise_side=stretch.side if state == "hand_up" else "none",
            no_movement_sec=(t - self.still_since) if self.still_since is not None else self.rng.uniform(0, 1.5),
            speech_energy=0.0,
            window_start=wall - 5.0,
            window_end=wall,
            frames=75,
            # The current state, as sensing reports it beside the window.
            face_now=present,
            gaze_now=gaze,
            face_absent_sec=t - self.absent_since if self.absent_since is not None else 0.0,
            fps=15.0,
            source_sec=t,
            frowning=round(self.rng.uniform(0.6, 0.9), 2) if present and self.frowning else 0.0,
            eyes_closed_sec=closed if closed < 3.0 else 0.0,
            yawning=sleepy and (t - stretch.start) % 8.0 < 5.0,
        )


def answer_for(question_number: int, context: m.QuizContext, scenario: Scenario) -> str:
    right = context.accepted_answers[0] if context.accepted_answers else "0"
    if question_number in scenario.answers.wrong:
        try:
            return str(int(float(right)) + 1)
        except ValueError:
            return "7"
    return right


class Talker:
    """When to say the scenario's questions and requests, and when to answer after them."""

    def __init__(self, scenario: Scenario, child: Child, hands: bool = True) -> None:
        self.scenario = scenario
        self.child = child
        #: Whether the child's hand can be seen (not when real sensing watches a video instead).
        self.hands = hands
        self.pending: list[Talk] = []
        self.invited_at: float | None = None
        self.hand_at: float | None = None
        self.speaking: set[str] = set()

    def question(self, number: int, now: float) -> None:
        """A new question: what the child will say about it, and a hand raised for the first if asked."""
        self.pending = [t if self.hands else msgspec.structs.replace(t, hand=False) for t in self.scenario.talk if t.question == number]
        self.invited_at = self.hand_at = None
        if self.pending and self.pending[0].hand:
            self.hand_at = now
            self.child.hand_until = now + 2.0

    def speech(self, state: m.SpeechState, now: float) -> None:
        """Track the robot's voice: the child speaks after the robot has invited the question."""
        if state.state == "started":
            self.speaking.add(state.say_id)
            return
        self.speaking.discard(state.say_id)
        if state.priority == "engagement" and self.hand_at is not None:
            self.invited_at = now

    def next(self, context: m.QuizContext, now: float) -> Talk | None:
        """What to say now, if anything; the answer waits while talk is left."""
        if not self.pending or self.speaking:
            return None
        talk = self.pending[0]
        if talk.hand and context.state == "waiting" and context.spoken_at and now - context.spoken_at > 10.0:
            pass  # the hand was not seen (or the quiz did not stop): say it anyway rather than never
        elif talk.hand:
            if self.hand_at is None or context.state != "conversing":
                return None
            if self.invited_at is None and now - self.hand_at < 10.0:
                return None  # let the robot ask "what would you like to ask?" first
        elif context.state != "waiting" or context.spoken_at is None or now - context.spoken_at < 1.5:
            return None
        self.pending.pop(0)
        self.hand_at = self.invited_at = None
        return talk


def run(config: StudentConfig, bus: Bus, stop: threading.Event) -> None:
    """Be the child until ``stop``."""
    scenario = load_scenario(config.scenario)
    child = Child(scenario)
    talker = Talker(scenario, child, hands=config.observations)
    observations = bus.publisher(topics.OBSERVATION)
    typed = bus.publisher(topics.TYPED_ANSWER)
    inbox: Inbox[Received] = Inbox()
    bus.subscribe(topics.QUIZ_CONTEXT, inbox.put)
    bus.subscribe(topics.QUESTION, inbox.put)
    bus.subscribe(topics.SPEECH_STATE, inbox.put)
    started = time.time()
    numbers: dict[str, int] = {}
    # Keyed by question id and its place in the session: a long session asks a bank's question again.
    answered: set[tuple[str, int]] = set()
    due: dict[tuple[str, int], tuple[float, str]] = {}
    next_observation = 0.0
    log.info("student following scenario %s (%d questions)", config.scenario, scenario.questions)
    while not stop.is_set():
        item = inbox.get(timeout=0.05)
        now = time.time()
        t = now - started
        if item is not None:
            msg = item.msg
            if isinstance(msg, m.QuestionAsked):
                numbers[msg.question_id] = msg.number
                talker.question(msg.number, now)
                child.frowning = msg.number in scenario.answers.frown
            elif isinstance(msg, m.SpeechState):
                talker.speech(msg, now)
            elif isinstance(msg, m.QuizContext) and (talk := talker.next(msg, now)) is not None:
                due.pop((msg.question_id, msg.number), None)
                typed.put(m.TypedAnswer(text=talk.text, t=now))
                log.info("student says about question %d: %s", talk.question, talk.text)
            elif (
                isinstance(msg, m.QuizContext)
                and msg.state == "waiting"
                and msg.spoken_at
                and (msg.question_id, msg.number) not in answered
            ):
                if not talker.pending:
                    number = msg.number or numbers.get(msg.question_id, 0)
                    wait = scenario.answers.silent_answer_after_sec if number in scenario.answers.silent else scenario.answers.delay_sec
                    due.setdefault((msg.question_id, msg.number), (msg.spoken_at + wait, answer_for(number, msg, scenario)))
            elif isinstance(msg, m.QuizContext) and msg.state != "waiting":
                due.pop((msg.question_id, msg.number), None)
        for key, (when, text) in list(due.items()):
            if now >= when:
                del due[key]
                answered.add(key)
                question_id = key[0]
                typed.put(m.TypedAnswer(text=text, t=now))
                log.info("student answers %s: %s", question_id, text)
        if config.observations and now >= next_observation:
            next_observation = now + 0.5
            observations.put(child.observation(t, now))


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--scenario", help="a scenario file, or a shipped scenario's name (default)")
    parser.add_argument("--no-observations", action="store_true", help="only answer: real sensing sees the child")


def apply(config: StudentConfig, args: argparse.Namespace) -> StudentConfig:
    config = override(config, scenario=args.scenario or None, observations=False if args.no_observations else None)
    load_scenario(config.scenario)  # a bad file is one line before the bus is joined, not after
    return config


SERVICE = Service(name="student", summary="A simulated child for demos and tests.", config_type=StudentConfig,
                  run=run, add_arguments=add_arguments, apply=apply)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful student``."""
    return run_service(SERVICE, argv)
