"""The last check before sound: every say request passes the reply checker here.

Whoever sent it and whatever it claims to be (a model's reply, the bank's
hint, a fallback, a question), a say request is checked on the robot, just
before it is spoken, by the reply checker's layers about what must never be
said (``shared/checker``: the validator, then the answer worked out by
arithmetic): nothing unfit for a child, no markup, no sensor field names, no
prompt echo, and, for a reply (priority ``engagement``: responses to
triggers and to the child's own questions), never the answer to the
question being asked, in any spelling or sum. The checker's meaning layer
(does a reply fit its moment) stays with the gateway, which made the reply:
here a say may be a question, feedback or half a streamed reply, and the
word-count rules are a reply's, not a say's. A say that fails is replaced by :data:`SAFE_FALLBACK`,
and its speech state says why (``detail``), so the one sentence cannot get
past a broken or impostor gateway, engagement service or quiz.

It is also where a say is bounded in length: the text is cut at the last
sentence that fits in ``max_chars`` (a say is bounded in time by the speaker).
"""

from __future__ import annotations

import logging
import threading

import msgspec

from heedful.shared import messages as m
from heedful.shared.checker.arithmetic import gives_answer
from heedful.shared.logtext import loggable
from heedful.shared.validation import validate

log = logging.getLogger(__name__)

#: Said instead of a say that fails the check: kind, short, and about nothing in particular.
SAFE_FALLBACK = "Let's carry on with the quiz together."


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


class SayGuard:
    """Checks each say request against the reply rules and the quiz's current question.

    ``on_context`` keeps the newest ``QuizContext`` (its accepted answers say
    what a reply must not give away); ``check`` is called for every say.
    """

    def __init__(self, *, max_chars: int = 400) -> None:
        self.max_chars = max_chars
        self._quiz: m.QuizContext | None = None
        self._lock = threading.Lock()
        self.refused = 0

    def on_context(self, context: m.QuizContext) -> None:
        """The quiz moved on (a new question, an answer): keep where it stands."""
        with self._lock:
            self._quiz = context

    def check(self, request: m.SayRequest) -> tuple[m.SayRequest, str]:
        """The request to say (itself, shortened, or the safe fallback) and why it changed ("" if not)."""
        with self._lock:
            quiz = self._quiz
        # The quiz's own feedback may say the answer once the question is over ("It was 12");
        # a reply may not, whatever its sender says it is.
        against = quiz if request.priority == "engagement" else None
        # Bounded first, so the check reads what would be said (the length is the bound's, not a reply's word count).
        bounded = shorten(request.text, self.max_chars)
        verdict = validate(bounded, None, against, min_words=1, max_words=self.max_chars)
        if verdict.ok and against is not None and (why := gives_answer(verdict.text, against.question, against.accepted_answers)):
            verdict = type(verdict)("gives_answer", why)
        if not verdict.ok:
            self.refused += 1
            log.warning("refused to say %s (%s, from %s): %s %s; saying the safe fallback", request.id, request.priority,
                        request.about or "-", verdict.verdict, loggable(verdict.detail, 200))
            return msgspec.structs.replace(request, text=SAFE_FALLBACK), f"refused ({verdict.verdict}): said the safe fallback"
        if bounded != request.text:
            log.info("cut say %s from %d to %d characters", request.id, len(request.text), len(bounded))
            return msgspec.structs.replace(request, text=verdict.text), f"cut to {len(bounded)} of {len(request.text)} characters"
        return (request if verdict.text == request.text else msgspec.structs.replace(request, text=verdict.text)), ""
