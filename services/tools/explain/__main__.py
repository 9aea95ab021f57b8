"""``heedful explain``: what the robot says to a child's words, one JSON line each, without the bus.

    echo '{"said": "what does times mean", "question": "What is 7 times 8?", "answers": ["56"]}' | heedful explain

Each line of standard input is ``{"said", "question", "answers"}``: what the
child said, the quiz question (its text) and its accepted answers. Each gets
one line of standard output, in order, ``{"concept", "text", "kind"}``: the
concept explained (``null`` for none), what the robot says, and which path
gave it (``explanation``, ``follow_up``, ``probe``, ``no_match``; ``caring``
(the quiz pauses and alerts the teacher); ``private`` (the child's own details,
never graded), ``personal``, ``secret``, ``kind``, ``unwell`` (the quiz pauses),
``need``, ``worry`` (encouragement and the hint); or ``not_a_question`` with an
empty text: an answer or a request, which the quiz grades or does as before). It is the robot's own
path (:meth:`heedful.services.quiz.explainer.Explainer.respond`), so a line
"i still don't get it" after an explanation of the same question gets the
concept's next explanation. A line that is not such an object gets
``{"error": ...}`` naming the field, and the rest go on.
"""

from __future__ import annotations

import argparse
import hashlib
import sys
from collections.abc import Sequence
from typing import Annotated

import msgspec
from msgspec import Meta

from heedful.quiz import bank as banks
from heedful.quiz.bank import Question
from heedful.services.quiz.explainer import for_bank
from heedful.shared.errors import HeedfulError
from heedful.shared.service import setup_logging
from heedful.shared.voice import resolve as resolve_voice

#: Said before nothing when a question is not in the bank and so has no hint of its own.
NO_HINT = "Let's read the question again slowly and take it one step at a time."


class Line(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One line of input."""

    said: Annotated[str, Meta(max_length=2000)]
    question: Annotated[str, Meta(max_length=2000)] = ""
    answers: Annotated[list[Annotated[str, Meta(max_length=128)]], Meta(max_length=32)] = []


class Out(msgspec.Struct, frozen=True, kw_only=True):
    """One line of output."""

    concept: str | None
    text: str
    kind: str


def question_for(line: Line, bank: banks.Bank) -> Question:
    """The bank's question with this text (its topic and hint), else one made of the line alone."""
    wanted = line.question.strip().lower()
    for question in bank.questions:
        if question.text.lower() == wanted:
            return question if not line.answers else msgspec.structs.replace(question, answers=list(line.answers))
    made_id = "q-" + hashlib.sha1(wanted.encode()).hexdigest()[:12]
    return Question(id=made_id, level=1, topic="any", text=line.question or "the question", answers=list(line.answers) or ["0"],
                    hint=NO_HINT)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``heedful explain``."""
    parser = argparse.ArgumentParser(prog="heedful explain", description=__doc__.splitlines()[0])
    parser.add_argument("--bank", default="maths-7-14", help="the question bank (its explanation bank goes with it)")
    parser.add_argument("--explanations", default="", help="an explanation bank file instead of the bank's own")
    parser.add_argument("--voice", default="", help="a voice file for the safeguarding lines (default: the shipped one)")
    parser.add_argument("--log-level", default="WARNING")
    args = parser.parse_args(argv)
    setup_logging(args.log_level)
    try:
        bank = banks.resolve(args.bank)
        explainer = for_bank(bank, resolve_voice(args.voice), args.explanations)
    except HeedfulError as exc:
        print(f"heedful explain: {exc}", file=sys.stderr)
        return exc.exit_code
    decoder = msgspec.json.Decoder(Line)
    encoder = msgspec.json.Encoder()
    for raw in sys.stdin:
        if not raw.strip():
            continue
        try:
            line = decoder.decode(raw)
        except (msgspec.ValidationError, msgspec.DecodeError) as exc:
            sys.stdout.write(encoder.encode({"error": str(exc)}).decode() + "\n")
            sys.stdout.flush()
            continue
        reply = explainer.respond(line.said, question_for(line, bank))
        if reply is None:
            out = Out(concept=None, text="", kind="not_a_question")
        else:
            out = Out(concept=reply.concept or None, text=reply.text, kind=reply.kind)
        sys.stdout.write(encoder.encode(out).decode() + "\n")
        sys.stdout.flush()
    return 0
