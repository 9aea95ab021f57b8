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


#: Words after a number that do not make it a count of things ("17 is it", "17 times", "12 and 5 makes 17").
_NOT_COUNTED = frozenset({
    "is", "was", "does", "yes", "plus", "minus", "times", "makes", "equals", "this", "thus", "its", "less", "guess", "thanks",
    "ones", "tens", "units", "hundreds", "thousands", "halves", "thirds", "quarters", "fifths", "tenths", "lots", "sums",
    "answers", "altogether", "always", "perhaps", "unless", "maths", "as", "us", "has", "goes", "comes", "gets",
    "and", "or", "but", "because", "cos", "so", "then", "no", "not", "wait", "actually", "sorry", "i", "im", "i'm", "think",
    "it", "it's", "the", "a", "an", "right", "wrong", "please", "now", "again", "more", "left", "in", "all", "of", "out",
    "than", "to", "from", "by", "for", "with", "on", "at", "add", "take", "away", "divided", "multiplied", "over", "point",
    "yours", "mine", "his", "hers", "ours", "theirs"})


#: Plurals without an "s" ("28 children").
_PLURALS = frozenset({"children", "people", "men", "women", "teeth", "feet", "mice", "geese", "sheep", "fish", "kids"})


def counts_other(text: str, question: str) -> bool:
    """Whether the numbers in ``text`` count things the ``question`` does not name ("i got 3 gold stars today", "there
    are 30 kids in my class"): the child telling something, not answering. A count of what the question is about
    ("17 sweets" to a sum about sweets) and a number with nothing counted after it ("i think 17") stay answers."""
    asked = {_stem(w) for w in _words(question).split()}
    words = IDIOMS.sub(" ", _words(text)).split()  # "in year 4", "one day": no count of anything
    numbers = [i for i, w in enumerate(words) if parse_number(w) is not None]
    if not numbers:
        return False
    return all(_counts(words[i + 1:i + 3], asked) for i in numbers)


def _counts(after: list[str], asked: set[str]) -> bool:
    """Whether the words ``after`` a number (at most two: "3 gold stars") name things counted that are not ``asked``."""
    for at, word in enumerate(after):
        if at and word == "ones":  # "two new ones": things, not the ones of place value
            return "one" not in asked
        if word in _NOT_COUNTED or parse_number(word) is not None:
            return False
        if (len(word) >= 3 and word.endswith("s")) or word in _PLURALS:
            return _stem(word) not in asked
    return False


def _stem(word: str) -> str:
    """``word`` without a plural ending ("stars" is "star", "pennies" is "penny")."""
    if word.endswith("ies") and len(word) > 4:
        return word[:-3] + "y"
    if word.endswith(("ches", "shes", "xes", "sses")):
        return word[:-2]
    return word[:-1] if word.endswith("s") and not word.endswith("ss") else word


def read(text: str, question: str = "") -> Intent:
    """:func:`~heedful.quiz.intent.classify`, except that a question or request holding a number is a question, and
    numbers that count things the ``question`` (its text) does not name are the child telling something (:func:`counts_other`)."""
    intent = classify(text)
    if intent.kind == "answer" and asks(text):
        return Intent("question")
    if intent.kind == "answer" and question and counts_other(text, question):
        return Intent("off_topic")
    return intent
