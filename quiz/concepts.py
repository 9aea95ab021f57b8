"""The explanation bank: what the robot says when a child asks what something means.

A teacher-editable TOML file per question bank (``quiz/explanations/<bank>.toml``),
decoded by msgspec and checked when it loads, like the question banks: every
concept names topics of its question bank, and every explanation, with each of
its examples, is a sentence the robot may say (the reply checker's layers
before meaning; the whole checker judges each reply when it is said).
A slip is refused with the file and the field named
(``quiz/explanations/maths-7-14.toml: $.concept[12].examples[1]``).

Which concept a child's question is about is found by meaning
(:mod:`heedful.services.quiz.explainer`); this module holds the data and the
rule for choosing what to say: the concept's explanations in turn, each with
an example whose numbers are neither in the current question nor its answer
(:meth:`Concept.say`).
"""

from __future__ import annotations

import functools
from collections.abc import Iterable
from fractions import Fraction
from importlib import resources
from pathlib import Path
from typing import Annotated

import msgspec
from msgspec import Meta

from heedful.shared.checker import before_meaning
from heedful.shared.config import load_toml
from heedful.shared.errors import ConfigError
from heedful.shared.numbers import numbers

from .bank import Bank

Line = Annotated[str, Meta(min_length=1, max_length=300)]
Ask = Annotated[str, Meta(min_length=2, max_length=200)]
ConceptId = Annotated[str, Meta(pattern=r"^[a-z0-9][a-z0-9-]{0,40}$")]
#: A concept for every topic of the bank.
ANY_TOPIC = "any"


class Concept(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One thing children ask about, with how to explain it."""

    id: ConceptId
    title: Line
    topics: Annotated[list[Line], Meta(min_length=1)]
    asks: Annotated[list[Ask], Meta(min_length=2)]
    explanations: Annotated[list[Line], Meta(min_length=2, max_length=3)]
    examples: list[Line] = []

    def say(self, turn: int, question: str, answers: Iterable[str]) -> tuple[str, int] | None:
        """What to say on the child's ``turn``-th ask about this concept (0 first, 1 "still don't get it"...).

        The explanations go in turn from ``turn``; each is said with the first
        example whose numbers are neither in ``question`` nor in ``answers``,
        alone when none is, and skipped when it states an answer itself.
        Returns the text and the index of the explanation said; ``None`` when
        none can be said.
        """
        avoid = _values(question) | {v for a in answers for v in _values(a)}
        answer_values = {v for a in answers for v in _values(a)}
        examples = [e for e in self.examples if not (_values(e) & avoid)]
        count = len(self.explanations)
        for step in range(count):
            index = (turn + step) % count
            text = self.explanations[index]
            if _values(text) & answer_values:
                continue
            if examples:  # a different example on each turn, where there are more
                return f"{text} {examples[(turn + step) % len(examples)]}", index
            return text, index
        return None


class Probe(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """Questions about the answer itself ("is it more than ten?") and the honest, non-revealing replies."""

    asks: Annotated[list[Ask], Meta(min_length=3)]
    replies: Annotated[list[Line], Meta(min_length=2)]


class NoMatch(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """Said before the question's hint when no concept fits the child's question."""

    replies: Annotated[list[Line], Meta(min_length=1)]


class Beyond(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """Maths the bank has no concept for ("what is a prime number?", "what's a hexagon?"): an honest
    "good question, ask your teacher" instead of the hint of a question the child did not ask about."""

    #: Maths words beyond this bank's concepts, as a child says them ("prime", "hexagon", "square root").
    words: Annotated[list[Annotated[str, Meta(pattern=r"^[a-z][a-z ]{1,30}$")]], Meta(min_length=1)]
    replies: Annotated[list[Line], Meta(min_length=1)]


class FollowUp(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """"I still don't get it": how a child asks again, and the lead before the next explanation."""

    asks: Annotated[list[Ask], Meta(min_length=3)]
    leads: Annotated[list[Line], Meta(min_length=1)]


class ExplanationBank(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """The whole file."""

    #: The question bank this one explains (its topics are the ones concepts may name).
    bank: Annotated[str, Meta(pattern=r"^[a-z0-9][a-z0-9_.-]{0,40}$")]
    #: A short first sentence before an explanation (the robot starts talking sooner).
    openings: Annotated[list[Annotated[str, Meta(min_length=1, max_length=40)]], Meta(min_length=1)]
    answer_probe: Probe
    no_match: NoMatch
    #: Optional: without it a question about maths beyond the bank gets the no-match line and the hint.
    beyond: Beyond | None = None
    follow_up: FollowUp
    concept: Annotated[list[Concept], Meta(min_length=1)]

    def get(self, concept_id: str) -> Concept | None:
        """The concept with this id."""
        return self._by_id().get(concept_id)

    def _by_id(self) -> dict[str, Concept]:
        return {c.id: c for c in self.concept}


@functools.lru_cache(maxsize=512)
def _values(text: str) -> frozenset[Fraction]:
    """The numbers a sentence states, as the quiz hears them."""
    return frozenset(abs(v) for v in numbers(text.lower()))


def _check(explain: ExplanationBank, questions: Bank | None, where: str) -> ExplanationBank:
    topics = {q.topic for q in questions.questions} if questions is not None else None
    if questions is not None and explain.bank != questions.name:
        raise ConfigError(f"{where}: $.bank", f"{explain.bank!r} is not the question bank {questions.name!r}")
    seen: set[str] = set()
    lines: list[tuple[str, str]] = []  # (field, sentence) for the reply checker
    for i, concept in enumerate(explain.concept):
        at = f"{where}: $.concept[{i}]"
        if concept.id in seen:
            raise ConfigError(f"{at}.id", f"{concept.id!r} is used twice")
        seen.add(concept.id)
        for j, topic in enumerate(concept.topics):
            if topics is not None and topic != ANY_TOPIC and topic not in topics:
                known = ", ".join(sorted(topics))
                raise ConfigError(f"{at}.topics[{j}]", f"{topic!r} is not a topic of the question bank ({known} or any)")
        for j, text in enumerate(concept.explanations):
            lines.append((f"{at}.explanations[{j}]", text))
            lines += [(f"{at}.examples[{k}] (with explanations[{j}])", f"{text} {example}") for k, example in enumerate(concept.examples)]
    replies = [("answer_probe.replies", explain.answer_probe.replies), ("no_match.replies", explain.no_match.replies)]
    if explain.beyond is not None:
        replies.append(("beyond.replies", explain.beyond.replies))
    for name, texts in replies:
        lines += [(f"{where}: $.{name}[{j}]", text) for j, text in enumerate(texts)]
    # Each sentence as the robot would say it, through the checker's layers before meaning (the
    # validator's rules: length, words, markup); the whole reply checker, meaning included, judges
    # the sentence actually said, with the question's answers (services/quiz/explainer.py).
    for field, text in lines:
        verdict, _ = before_meaning(text, None, "", ())
        if verdict is not None:
            raise ConfigError(field, f"{text!r} cannot be said ({verdict.verdict}: {verdict.reason})")
    return explain


def load(path: Path, questions: Bank | None = None) -> ExplanationBank:
    """Load and check an explanation bank (against its question bank's topics when given)."""
    return _check(load_toml(path, ExplanationBank, "explanation bank"), questions, str(path))


def builtin(questions: Bank) -> ExplanationBank | None:
    """The explanation bank shipped for a question bank, or ``None`` when there is none."""
    files = resources.files("heedful.quiz") / "explanations" / f"{questions.name}.toml"
    if not files.is_file():
        return None
    with resources.as_file(files) as path:
        return load(path, questions)


def resolve(name_or_path: str, questions: Bank) -> ExplanationBank | None:
    """The explanation bank for ``questions``: a file by path, or (empty) the one shipped for it."""
    if not name_or_path:
        return builtin(questions)
    return load(Path(name_or_path), questions)
