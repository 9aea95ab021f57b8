"""Patience: the quiz does not act at once on words a child may still be finishing (issue 28).

A child thinking aloud stops and goes on: "Seven... no, eight", "Fifty... fifty
six", "I don't know... oh, is it twelve?". Speech-in closes an utterance after
a short pause when its words read finished, so such a turn can reach the quiz
in two pieces, and the first alone would be graded. A teacher who hears a
wrong answer, "I don't know" or words that mean nothing yet waits a moment
(the "wait time" after a pupil's answer) before answering; one who hears the
right answer or a request answers at once. So does the quiz:

- a piece the quiz finds uncertain (a wrong answer, not knowing, nothing it
  can read: the flow decides) is held until ``patience_sec`` after its last
  word (:meth:`Patience.hold`);
- if speech-in says the child started speaking again after that word
  (``VoiceActivity``, :meth:`Patience.started`), the quiz waits for those
  words, at most ``more_sec``, and reads both pieces as one turn
  (:meth:`Patience.take`), which it may hold again;
- a held turn whose patience ran out with nothing more said is acted on as it
  is (:meth:`Patience.due`).

Pure and clocked by its caller: the quiz flow uses it on the bus's times, the
listening bench on the audio's, so the bench scores the turns the quiz reads.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass

from .intent import Intent


def uncertain(intent: Intent, right: Callable[[float], bool]) -> bool:
    """Whether a patient teacher waits before answering what was said: a wrong answer (``right`` says which values
    answer the question; the child may still put it right), not knowing (they may still find it) or nothing the
    quiz can read yet. A right answer, a question, a request or a remark is answered at once."""
    if intent.kind == "answer":
        return intent.value is not None and not right(intent.value)
    return intent.kind in ("dont_know", "unclear")


@dataclass(frozen=True)
class Piece:
    """Words the child said, and where their voice lies (seconds, the clock of speech-in's stamps)."""

    text: str
    start: float
    end: float


def joined(first: str, then: str) -> str:
    """Two pieces of one turn as one text, the pause between them written as a pause ("Seven." "No, eight." is
    "Seven. No, eight.", read 8; "Fifty" "six" is "Fifty, six", read 56)."""
    first, then = first.strip(), then.strip()
    if not first or not then:
        return first or then
    return f"{first} {then}" if re.search(r"[.,!?…]$", first) else f"{first}, {then}"


@dataclass
class Patience:
    """Holds the child's uncertain words for a while, and joins what they say next to them."""

    #: After the last word of a held piece, how long the child may stay quiet and still go on.
    patience_sec: float = 2.5
    #: Once the child speaks again, how long their words are waited for (speech-in's longest utterance and its
    #: longest pause, and the recogniser's time).
    more_sec: float = 20.0
    held: Piece | None = None
    #: Where the voice after the held piece began, while its words are awaited; else None.
    more: float | None = None
    #: When the held piece is acted on, if nothing comes first.
    until: float = 0.0
    #: Where the voice of the last utterance speech-in opened began (it may open before the piece
    #: before it is written down), until its words or its drop come.
    latest: float | None = None

    def take(self, piece: Piece) -> Piece:
        """Words that arrived: joined to the held piece, if one is held (the hold ends here)."""
        held, self.held, self.more = self.held, None, None
        if self.latest is not None and self.latest <= piece.start + 1e-3:
            self.latest = None  # these are its words
        if held is None:
            return piece
        return Piece(joined(held.text, piece.text), held.start, max(held.end, piece.end))

    def hold(self, piece: Piece, now: float) -> bool:
        """Hold ``piece``, the child's words so far, for the patience window; False when that has run out already."""
        if self.patience_sec <= 0:
            return False
        self.held = piece
        if self.latest is not None and self.latest > piece.end:  # the child is speaking again already
            self.more, self.until = self.latest, now + self.more_sec
            return True
        # Counted from the last word; bounded by the window from now, whatever the two clocks say.
        self.until = min(now + self.patience_sec, piece.end + self.patience_sec)
        if self.until <= now:
            self.held = None
            return False
        return True

    def started(self, start: float, now: float) -> None:
        """Speech-in opened an utterance whose voice began at ``start``."""
        self.latest = start if self.latest is None else max(self.latest, start)
        if self.held is not None and start > self.held.end and self.more is None:
            self.more, self.until = start, now + self.more_sec

    def dropped(self, start: float, now: float) -> None:
        """The utterance that began at ``start`` ended with no words: what it was waited for ends too."""
        if self.latest is not None and abs(self.latest - start) < 1e-3:
            self.latest = None
        if self.held is not None and self.more is not None and abs(self.more - start) < 1e-3:
            self.more = None
            self.until = min(now + self.patience_sec, max(now, self.held.end + self.patience_sec))

    def due(self, now: float) -> Piece | None:
        """The held piece, if its time has come (nothing more was said, or the words after it never came)."""
        if self.held is None or now < self.until:
            return None
        held, self.held, self.more = self.held, None, None
        return held

    def clear(self) -> None:
        """Forget what is held (the question moved on)."""
        self.held, self.more = None, None
