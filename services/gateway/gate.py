"""The gateway's door to the reply checker: a reply that passed the validator
must also fit its moment before the robot says it (issues 15 and 26).

The phrase lists that used to live here (a cue word per trigger, the
confused, answer-promising and turn-taking phrases, each written from one
miss of one run) are gone: the checker in ``shared/checker/`` judges a
reply by meaning (a classifier on sentence embeddings), works out any sum or
number it states against the accepted answers, and keeps only general rules
of form (narration, invented names, rambling). The gateway's responder calls
:func:`check` for a trigger reply and the tutor :func:`check_tutor` for an
answer to a child's question; both keep the validator's ``Verdict`` shape,
with the checker's scores beside it (best of several picks by ``rank``).

This is a run-time check, apart from the evaluation (``heedful eval
relevance``), which scores against hand labels and never calls it.
"""

from __future__ import annotations

from heedful.shared import messages as m
from heedful.shared.checker import Verdict as Checked
from heedful.shared.checker import check_reply
from heedful.shared.checker import prepare as prepare
from heedful.shared.validation import Verdict


def _verdict(checked: Checked) -> Verdict:
    if checked.say:
        return Verdict("ok", text=checked.text, scores=checked.scores)
    return Verdict(checked.verdict, checked.reason, scores=checked.scores)


def check(kind: str, text: str, *, quiz: m.QuizContext | None = None, observation: m.Observation | None = None) -> Verdict:
    """Whether a validated reply fits a trigger of type ``kind``; ``text`` comes back when it does.

    With ``quiz`` the reply is also refused when it states, works out or
    narrows the question's accepted answer.
    """
    return _verdict(check_reply(text, trigger=kind, question=quiz.question if quiz else None,
                                answers=tuple(quiz.accepted_answers) if quiz else (), kind="trigger", observation=observation))


def check_tutor(text: str, quiz: m.QuizContext) -> Verdict:
    """Whether a reply to the child's own question may be said (it explains or hints, never gives the answer)."""
    return _verdict(check_reply(text, question=quiz.question, answers=tuple(quiz.accepted_answers), kind="tutor"))


def rank(verdict: Verdict) -> float:
    """How good a passing reply is, to pick the best of several: its fit less its worst bad score."""
    scores = verdict.scores or {}
    if not scores:
        return -1.0
    worst = max((v for k, v in scores.items() if k not in ("fits", "other")), default=0.0)
    return scores.get("fits", 0.0) - worst
