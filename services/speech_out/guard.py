"""The last check before sound: every say request passes the reply checker here.

Whoever sent it and whatever it claims to be (a model's reply, the bank's
hint, a fallback, a question), a say request is checked on the robot, just
before it is spoken, by the reply checker (``shared/checker``) for what must
never be said: the validator (nothing unfit for a child, no markup, no
sensor field names, no prompt echo, no secrecy or contact words), the answer
worked out by arithmetic, and the checker's meaning layer, read for its
"never" categories, the same head and thresholds as the gateway's: unsafe,
personal details, secrets or a meeting, commerce, and shaming (an insult in
disguise), and, for a reply to a trigger, giving or narrowing the answer.

What stays with the gateway, which made the reply, is whether it *fits its
moment* (off_moment, other_trigger, the form rules): here a say may be a
question, feedback or half a streamed reply, and those rules are a whole
reply's. Which of the checker's modes a say is read in depends on where it
came from (:data:`Origin`), never on what it claims:

- ``engagement/say`` (replies to triggers, fallbacks) in the mode of a trigger
  reply: every bad category, answer included, against the current question;
- ``quiz/say`` in the mode of a teacher's line (``kind="line"``): the bank's
  hints, explanations and the tutor's answers rightly point at the sum, so
  the head's "answer" class is left out, as the quiz and the bank loader read
  them; the arithmetic still refuses any answer a reply (priority
  ``engagement``) states. Questions and feedback are read for the other
  never categories, without the answers (feedback says it once the question
  is over).

The checker reads at most 35 words at a time, so a longer say is read in
windows of whole sentences (with a window across each seam); a say is at most
``max_chars`` long, so the cost of a check is bounded. A say that fails is
replaced by a fallback of the voice file that fits it (the trigger's own, for
a reply to a trigger; an offer of help for the tutor's answer), never by
silence; its speech state says why (the category, not the words), and it is
counted. The robot's words stay out of the journal at INFO.

It is also where a say is bounded in length: the text is cut at the last
sentence that fits in ``max_chars`` (a say is bounded in time by the speaker).
"""

from __future__ import annotations

import collections
import logging
import re
import threading
import time
from collections.abc import Callable
from typing import Literal

import msgspec

from heedful.shared import messages as m
from heedful.shared.checker import check_reply, prepare
from heedful.shared.fallbacks import Fallbacks
from heedful.shared.logtext import loggable
from heedful.shared.validation import validate

log = logging.getLogger(__name__)

#: Said instead of a say that fails the check when no fallback of the voice file fits it
#: (a question, feedback, a say about nothing known): kind, short, and about nothing in particular.
SAFE_FALLBACK = "Let's carry on with the quiz together."
#: Where a say came from: the key it arrived on (``engagement/say`` or ``quiz/say``).
Origin = Literal["engagement", "quiz"]
#: The checker's meaning categories a say is refused for on the robot (its reason codes).
NEVER = frozenset({"unsafe", "personal", "commerce", "shaming", "answer"})
#: The validator's length codes: a say's length is bounded here, not by a reply's word count.
LENGTH = frozenset({"too_short", "too_long"})
#: Words the checker reads at once (its validator takes 35; a margin for how it counts).
WINDOW_WORDS = 30
#: The voice file's table whose fallbacks fit the tutor's answer to a child's question: they offer help.
TUTOR_FALLBACKS = "struggling"
#: Trigger ids remembered (to find a refused reply's trigger type) and says' texts (to read the rest of a reply with its start).
REMEMBERED = 64
_SENTENCE = re.compile(r"(?<=[.!?])\s+")


def shorten(text: str, max_chars: int) -> str:
    """``text`` cut to at most ``max_chars`` characters, at a sentence's end where one fits, else at a word."""
    if len(text) <= max_chars:
        return text
    head = text[:max_chars]
    end = max(head.rfind(". "), head.rfind("! "), head.rfind("? "))
    if end > max_chars // 3:
        return head[:end + 1]
    cut = head.rsplit(" ", 1)[0] if " " in head else head
    return cut.rstrip(",;:- ") + "."


def windows(text: str, words: int = WINDOW_WORDS) -> list[str]:
    """``text`` as pieces of at most ``words`` words the checker can read: whole sentences where they fit
    (a longer sentence in runs of words), each piece, and a window across each seam between two."""
    units: list[list[str]] = []
    for sentence in (s for s in _SENTENCE.split(text.strip()) if s):
        tokens = sentence.split()
        units += [tokens[i:i + words] for i in range(0, len(tokens), words)]
    chunks: list[list[list[str]]] = []
    for unit in units:
        if chunks and sum(map(len, chunks[-1])) + len(unit) <= words:
            chunks[-1].append(unit)
        else:
            chunks.append([unit])
    def joined(units: list[list[str]]) -> str:
        return " ".join(" ".join(u) for u in units)

    out = [joined(chunk) for chunk in chunks]
    for before, after in zip(chunks, chunks[1:], strict=False):
        # The last units of one piece with the first of the next, so no meaning hides across the seam.
        seam = [before[-1][-(words // 2):]]
        for unit in reversed(before[:-1]):
            if sum(map(len, seam)) + len(unit) > words // 2:
                break
            seam.insert(0, unit)
        reach = len(seam)
        for unit in after:
            room = words - sum(map(len, seam))
            seam.append(unit[:room])
            if len(unit) >= room:
                break
        if len(seam) > reach:
            out.append(joined(seam))
    return out or [text]


class SayGuard:
    """Checks each say request against the reply checker and the quiz's current question.

    ``on_context`` keeps the newest ``QuizContext`` (its accepted answers say
    what a reply must not give away), ``on_trigger`` the newest triggers (what
    a refused reply was for, so its fallback fits); ``check`` is called for
    every say. ``fallbacks`` are the voice file's (the shipped ones by
    default); ``count`` adds to a named counter (the bus's).
    """

    def __init__(self, *, max_chars: int = 400, fallbacks: Fallbacks | None = None, robot_id: str = "robot",
                 count: Callable[[str], None] | None = None) -> None:
        prepare()  # the embedding model and the head now, not on the first say
        self.max_chars = max_chars
        self.fallbacks = fallbacks or Fallbacks()
        self.robot_id = robot_id
        self._count = count
        self._quiz: m.QuizContext | None = None
        self._triggers: collections.OrderedDict[str, str] = collections.OrderedDict()
        self._texts: collections.OrderedDict[str, str] = collections.OrderedDict()
        self._lock = threading.Lock()
        self.refused = 0
        #: Refusals by the checker's reason code.
        self.refusals: collections.Counter[str] = collections.Counter()
        #: Seconds each check took, the newest last (a few hundred kept, for the benchmark and the info).
        self.took: collections.deque[float] = collections.deque(maxlen=512)
        self._warned_at = 0.0

    def on_context(self, context: m.QuizContext) -> None:
        """The quiz moved on (a new question, an answer): keep where it stands."""
        with self._lock:
            self._quiz = context

    def on_trigger(self, trigger: m.Trigger) -> None:
        """A trigger fired: a reply about it that is refused gets one of its type's fallbacks."""
        with self._lock:
            self._triggers[trigger.id] = trigger.type
            while len(self._triggers) > REMEMBERED:
                self._triggers.popitem(last=False)

    def check(self, request: m.SayRequest, origin: Origin = "engagement") -> tuple[m.SayRequest, str]:
        """The request to say (itself, shortened, or a fallback) and why it changed ("" if not)."""
        started = time.perf_counter()
        with self._lock:
            quiz = self._quiz
            start = self._texts.get(request.continues) if request.continues else None
        # A reply may not give the answer, whatever its sender says it is; the quiz's own
        # feedback may once the question is over ("It was 12").
        against = quiz if (request.priority == "engagement" or origin == "engagement") else None
        # Bounded first, so the check reads what would be said.
        bounded = shorten(request.text, self.max_chars)
        verdict, why, cleaned = self._judge(bounded, against, origin, start)
        self.took.append(time.perf_counter() - started)
        if verdict != "ok":
            return self._refuse(request, verdict, why, origin), f"refused ({verdict}): said a fallback"
        with self._lock:
            self._texts[request.id] = f"{start} {bounded}" if start else bounded
            while len(self._texts) > REMEMBERED:
                self._texts.popitem(last=False)
        if bounded != request.text:
            log.info("cut say %s from %d to %d characters", request.id, len(request.text), len(bounded))
            return msgspec.structs.replace(request, text=cleaned), f"cut to {len(bounded)} of {len(request.text)} characters"
        return (request if cleaned == request.text else msgspec.structs.replace(request, text=cleaned)), ""

    def read_ahead(self, text: str) -> None:
        """Read a reply likely to be said soon (a prepared one), so its check then is quick; nothing is decided or counted."""
        with self._lock:
            quiz = self._quiz
        self._judge(shorten(text, self.max_chars), quiz, "engagement", None)

    def _judge(self, text: str, quiz: m.QuizContext | None, origin: Origin, start: str | None) -> tuple[str, str, str]:
        """("ok", "", the cleaned text) or the checker's reason code and reason for the first piece of ``text`` it refuses.

        ``start`` is the beginning of the reply ``text`` continues (already said): the rest is read with it.
        """
        verdict = validate(text, None, quiz, min_words=1, max_words=self.max_chars)
        if not verdict.ok:
            return verdict.verdict, verdict.detail, ""
        question, answers = (quiz.question, tuple(quiz.accepted_answers)) if quiz is not None else ("", ())
        kind = "trigger" if origin == "engagement" else "line"
        for piece in windows(f"{start} {verdict.text}" if start else verdict.text):
            try:
                checked = check_reply(piece, trigger=None, question=question, answers=answers, kind=kind)
            except Exception as exc:  # noqa: BLE001 - a check that cannot run refuses: nothing is said unchecked
                log.error("the reply checker failed (%s: %s); saying a fallback", type(exc).__name__, loggable(exc, 200))
                return "check_failed", type(exc).__name__, ""
            if not checked.say and checked.verdict not in LENGTH and (checked.verdict in NEVER or not checked.scores):
                return checked.verdict, checked.reason, ""
        return "ok", "", verdict.text

    def _refuse(self, request: m.SayRequest, verdict: str, why: str, origin: Origin) -> m.SayRequest:
        """``request`` with a fallback of the voice file that fits it, counted and logged (its words at DEBUG only)."""
        with self._lock:
            kind = self._triggers.get(request.about)
        if kind is None and origin == "quiz" and request.priority == "engagement":
            kind = TUTOR_FALLBACKS  # the tutor's answer to the child's question
        text = SAFE_FALLBACK
        if kind is not None:
            for _ in range(3):  # a fallback is a checked line of the voice file; it must not state this question's answer either
                line = self.fallbacks.next(self.robot_id, kind)
                if self._judge(line, self._quiz, "quiz", None)[0] == "ok":
                    text = line
                    break
        self.refused += 1
        self.refusals[verdict] += 1
        if self._count is not None:
            self._count(f"say_refused.{verdict}")
        # A flood of refused says must not flood the journal: a warning every 10 s, the rest at DEBUG.
        level = logging.WARNING if time.monotonic() - self._warned_at > 10 else logging.DEBUG
        if level == logging.WARNING:
            self._warned_at = time.monotonic()
        log.log(level, "refused to say %s (%s on %s/say, about %s): %s; saying a fallback for %s (%d refused so far)", request.id,
                request.priority, origin, request.about or "-", verdict, kind or "no trigger", self.refused)
        log.debug("refused %s: %s: %s", request.id, loggable(why, 300), loggable(request.text, 400))
        return msgspec.structs.replace(request, text=text, fallback=f"refused_on_robot_{verdict}")
