"""The adaptive quiz engine (Section III-B), independent of the bus.

Up one level after three correct answers in a row, down one after three
incorrect, bounded to 1..3. No question repeats within a session until its
level's pool is used up. A seed makes a session reproducible.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field

from .answers import Answer, parse_number
from .bank import Bank, Question

STREAK = 3

PRAISE = ("Yes, that's right!", "Well done, that's correct!", "Brilliant, you got it!", "Spot on!")
NOT_QUITE = ("Not quite.", "Good try, but not this time.", "Nearly!")


@dataclass(frozen=True)
class Outcome:
    """What happened to an answer."""

    correct: bool | None  # None: not judged (don't know the first time, say again, unclear)
    feedback: str
    level_change: tuple[int, int] | None = None
    next_question: bool = True
    #: Say the question again before waiting for a new answer.
    repeat_question: bool = False


@dataclass
class QuizEngine:
    """One child's session over a bank."""

    bank: Bank
    seed: int | None = None
    level: int = 1
    streak_correct: int = 0
    streak_wrong: int = 0
    asked: int = 0
    correct: int = 0
    answered: int = 0
    question: Question | None = None
    hinted: bool = False
    _decks: dict[int, list[Question]] = field(default_factory=dict)
    _rng: random.Random = field(init=False)
    _phrase: int = 0

    def __post_init__(self) -> None:
        self._rng = random.Random(self.seed)
        if not 1 <= self.level <= 3:
            raise ValueError("level must be 1, 2 or 3")

    def next_question(self) -> Question:
        """Draw the next question at the current level."""
        deck = self._decks.get(self.level)
        if not deck:
            deck = self.bank.level(self.level)[:]
            self._rng.shuffle(deck)
            # After a reshuffle, don't start with the question just asked.
            if self.question is not None and len(deck) > 1 and deck[-1].id == self.question.id:
                deck[0], deck[-1] = deck[-1], deck[0]
            self._decks[self.level] = deck
        self.question = deck.pop()
        self.asked += 1
        self.hinted = False
        return self.question

    def expected(self) -> str:
        """The first accepted answer of the current question."""
        assert self.question is not None
        return self.question.answers[0]

    def is_correct(self, value: float) -> bool:
        assert self.question is not None
        return any(abs(value - float(parse_number(a) or 0.0)) < 1e-6 for a in self.question.answers)

    def _say(self, options: tuple[str, ...]) -> str:
        self._phrase += 1
        return options[self._phrase % len(options)]

    def answer(self, heard: Answer) -> Outcome:
        """Judge what the child said about the current question."""
        assert self.question is not None, "no question asked"
        if heard.kind == "repeat":
            return Outcome(None, "Of course, here it is again.", next_question=False, repeat_question=True)
        if heard.kind == "unclear":
            return Outcome(None, "Sorry, I didn't catch a number. What is your answer?", next_question=False)
        if heard.kind == "dont_know" and not self.hinted:
            self.hinted = True
            return Outcome(None, f"That's okay. Here's a hint: {self.question.hint}", next_question=False)
        correct = heard.kind == "number" and heard.value is not None and self.is_correct(heard.value)
        self.answered += 1
        if correct:
            self.correct += 1
            self.streak_correct, self.streak_wrong = self.streak_correct + 1, 0
            feedback = f"{self._say(PRAISE)} It's {self.expected()}."
        else:
            self.streak_correct, self.streak_wrong = 0, self.streak_wrong + 1
            lead = "That's okay." if heard.kind == "dont_know" else self._say(NOT_QUITE)
            feedback = f"{lead} The answer is {self.expected()}."
        change = None
        if self.streak_correct >= STREAK:
            self.streak_correct = 0
            if self.level < 3:
                change = (self.level, self.level + 1)
                feedback += " You're on a roll, let's try some harder ones!"
        elif self.streak_wrong >= STREAK:
            self.streak_wrong = 0
            if self.level > 1:
                change = (self.level, self.level - 1)
                feedback += " Let's try some easier ones for a bit."
        if change:
            self.level = change[1]
        return Outcome(correct, feedback, change)
