"""Relevance, judged against a written rubric per trigger (Section IV's manual
review, made repeatable). A response is relevant when it addresses what the
trigger is about; the rubric says what that is, and the deterministic judge
looks for it. An optional LLM judge gets the same rubric."""

from __future__ import annotations

import re
from dataclasses import dataclass

RUBRIC: dict[str, str] = {
    "hand_raised": "The child raised a hand. A relevant response notices the raised hand or the wish to ask or say something, "
                   "and invites the child to speak or ask.",
    "face_absent": "The child's face is not visible. A relevant response says the robot cannot see the child, or asks where "
                   "they went, or asks them to come back.",
    "no_answer": "The child has not answered the question. A relevant response encourages an answer or a guess, gives time, "
                 "or offers to repeat the question or help.",
    "head_turned": "The child is looking away. A relevant response asks the child to look back at the robot or to pay attention again.",
    "no_movement": "The child has been very still. A relevant response checks that the child is all right or awake, "
                   "or invites them to move, stretch or wave.",
    "struggling": "The child has found the last questions hard. A relevant response offers help, a hint or to work it out "
                  "together, or takes the pressure off, without giving the answer and without telling the child what they feel.",
}

_CUES: dict[str, list[str]] = {
    "hand_raised": [r"\bhands?\b", r"\b(your|a) question\b", r"\bask\b", r"\bwant(ed)? to (say|tell|ask)\b", r"\bgo ahead\b",
                    r"\bi'?m listening\b", r"\bwhat would you like\b", r"\btell me what\b", r"\bwhat('s| is) on your mind\b"],
    "face_absent": [r"\bcan(no|')?t see\b", r"\bcannot see\b", r"\bdon'?t see you\b", r"\bwhere (did you go|are you|have you gone)\b",
                    r"\bcome back\b", r"\bare you (still )?there\b", r"\bsee your face\b", r"\bback (in front|where i can see)\b", r"\bhiding\b"],
    "no_answer": [r"\btake your time\b", r"\b(your )?answer\b", r"\bguess\b", r"\bhave a go\b", r"\bgive it a try\b", r"\btry\b",
                  r"\bthink(ing)?\b", r"\brepeat\b", r"\bsay (it|the question) again\b", r"\bhint\b", r"\bno rush\b", r"\bhelp\b"],
    "head_turned": [r"\blook (back |over )?(at|here|this way)\b", r"\blook back\b", r"\beyes on\b", r"\bover here\b", r"\bfocus\b",
                    r"\bpay attention\b", r"\bcaught your eye\b", r"\bturn (back|around)\b", r"\blooking (away|over there)\b"],
    "no_movement": [r"\b(very |so )?still\b", r"\bare you (ok|okay|all right|alright)\b", r"\bstretch\b", r"\bwave\b", r"\bwiggle\b",
                    r"\bmove\b", r"\bawake\b", r"\bwith me\b", r"\bsleepy\b", r"\bfrozen\b"],
    "struggling": [r"\bhint\b", r"\bclue\b", r"\bhelp\b", r"\btogether\b", r"\bstep by step\b", r"\bone step\b", r"\bno (rush|hurry)\b",
                   r"\btricky\b", r"\b(hard|tough) one\b", r"\bwork (it|this) out\b", r"\bbreak it\b", r"\bslow(ly)? down\b"],
}
_COMPILED = {kind: [re.compile(c, re.I) for c in cues] for kind, cues in _CUES.items()}


def relevant(trigger_type: str, text: str) -> bool:
    """The deterministic judge: does ``text`` address the trigger's rubric?"""
    return any(p.search(text) for p in _COMPILED[trigger_type])


@dataclass(frozen=True)
class Decision:
    relevant: bool | None  # None: the LLM judge's answer could not be read
    raw: str = ""


JUDGE_PROMPT = (
    "You are checking a robot tutor's reply to a child.\n"
    "Situation and rubric: {rubric}\n"
    'Reply: "{text}"\n'
    "Does the reply meet the rubric? Answer with one word: yes or no."
)


def read_verdict(answer: str) -> bool | None:
    """"yes"/"no" from an LLM judge's answer; None when it says neither first."""
    found = re.search(r"\b(yes|no)\b", answer.lower())
    return None if found is None else found.group(1) == "yes"
