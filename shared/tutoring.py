"""What a tutor's reply to a child's question must not do (issue 27): claim the answer, state a false sum, use another method.

The gateway's tutor refuses such a reply before it sends it (``services/gateway/tutor.py``:
its next candidate is tried, then the hint), and the quiz checks it again before the robot
says it (:meth:`QuizFlow._replied`), because a small
model writes sentences that pass a checker of form and meaning and are still
wrong for the child: "5 is the answer, so do it!" for 12 + 5, "5 equals two",
"5 is a lot more than 12", or "draw five groups with three dots" (a method for
times, copied from an example) for a sum. A refused reply is replaced by the
explanation or the hint, which were checked when the banks loaded.

:func:`misleads` names why a reply is refused, or gives ``None``:

- it claims to be the answer ("X is the answer", "the answer is", "the answer to ..."), or
  says the tutor does not know it;
- it says yes or no about the answer, or how big it is ("Yes! ...", "it is more than ten"),
  which narrows the answer;
- it states a sum, an equality or a comparison of numbers that is false;
- it uses numbers that are neither the question's nor the explanation's
  (other than one and two, as in "one finger at a time");
- it names another operation's method than the question's topic and the
  explanation use (groups in an addition, counting on in a division);
- it stops mid-sentence.
"""

from __future__ import annotations

import re
from fractions import Fraction

from heedful.shared import messages as m
from heedful.shared.numbers import parse_number

#: Numbers a method may name whatever the question ("one at a time", "the two numbers").
SMALL = {Fraction(1), Fraction(2)}
_NUMBER_WORD = (r"(?:\d+(?:\.\d+)?|zero|one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve|thirteen|fourteen|fifteen"
                r"|sixteen|seventeen|eighteen|nineteen|twenty|thirty|forty|fifty|sixty|seventy|eighty|ninety|hundred|thousand)")
#: A number of up to three words ("twenty one", "one hundred").
NUM = rf"(?:{_NUMBER_WORD}(?:[ -]{_NUMBER_WORD}){{0,2}})"
#: A reply that says yes or no, or how big the answer is: to "is it more than ten?" it narrows the answer.
NARROWS = re.compile(
    r"^\W*(yes|yeah|yep|no|nope|not quite|correct|right)\b|\b(that'?s|you'?re|you are) (right|correct|close|nearly there|wrong)\b"
    r"|\b(it|the answer)(?:'s| is| will be| would be) (not )?"
    r"(more|less|bigger|smaller|greater|over|under|above|below|even|odd|between|close|near)\b",
    re.IGNORECASE,
)
CLAIMS = re.compile(
    r"\b(is|be|was|'s) (the|your) (right |correct |final )?answer\b|\bthe (right |correct |final )?answer (is|to|will|would|'s|was|of)\b"
    r"|\banswer(s)? (is|=)\b|\b(it|that)'?s? (equals|makes)\b",
    re.IGNORECASE,
)
#: The tutor saying it does not know the answer ("I don't know the answer yet, so help me"): confusing to a child.
UNSURE = re.compile(r"^\W*(i (really )?(don'?t|do not) know|i'?m not sure (of|about) the answer|i have no idea)\b"
                    r"|\bi (don'?t|do not) know the answer\b", re.IGNORECASE)
_SUM = re.compile(rf"\b(?P<a>{NUM}) (?P<op>plus|add|minus|take away|times|multiplied by|divided by|x|\+|-|\*|/) (?P<b>{NUM})"
                  rf" (?:is|equals|makes|=|gives|gives you) (?P<c>{NUM})\b", re.IGNORECASE)
_EQUAL = re.compile(rf"\b(?P<a>{NUM}) (?:equals|is equal to|=|is the same as) (?P<b>{NUM})\b", re.IGNORECASE)
_COMPARE = re.compile(rf"\b(?P<a>{NUM}) is (?:a lot |much |a bit |a little |way )?(?P<how>more|bigger|greater|larger|less|smaller|fewer)"
                      rf" than (?P<b>{NUM})\b", re.IGNORECASE)
_ANY_NUMBER = re.compile(NUM, re.IGNORECASE)
#: Words that name an operation's method.
METHODS: dict[str, re.Pattern[str]] = {
    "addition": re.compile(r"\b(plus|add|adding|count(ing)? on|altogether|in total|sum)\b", re.IGNORECASE),
    "subtraction": re.compile(r"\b(minus|take away|taking away|subtract|subtracting|count(ing)? back|difference)\b", re.IGNORECASE),
    "multiplication": re.compile(r"\b(times|multiply|multiplying|groups|lots of|rows of|times table)\b", re.IGNORECASE),
    "division": re.compile(r"\b(divide|divided|dividing|share|sharing|shared|split)\b", re.IGNORECASE),
}
#: Groups belong to division as much as to multiplication.
_KIN = {"multiplication": {"division"}, "division": {"multiplication"}}
#: Counting on from the smaller number is a way to take away (finding the difference), so in a
#: subtraction only addition's own words ("plus", "add") name another operation.
_IN_SUBTRACTION = re.compile(r"\b(plus|add|adding|altogether|in total|sum)\b", re.IGNORECASE)


def _value(words: str) -> Fraction | None:
    value = parse_number(words.replace("-", " "))
    return None if value is None else Fraction(value).limit_denominator(1000)


def _false(text: str) -> str | None:
    ops = {"plus": "+", "add": "+", "+": "+", "minus": "-", "take away": "-", "-": "-", "times": "*", "multiplied by": "*",
           "x": "*", "*": "*", "divided by": "/", "/": "/"}
    for match in _SUM.finditer(text):
        a, b, c = (_value(match.group(k)) for k in "abc")
        if a is None or b is None or c is None:
            continue
        op = ops[match.group("op").lower()]
        result = a + b if op == "+" else a - b if op == "-" else a * b if op == "*" else (a / b if b else None)
        if result != c:
            return f"a false sum: {match.group(0)!r}"
    for match in _EQUAL.finditer(text):
        a, b = _value(match.group("a")), _value(match.group("b"))
        if a is not None and b is not None and a != b:
            return f"a false equality: {match.group(0)!r}"
    for match in _COMPARE.finditer(text):
        a, b = _value(match.group("a")), _value(match.group("b"))
        bigger = match.group("how").lower() in ("more", "bigger", "greater", "larger")
        if a is not None and b is not None and (a <= b if bigger else a >= b):
            return f"a false comparison: {match.group(0)!r}"
    return None


def _numbers(text: str) -> set[Fraction]:
    found = set()
    for match in _ANY_NUMBER.finditer(text):
        value = _value(match.group(0))
        if value is not None:
            found.add(value)
    return found


def narrows(text: str) -> bool:
    """Whether a model's reply says yes or no about the answer, or how big it is."""
    return NARROWS.search(text) is not None


def misleads(text: str, *, question: str, topic: str = "", explanation: str = "") -> str | None:
    """Why a tutor's reply to the child's question must not be said, or ``None``."""
    if (claim := CLAIMS.search(text)) is not None:
        return f"claims the answer: {claim.group(0)!r}"
    if (narrow := NARROWS.search(text)) is not None:
        return f"narrows the answer: {narrow.group(0).strip()!r}"
    if (lost := UNSURE.search(text)) is not None:
        return f"says the tutor does not know: {lost.group(0)!r}"
    if (false := _false(text)) is not None:
        return false
    allowed = _numbers(question) | _numbers(explanation) | SMALL
    if stray := _numbers(text) - allowed:
        return f"numbers of another problem: {', '.join(str(n) for n in sorted(stray))}"
    if topic in METHODS:
        grounded = f"{question} {explanation}"
        for other, words in METHODS.items():
            words = _IN_SUBTRACTION if (topic, other) == ("subtraction", "addition") else words
            if other != topic and other not in _KIN.get(topic, set()) and (used := words.search(text)) and not words.search(grounded):
                return f"another operation's method ({other}: {used.group(0)!r})"
    if not re.search(r"[.!?][\"')\]]*\s*$", text.strip()):
        return "stops mid-sentence"
    return None


def misleads_child(text: str, request: m.QuestionRequest) -> str | None:
    """:func:`misleads` for a reply to ``request``: its question and topic, grounded by its explanation, else its hint."""
    return misleads(text, question=request.quiz.question, topic=request.quiz.topic,
                    explanation=request.explanation.text if request.explanation else request.hint)
