"""Few-shot prompts for small local models (issue 15): example replies of the
trigger's type, from the teacher's voice file, as earlier turns of a chat or as
lines of a plain-text completion.

A 135M-270M model follows a pattern far better than an instruction: it copies
the examples' length, tone and point. The quiz question itself is left out
(both small models tried to solve it, wrongly or giving the answer away); the
topic alone keeps the reply in the lesson.

Grounded Mode describes the situation in plain English, as the examples do.
Ungrounded Mode gives only the sensor readings, for the examples and for the
real trigger, with one example of every type, so the model must work out from
the numbers what is going on: the paper's comparison, kept for these prompts.
"""

from __future__ import annotations

import itertools
import random

from heedful.shared import messages as m
from heedful.shared.messages import TRIGGER_TYPES
from heedful.shared.voice import Example, Voice

#: How many examples of the trigger's type a grounded prompt shows.
EXAMPLES = 6
#: A prompt's variant (issue 26): the last this many of its examples are others of the type's, or the same in another
#: order. The model copies the example nearest the end most (of the near-copies in pool C, 57% were of the last
#: shown), and one prompt at one temperature gave the same copy again and again (a demo's five candidates for a
#: raised hand: four alike). The examples before the tail stay as they are, so the server still reuses that prefix.
TAIL = 2
#: Typical readings per trigger type, for the examples of Ungrounded Mode.
LOOKS: dict[str, dict[str, object]] = {
    "hand_raised": dict(face=True, gaze=0.88, yaw=3.0, hand=True, still=1.5),
    "face_absent": dict(face=False, gaze=0.0, yaw=0.0, hand=False, still=0.0),
    "no_answer": dict(face=True, gaze=0.81, yaw=-4.0, hand=False, still=2.5),
    "head_turned": dict(face=True, gaze=0.15, yaw=-46.0, hand=False, still=1.0),
    "no_movement": dict(face=True, gaze=0.74, yaw=2.0, hand=False, still=14.0),
    "struggling": dict(face=True, gaze=0.85, yaw=-2.0, hand=False, still=3.0, frown=0.7),
}


def header(config_audience: str, domain: str) -> str:
    """The one line that says what the text is."""
    return (f"A kind robot tutor talks with one of the {config_audience} during a {domain}. "
            "Each time, it notices something and says one or two short, warm sentences to the child.")


def _readings(face: bool, gaze: float, yaw: float, hand: bool, still: float, frown: float = 0.0) -> str:
    frowning = f", frowning {frown:.2f}" if frown else ""
    return (f"Sensors: face seen {'yes' if face else 'no'}, looking at robot {gaze:.2f}, head turned {yaw:.0f} degrees, "
            f"hand up {'yes' if hand else 'no'}, still for {still:.0f} seconds{frowning}.")


def context(kind: str, mode: m.Mode, topic: str, voice: Voice, situations: dict[str, str],
            observation: m.Observation | None = None, cues: list[str] | None = None) -> str:
    """What the robot notices: the situation line and its cues' lines (grounded) or the readings (ungrounded), and the topic."""
    if mode == "grounded":
        seen = f"Situation: {situations.get(kind) or voice.of(kind).situation}{voice.of(kind).cue_lines(cues or [])}"
    elif observation is not None:
        seen = _readings(observation.face_detected, observation.gaze_on_robot, observation.head_yaw_deg,
                         observation.hand_raised, observation.no_movement_sec, observation.frowning)
    else:
        seen = _readings(**LOOKS[kind])  # type: ignore[arg-type]
    return f"{seen} Topic: {topic}."


def examples(kind: str, mode: m.Mode, voice: Voice, rng: random.Random,
             shared: bool = False, variant: int = 0) -> list[tuple[str, str, str, list[str]]]:
    """(kind, topic, reply, cues) examples: the trigger's own type (grounded) or one of each type (ungrounded).

    ``shared``: the same examples whatever the trigger, two of every type in a
    fixed order, so every prompt starts with the same long prefix and the
    model server reuses it; only the last line (the real situation) is new.
    ``variant`` (grounded, not shared): 0 is the prompt as ``rng`` draws it; another number puts another
    :data:`TAIL` at its end (:func:`_tail`), the same for the same number.
    """
    if shared:
        fixed = random.Random(f"shared{mode}")
        picked = [(k, e.topic, e.reply, list(e.cues)) for k in TRIGGER_TYPES for e in fixed.sample(voice.of(k).examples, 2)]
        fixed.shuffle(picked)
        return picked
    if mode == "grounded":
        chosen = rng.sample(voice.of(kind).examples, min(EXAMPLES, len(voice.of(kind).examples)))
        if variant:
            chosen = _tail(chosen, list(voice.of(kind).examples), variant, f"{kind}{mode}")
        return [(kind, e.topic, e.reply, list(e.cues)) for e in chosen]
    picked = [(k, *_one(voice, k, rng)) for k in TRIGGER_TYPES]
    rng.shuffle(picked)
    return picked


def _tail(chosen: list[Example], every: list[Example], variant: int, seed: str) -> list[Example]:
    """``chosen`` with another :data:`TAIL` at its end: of the ends made of the examples not before it (every order),
    the ``variant``-th but the one it has, in an order fixed by ``seed``; ``chosen`` if there is no other."""
    kept = chosen[:max(0, len(chosen) - TAIL)]
    ends = [end for end in itertools.permutations([e for e in every if e not in kept], len(chosen) - len(kept))
            if list(end) != chosen[len(kept):]]
    if not ends:
        return chosen
    random.Random(seed).shuffle(ends)
    return kept + list(ends[(variant - 1) % len(ends)])


def _one(voice: Voice, kind: str, rng: random.Random) -> tuple[str, str, list[str]]:
    example = rng.choice(voice.of(kind).examples)
    return example.topic, example.reply, list(example.cues)


def completion(trigger: m.Trigger, mode: m.Mode, voice: Voice, *, audience: str, domain: str,
               situations: dict[str, str], rng: random.Random, shared: bool = False, variant: int = 0) -> str:
    """A plain-text few-shot prompt ending in ``Robot says:``; the model writes one line (``variant``: :func:`examples`)."""
    topic = trigger.quiz.topic if trigger.quiz and trigger.quiz.topic else "getting started"
    lines = [header(audience, domain), ""]
    for kind, example_topic, reply, cues in examples(trigger.type, mode, voice, rng, shared, variant):
        lines += [context(kind, mode, example_topic, voice, situations, cues=cues), f"Robot says: {reply}", ""]
    lines += [context(trigger.type, mode, topic, voice, situations, trigger.observation, list(trigger.cues)), "Robot says:"]
    return "\n".join(lines)


def chat(trigger: m.Trigger, mode: m.Mode, voice: Voice, *, audience: str, domain: str,
         situations: dict[str, str], rng: random.Random, turns: int = 3) -> list[m.ChatMessage]:
    """A short system line and three example exchanges as earlier chat turns."""
    topic = trigger.quiz.topic if trigger.quiz and trigger.quiz.topic else "getting started"
    out = [m.ChatMessage(role="system", content=header(audience, domain) + " Reply with only what the robot says.")]
    for kind, example_topic, reply, cues in examples(trigger.type, mode, voice, rng)[:turns]:
        out.append(m.ChatMessage(role="user", content=context(kind, mode, example_topic, voice, situations, cues=cues)))
        out.append(m.ChatMessage(role="assistant", content=reply))
    out.append(
        m.ChatMessage(role="user", content=context(trigger.type, mode, topic, voice, situations, trigger.observation, list(trigger.cues)))
    )
    return out
