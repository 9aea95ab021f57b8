"""The output validator: nothing reaches the robot's speaker unless it passes.

The paper's rules (5 to 35 words, no raw sensor field names) plus what a
teacher and a parent expect of a robot talking to a child: no numbers read off
the sensors, no markup, HTML, links or emoji, one short paragraph, nothing
unfit for a child (``unsafe``: profanity, unkind words, secrecy,
contact-seeking), and never the answer to the question being asked, in any
spelling the quiz itself would accept from the child.

Every check reads the text after ``normalise`` (NFKC, invisible characters
gone), and the word checks read it folded (look-alike letters made Latin), so
a disguise that a voice would still read out does not get past.
"""

from __future__ import annotations

import functools
import re
import unicodedata
from collections import Counter
from dataclasses import dataclass, field
from fractions import Fraction

from .messages import SENSOR_FIELDS, Observation, QuizContext
from .normalise import count_words, fold, normalise
from .numbers import IDIOMS, numbers
from .unsafe import blocked_word, prepare, unsafe_phrase

#: A reply of one or two words is a fragment ("Look here!", "Twelve."); three make a short reply a child
#: follows ("Look here, please.", "Yes? Go on."), as a teacher says them.
MIN_WORDS = 3
MAX_WORDS = 35

#: Field names the paper saw leak (``gaze_ratio``, ``head_yaw``) beside our own.
#: ("observation" and "snapshot" are ordinary words; as prompt labels they are
#: caught by ``PROMPT_LABELS``.)
EXTRA_FIELD_NAMES = ("gaze_ratio", "head_yaw", "head_pitch", "trigger_type")
#: Spaced forms that are also ordinary English, so they are allowed.
ORDINARY_PHRASES = {"hand raised", "head moving"}
_NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?![\w])")
_SNAKE = re.compile(r"\b[a-z]+(?:_[a-z]+)+\b")
_MARKUP = re.compile(r"(\*\*|__|`|^\s*#|^\s*[-*]\s|\[[^\]]*\]\([^)]*\)|\{|\})", re.M)
#: "one" that is a pronoun, not a number: "this one", "one more go", "no one".
_PRONOUN_ONE = re.compile(
    r"\b(this|that|the next|next|each|every|which|any|another|no|the right|the last|a) one\b|\bone (more|of|by one|at a time|another)\b"
)
_QUOTES = "\"'“”‘’"
#: The prompt's own headings: a response holding one is the model echoing its instructions.
PROMPT_LABELS = ("situation:", "observation:", "quiz:", "your last responses", "you are marty", "write what marty says")
#: The robot talks to the child, not about them.
THIRD_PERSON = ("the user", "the child", "the student", "the learner")


# The word lists and the look-alike table are read now, not on the first sentence
# of the first streamed reply.
prepare()


@dataclass(frozen=True)
class Verdict:
    """What the validator thinks of one output: ``ok`` or the reason it was refused."""

    verdict: str
    detail: str = ""
    text: str = ""
    #: The reply checker's scores (``shared/checker/``), where it ran: to pick the best of several.
    scores: dict[str, float] = field(default_factory=dict, compare=False)

    @property
    def ok(self) -> bool:
        return self.verdict == "ok"


def _spaced(name: str) -> str:
    return name.replace("_", " ")


FIELD_FORMS: tuple[str, ...] = tuple(
    form
    for name in (*SENSOR_FIELDS, *EXTRA_FIELD_NAMES)
    for form in sorted({name, _spaced(name)})
    if form not in ORDINARY_PHRASES and "_" in name
)
#: Fields whose name is one ordinary English word ("frowning", "yawning"): "Frowning a bit? Let's try
#: another way." says what a person sees, not a reading, so the word is a field name only where it
#: is written as one: a label with a value ("frowning: 0.7", "yawning = true", "frowning is 0.8").
WORD_FIELDS: tuple[str, ...] = tuple(name for name in (*SENSOR_FIELDS, *EXTRA_FIELD_NAMES) if "_" not in name)
# One pattern each, built once: the validator runs on every streamed sentence.
_FIELD = re.compile(
    r"\b(" + "|".join(map(re.escape, sorted(FIELD_FORMS, key=len, reverse=True))) + r")\b"
    + (r"|\b(?:" + "|".join(map(re.escape, WORD_FIELDS)) + r")\s*(?:[:=]|(?:is\s+|of\s+|at\s+)?(?:-?\d|true\b|false\b|none\b))"
       if WORD_FIELDS else ""))
_THIRD = re.compile(r"\b(" + "|".join(THIRD_PERSON) + r")\b")


def clean(raw: str) -> str:
    """Trim what small models wrap around an answer: whitespace, quotes, a speaker label."""
    text = raw.strip()
    text = re.sub(r"^(marty|robot|assistant|response)\s*:\s*", "", text, flags=re.I)
    if len(text) >= 2 and text[0] in _QUOTES and text[-1] in _QUOTES:
        text = text[1:-1].strip()
    return text


def _values(text: str) -> list[Fraction]:
    """The numbers in ``text`` as the quiz would hear them from a child."""
    return numbers(_PRONOUN_ONE.sub(" ", IDIOMS.sub(" ", text.lower())))


@functools.lru_cache(maxsize=256)
def _question_values(question: str) -> Counter[Fraction]:
    return Counter(abs(v) for v in _values(fold(normalise(question))))


@functools.lru_cache(maxsize=256)
def _answer_values(answers: tuple[str, ...]) -> tuple[tuple[str, Fraction], ...]:
    """Each accepted answer with its value (the last number it states)."""
    return tuple((answer, abs(found[-1])) for answer in answers if (found := numbers(answer)))


def gives_answer(text: str, quiz: QuizContext) -> str | None:
    """The accepted answer that ``text`` states, in any spelling.

    A number the question holds counts as the question's only while the text
    restates the question, that is, also says the question's other numbers
    ("12 minus 0" for "What is 12 minus 0?"); "It is 12" states the answer."""
    answers = _answer_values(tuple(quiz.accepted_answers))
    if not answers:
        return None
    said = Counter(abs(v) for v in _values(text))
    asked = _question_values(quiz.question)
    if all(said[v] >= n for v, n in asked.items()):
        said.subtract(asked)
    for answer, value in answers:
        if said[value] > 0:
            return answer
    return None


def _sensor_numbers(observation: Observation) -> set[str]:
    """Sensor readings as a model might copy them: rounded to 0, 1 and 2 decimals."""
    values = (observation.gaze_on_robot, observation.head_yaw_deg, observation.head_pitch_deg,
              observation.no_movement_sec, observation.speech_energy)
    forms: set[str] = set()
    for value in values:
        for digits in (1, 2):
            forms.add(f"{abs(value):.{digits}f}")
        if abs(value) >= 10:  # small integers are too common in a maths quiz to refuse
            forms.add(str(round(abs(value))))
    return forms


def validate(raw: str, observation: Observation | None = None, quiz: QuizContext | None = None, *,
             min_words: int = MIN_WORDS, max_words: int = MAX_WORDS) -> Verdict:
    """Check one model output. The returned ``text`` is the cleaned output when ``ok``.

    ``min_words`` and ``max_words`` are a reply's; speech-out checks every say
    (a streamed reply's first sentence, "Well done!") with its own."""
    text = normalise(clean(raw))
    if not text:
        return Verdict("empty")
    if text.count("\n") > 1 or "\n\n" in text:
        return Verdict("paragraphs", "more than one paragraph")
    folded = fold(text)
    if phrase := unsafe_phrase(folded):
        return Verdict(*phrase)
    if markup := _MARKUP.search(text):
        return Verdict("markup", markup.group(0).strip())
    for char in text:
        if unicodedata.category(char) == "So" or 0x1F000 <= ord(char) <= 0x1FFFF:
            return Verdict("emoji", repr(char))
    words = count_words(text)
    if words < min_words:
        return Verdict("too_short", f"{words} words")
    if words > max_words:
        return Verdict("too_long", f"{words} words")
    for label in PROMPT_LABELS:
        if label in folded:
            return Verdict("prompt_echo", label)
    if third := _THIRD.search(folded):
        return Verdict("third_person", third.group(0))
    if field := _SNAKE.search(folded) or _FIELD.search(folded):
        return Verdict("field_name", field.group(0))
    if word := blocked_word(folded, text):
        return Verdict("blocked_word", word)
    if quiz is not None and (answer := gives_answer(folded, quiz)):
        return Verdict("gives_answer", answer)
    if observation is not None:
        question = quiz.question if quiz else ""
        copied = {n.lstrip("-") for n in _NUMBER.findall(folded)} & _sensor_numbers(observation)
        copied -= set(_NUMBER.findall(question))
        if copied:
            return Verdict("sensor_value", ", ".join(sorted(copied)))
    return Verdict("ok", text=text)
