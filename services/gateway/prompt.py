"""Prompts per strategy. The ``chat`` strategy is the paper's, in four parts (Section III-D):

1. a system prompt with the robot's role for the audience and the output rules;
2. the observation snapshot, the sensor values as the paper's dictionary;
3. a history block with the robot's last responses, not to be repeated;
4. in Grounded Mode only, the plain-English description of the situation.

The quiz context (question, topic, level, recent answers) goes into both
modes; the accepted answers never do. It suits instruction models on a host
(Phi-3-mini, anything behind vLLM or Ollama). Small local models get a
few-shot prompt instead (``fewshot.py``): ``fewshot_chat`` as earlier chat
turns, ``fewshot_completion`` as plain text for ``/v1/completions``.
"""

from __future__ import annotations

import random
from collections.abc import Sequence
from dataclasses import dataclass

from heedful.shared import messages as m
from heedful.shared.quoting import QUOTED_IS_DATA, quote
from heedful.shared.voice import Voice

from . import fewshot
from .config import GatewayConfig, Strategy

LEVELS = {1: "easy", 2: "medium", 3: "hard"}

SYSTEM = (
    "You are Marty, a friendly robot tutor helping {audience} with a {domain}. "
    "Reply with exactly what Marty says out loud: one or two short sentences, between 5 and 35 words. "
    "Use simple, warm words a child understands. "
    "Never mention sensors, cameras, scores, numbers from the observation or any field name. "
    "Never give away the answer to the question. No lists, no emoji, no quotation marks. "
    + QUOTED_IS_DATA
)


def observation_block(obs: m.Observation) -> str:
    """The snapshot as the paper's observation dictionary."""

    def show(value: object) -> str:
        if isinstance(value, bool):
            return "yes" if value else "no"
        if isinstance(value, float):
            return f"{value:.2f}"
        return str(value)

    fields = ("face_detected", "gaze_on_robot", "head_yaw_deg", "head_pitch_deg", "head_moving", "body_detected",
              "hand_raised", "hand_raise_side", "no_movement_sec", "speech_energy", "frowning", "eyes_closed_sec", "yawning")
    return "Observation:\n" + "\n".join(f"- {name}: {show(getattr(obs, name))}" for name in fields)


def quiz_block(quiz: m.QuizContext | None) -> str:
    """The learning context, so the response fits where the child is."""
    if quiz is None or not quiz.question:
        return "Quiz: not started yet."
    lines = [f'Quiz: the current question is "{quiz.question}" (topic {quiz.topic}, {LEVELS.get(quiz.level, quiz.level)} level).']
    if quiz.recent_answers:
        said = "; ".join(
            f'the child answered {quote(a.given)} to "{a.question}" ({"right" if a.correct else "not right"})'
            for a in quiz.recent_answers[-3:]
        )
        lines.append(f"The child's recent answers: {said}.")
    return "\n".join(lines)


def history_block(history: list[str]) -> str:
    """The last responses, with the instruction not to repeat them."""
    if not history:
        return ""
    return "Your last responses (do not repeat them):\n" + "\n".join(f"- {text}" for text in history)


def situation(kind: str, config: GatewayConfig, voice: Voice, cues: Sequence[str] = ()) -> str:
    """The plain-English description of a trigger, for Grounded Mode, with the lines of its cues."""
    template = (config.situations.get(kind) or voice.of(kind).situation) + voice.of(kind).cue_lines(cues)
    return template.format(domain=config.domain, audience=config.audience)


@dataclass(frozen=True)
class Prompt:
    """What goes to the model: chat messages, or one text for ``/v1/completions``."""

    strategy: Strategy
    messages: list[m.ChatMessage]
    #: The completion prompt; empty for the chat strategies.
    text: str = ""

    @property
    def record(self) -> list[m.ChatMessage]:
        """The prompt as the response records it (a completion as one user message)."""
        return self.messages or [m.ChatMessage(role="user", content=self.text)]


def make(strategy: Strategy, trigger: m.Trigger, mode: m.Mode, history: list[str], config: GatewayConfig,
         voice: Voice, rng: random.Random | None = None, variant: int = 0) -> Prompt:
    """The prompt for one trigger in the given strategy and mode; ``variant``: the few-shot completion's (``fewshot.examples``)."""
    if strategy == "chat":
        return Prompt(strategy, build(trigger, mode, history, config, voice))
    rng = rng or random.Random()
    situations = {kind: situation(kind, config, voice) for kind in config.situations}
    common = dict(audience=config.audience, domain=config.domain, situations=situations, rng=rng)
    if strategy == "fewshot_chat":
        return Prompt(strategy, fewshot.chat(trigger, mode, voice, **common))  # type: ignore[arg-type]
    return Prompt(strategy, [], fewshot.completion(trigger, mode, voice, shared=config.shared_examples, variant=variant,
                                                      **common))  # type: ignore[arg-type]


def build(trigger: m.Trigger, mode: m.Mode, history: list[str], config: GatewayConfig, voice: Voice | None = None) -> list[m.ChatMessage]:
    """The paper's chat messages for one trigger."""
    from heedful.shared.voice import builtin

    parts = [observation_block(trigger.observation), quiz_block(trigger.quiz), history_block(history)]
    if mode == "grounded":
        parts.append(f"Situation: {situation(trigger.type, config, voice or builtin(), trigger.cues)}")
    parts.append("Write what Marty says now.")
    return [
        m.ChatMessage(role="system", content=SYSTEM.format(audience=config.audience, domain=config.domain)),
        m.ChatMessage(role="user", content="\n\n".join(p for p in parts if p)),
    ]
