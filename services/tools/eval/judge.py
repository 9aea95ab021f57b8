"""The written rubric per trigger (Section IV's manual review) and the optional
LLM judge that is given it. Relevance itself is judged by hand labels
(``labelled.py``); the cue-word judge that used to live here had the same
blind spots as the gate it graded, and is gone (issue 26)."""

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
