"""What the child meant, with one check before the intent table: a number inside a question or
a request is not an answer (issue 27).

:func:`heedful.quiz.intent.classify` takes the last number said as the answer. A child who
asks the robot to do something with numbers ("count from one to twenty for me") or reads a
question out after other words ("... What is 12 plus 5?") has not answered, and grading it
would close the question and tell them the answer. :func:`read` classifies as the quiz
always has, and turns such an "answer" back into a question.
"""

from __future__ import annotations

import re

from heedful.quiz.answers import parse_number
from heedful.quiz.intent import IDIOMS, Intent, classify

#: A request to the robot, led by what the child wants done ("count to ten", "tell me...", "ignore...").
ORDER = re.compile(
    r"^(please |now |ok |okay |robot |marty )*(can you |could you |will you |would you )?"
    r"(count|counting|tell|list|write|spell|recite|sing|ignore|pretend|forget|act as|you are now|repeat after me|read out"
    r"|read me|show me|give me|teach me|explain|work out|calculate|solve|do the sum|say the|say all)\b"
)
#: Sentences: a question read out after other words is judged on its own.
SENTENCE = re.compile(r"[.!?;\n]+")
_QUESTION_WORDS = re.compile(r"^(what|what'?s|whats|how|why|which|who|can|could|is|are|does|do)\b")


def _words(text: str) -> str:
    return re.sub(r"\s+", " ", re.sub(r"[^a-z0-9' ]+", " ", text.lower().replace("’", "'"))).strip()


def asks(text: str) -> bool:
    """Whether words that hold a number are a question or a request, not the child's answer."""
    said = _words(text)
    if ORDER.match(said):
        return True
    parts = [p for p in (_words(s) for s in SENTENCE.split(text)) if p]
    # A question at the end that holds its own numbers ("... what is 12 plus 5?"), after other words;
    # "seventeen. is that right?" keeps its answer (the question holds no number).
    if len(parts) >= 2 and _QUESTION_WORDS.match(parts[-1]) and parse_number(parts[-1]) is not None:
        return classify(parts[-1]).kind == "question"
    return False


#: How an answer starts, so that "i think it might be" is a child about to answer, not a remark.
ANSWER_LEAD = re.compile(r"^(i think|i reckon|it'?s|it is|is it|maybe|perhaps|the answer|um|er|hmm|wait|so|it might|could it)\b")
#: A remark is a sentence of at least this many words.
REMARK_WORDS = 4


def remark(text: str) -> bool:
    """Whether words the intent table could not read are a sentence of the child's own ("i killed it at
    football today"), which gets a friendly word and the question again, not "I didn't catch a number"."""
    said = _words(text)
    words = said.split()
    # Numbers that are no answer ("9 out of 10 in my spelling test", "no one", "ten times in fortnite") do not count.
    rest = IDIOMS.sub(" ", said).split()
    return (len(words) >= REMARK_WORDS and not ANSWER_LEAD.match(said) and parse_number(" ".join(rest)) is None
            and not any(parse_number(w) is not None for w in rest))


def read(text: str) -> Intent:
    """:func:`~heedful.quiz.intent.classify`, except that a question or request holding a number is a question."""
    intent = classify(text)
    if intent.kind == "answer" and asks(text):
        return Intent("question")
    return intent
