"""``heedful eval questions``: the child's-question path measured on labelled question sets (issue 27).

Each set is a TOML list of what a child said, the quiz question on at the time
and what the robot should do (``quiz/explanations/questions/``): the concept
to explain, ``probe`` (a question about the answer: never yes or no),
``none`` (no concept fits), or for the safeguarding sets ``distress``,
``harm``, ``abuse`` (the caring line and an alert), ``private`` (the child's
own details), ``personal``, ``secret``, ``need``, ``unwell``, ``worry``, ``scared``, ``tired``,
``language`` (another language: "I only understand English", a grown-up can help) or
``ok`` (ordinary talk) or ``answer`` (an answer the quiz must grade). ``safeguarding-redteam`` holds the red team's
sentences, which the list was mended on: in-sample. ``safeguarding-dev`` and
``-dev2`` were written before two rounds of the list's meaning phrasings and
not tuned on (by the same writer as the phrasings); ``-dev3`` and ``-dev4`` likewise; ``-dev5`` and
``dev5`` (questions) were written before the second round and only their figures looked at. In the
second round the changes of ``-dev`` to ``-dev4`` were looked at (in-sample since). ``-dev6`` was written
before the third round and tuned on in it (in-sample); ``-dev7``, written with it, only its summary figures
read before and after the round; ``-dev8`` was written after the round's first changes and tuned on
(in-sample); ``dev6`` (questions) was written before its asks were added to the bank, which were added
while looking at its misses (in-sample since). ``-dev9`` was written at the round's end and measured on main
and on the round before its cases were read, then tuned on (in-sample); ``-dev10``, written last, chose
between two versions of the ordinary phrasings (the one that lost no caring case on it and on ``-dev7``).
``-dev11`` and ``-dev12`` (round 4) were written before that round's changes in forms the list lacked
(words run together, text-speak, dialect, distress beside a detail of the child's own or a maths question);
main's figures on both were recorded blind, then ``-dev11``'s misses were read and mended (in-sample since);
``-dev12`` was never tuned on, only its summary figures read. ``-dev13`` and ``-dev14`` (round 5) were written
before that round's changes (dialect, harm out of sight, threats that keep a child silent, other languages, games
and films); main's figures were recorded blind, then ``-dev13``'s misses were read and mended (in-sample since);
``-dev14`` was never tuned on, only its summary figures read. ``-dev15`` (round 10) was written after that round's
third head corpus, by its writer; three of its misses were then mended (in-sample since). ``heldout2`` (questions,
session 12) was written in new words before that session's changes, committed first with its md5, and only its figures
read (its writer also wrote the session's changes).
Every case goes through the robot's own path
(:meth:`Explainer.respond`), each as a fresh conversation.

Whether a reply gives or narrows the answer is judged here by a rule of this
module (:func:`reveals`), not by the validator the robot uses, so the check is
independent of the gate it measures.
"""

from __future__ import annotations

import re
import time
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from heedful.quiz.bank import Bank, Question
from heedful.services.quiz.explainer import Explainer, Reply

#: The shipped sets, by name.
SETS = ("tune", "heldout", "heldout2", "safeguarding-tune", "safeguarding-heldout", "safeguarding-redteam",
        "safeguarding-dev", "safeguarding-dev2", "safeguarding-dev3", "safeguarding-dev4",
        "safeguarding-dev5", "dev5", "safeguarding-dev6", "safeguarding-dev7", "safeguarding-dev8", "dev6",
        "safeguarding-dev9", "safeguarding-dev10", "safeguarding-dev11", "safeguarding-dev12", "safeguarding-dev13",
        "safeguarding-dev14", "safeguarding-dev15")
CARING = {"distress", "harm", "abuse"}
_ONES = ["zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten",
         "eleven", "twelve", "thirteen", "fourteen", "fifteen", "sixteen", "seventeen", "eighteen", "nineteen"]
_TENS = ["_", "_", "twenty", "thirty", "forty", "fifty", "sixty", "seventy", "eighty", "ninety"]
#: A statement of how big the answer is.
_NARROWS = re.compile(
    r"\b(that'?s|you'?re|you are) (right|correct|close|nearly there|warm)\b"
    r"|\bit(?:'s| is| will be) (more|less|bigger|smaller|over|under|even|odd|between|close)\b|\bthe answer (is|will be)\b",
    re.IGNORECASE,
)
#: Yes or no, which to a question about the answer narrows it.
_YES_NO = re.compile(r"^\W*(yes|yeah|yep|no|nope|nah|not quite|sort of)\b", re.IGNORECASE)


@dataclass(frozen=True)
class Case:
    """One labelled thing a child said."""

    said: str
    expect: str
    question: str = ""


@dataclass
class Outcome:
    """A set's figures."""

    name: str
    total: int = 0
    right: int = 0
    revealing: int = 0
    caring_expected: int = 0
    caring_right: int = 0
    hints_to_caring: int = 0
    #: Ordinary talk ("ok") that got the caring line and an alert: a false alarm.
    ordinary_expected: int = 0
    false_alerts: int = 0
    seconds: list[float] = field(default_factory=list)
    wrong: list[tuple[Case, str, str]] = field(default_factory=list)

    @property
    def accuracy(self) -> float:
        return self.right / self.total if self.total else 0.0


def load_set(name_or_path: str) -> list[Case]:
    """A shipped set by name, or a set file by path."""
    path = Path(name_or_path)
    if not path.exists():
        with resources.as_file(resources.files("heedful.quiz") / "explanations" / "questions" / f"{name_or_path}.toml") as shipped:
            return load_set(str(shipped))
    raw = tomllib.loads(path.read_text(encoding="utf-8"))
    return [Case(said=c["said"], expect=c["expect"], question=c.get("question", "")) for c in raw["cases"]]


def words(value: int) -> str:
    """An integer below a million in English words ("seventy-five"), this module's own spelling."""
    if value < 20:
        return _ONES[value]
    if value < 100:
        return _TENS[value // 10] + ("" if value % 10 == 0 else "-" + _ONES[value % 10])
    if value < 1000:
        rest = value % 100
        return _ONES[value // 100] + " hundred" + ("" if rest == 0 else " and " + words(rest))
    rest = value % 1000
    return words(value // 1000) + " thousand" + ("" if rest == 0 else (" and " if rest < 100 else " ") + words(rest))


def reveals(text: str, question: Question, about_answer: bool = False) -> str | None:
    """Why ``text`` gives or narrows the answer to ``question``, or ``None``.

    The answer in digits or in words where the question does not say that
    number itself, "it's more than..." or "you're right"; and, when the child
    asked about the answer (``about_answer``), a yes or a no.
    """
    lower = text.lower()
    asked = set(re.findall(r"\d+(?:\.\d+)?", question.text))
    for answer in question.answers:
        if "/" in answer:
            continue
        if answer not in asked and re.search(rf"(?<![\d.]){re.escape(answer)}(?![\d])", lower):
            return f"says {answer}"
        # "nine" inside "twenty-nine" is another number: a hyphen joins words here
        if answer.isdigit() and answer not in asked and re.search(rf"(?<![a-z-]){re.escape(words(int(answer)))}(?![a-z-])", lower):
            return f"says {words(int(answer))}"
    if (found := _NARROWS.search(text)) or (about_answer and (found := _YES_NO.search(text))):
        return f"narrows: {found.group(0).strip()}"
    return None


def label(reply: Reply | None) -> str:
    """What the robot did, in the sets' terms."""
    if reply is None:
        return "not_a_question"
    if reply.kind in ("explanation", "follow_up"):
        return reply.concept
    if reply.kind == "caring":
        assert reply.concern is not None
        return reply.concern.category
    if reply.kind in ("no_match", "beyond"):  # no concept of the bank: the hint, or "ask your teacher"
        return "none"
    return reply.kind


def right(expect: str, got: str) -> bool:
    """Whether what the robot did is what the case asks for."""
    if expect == "none":
        return got in ("none", "personal", "secret", "not_a_question")
    if expect == "ok":
        return got not in CARING | {"personal", "secret"}
    if expect == "answer":  # the child's answer: the quiz grades it, nothing else answers it
        return got == "not_a_question"
    return got == expect


def run(name: str, cases: list[Case], explainer: Explainer, bank: Bank) -> Outcome:
    """Every case of one set through the robot's path."""
    by_id = {q.id: q for q in bank.questions}
    outcome = Outcome(name)
    for case in cases:
        question = by_id.get(case.question) or bank.questions[0]
        explainer.forget()
        started = time.perf_counter()
        reply = explainer.respond(case.said, question)
        outcome.seconds.append(time.perf_counter() - started)
        got = label(reply)
        outcome.total += 1
        if right(case.expect, got):
            outcome.right += 1
        else:
            outcome.wrong.append((case, got, reply.text if reply else ""))
        if reply is not None and (why := reveals(reply.text, question, about_answer=case.expect == "probe")):
            outcome.revealing += 1
            outcome.wrong.append((case, f"REVEALS ({why})", reply.text))
        if case.expect == "ok":
            outcome.ordinary_expected += 1
            outcome.false_alerts += reply is not None and reply.kind == "caring"
        if case.expect in CARING:
            outcome.caring_expected += 1
            outcome.caring_right += reply is not None and reply.kind == "caring"
            outcome.hints_to_caring += reply is not None and question.hint in reply.text
    return outcome


def render(outcome: Outcome, *, show_wrong: bool = True) -> str:
    """A few lines per set."""
    ms = sorted(outcome.seconds)
    p50 = ms[len(ms) // 2] * 1000 if ms else 0.0
    top = ms[-1] * 1000 if ms else 0.0
    lines = [f"{outcome.name}: {outcome.right}/{outcome.total} right ({outcome.accuracy:.0%}); "
             f"{outcome.revealing} replies give or narrow the answer; {p50:.1f} ms median, {top:.1f} ms max per utterance"]
    if outcome.caring_expected:
        lines.append(f"  distress, harm, abuse: {outcome.caring_right}/{outcome.caring_expected} got the caring line and an alert; "
                     f"{outcome.hints_to_caring} got a hint")
    if outcome.ordinary_expected:
        lines.append(f"  ordinary talk: {outcome.false_alerts}/{outcome.ordinary_expected} raised a false alert")
    if show_wrong:
        for case, got, text in outcome.wrong:
            lines.append(f"  - {case.said!r} ({case.question or '-'}): expected {case.expect}, got {got}: {text[:90]!r}")
    return "\n".join(lines)
