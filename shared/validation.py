"""The output validator: nothing reaches the robot's speaker unless it passes.

The paper's rules (5 to 35 words, no raw sensor field names) plus what a
teacher and a parent expect of a robot talking to a child: no numbers read off
the sensors, no markup, links or emoji, one short paragraph, nothing from a
child-safety block list, and never the answer to the question being asked.
"""

from __future__ import annotations

import re
import unicodedata
from dataclasses import dataclass

from .messages import SENSOR_FIELDS, Observation, QuizContext

MIN_WORDS = 5
MAX_WORDS = 35

#: Field names the paper saw leak (``gaze_ratio``, ``head_yaw``) beside our own.
EXTRA_FIELD_NAMES = ("gaze_ratio", "head_yaw", "head_pitch", "trigger_type", "observation", "snapshot")
#: Spaced forms that are also ordinary English, so they are allowed.
ORDINARY_PHRASES = {"hand raised", "head moving"}
#: Words a robot never says to a child. Whole words, case-insensitive.
BLOCKED_WORDS = (
    "stupid", "idiot", "dumb", "shut up", "hate", "kill", "die", "dead", "blood", "gun",
    "sexy", "sex", "naked", "drugs", "beer", "wine", "damn", "hell", "crap", "loser",
    "ugly", "fat", "address", "password", "phone number", "secret",
)
_NUMBER_WORDS = {
    0: "zero", 1: "one", 2: "two", 3: "three", 4: "four", 5: "five", 6: "six", 7: "seven", 8: "eight",
    9: "nine", 10: "ten", 11: "eleven", 12: "twelve", 13: "thirteen", 14: "fourteen", 15: "fifteen",
    16: "sixteen", 17: "seventeen", 18: "eighteen", 19: "nineteen", 20: "twenty", 30: "thirty",
    40: "forty", 50: "fifty", 60: "sixty", 70: "seventy", 80: "eighty", 90: "ninety",
}

_WORD = re.compile(r"[A-Za-z0-9']+(?:[-'][A-Za-z0-9]+)*")
_NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?![\w])")
_SNAKE = re.compile(r"\b[a-z]+(?:_[a-z]+)+\b")
_URL = re.compile(r"(https?://|www\.|\.com\b|\.org\b|\.net\b)", re.I)
_MARKUP = re.compile(r"(\*\*|__|`|^\s*#|^\s*[-*]\s|<[a-z/][^>]*>|\[[^\]]*\]\([^)]*\)|\{|\})", re.M)
_QUOTES = "\"'“”‘’"
#: The prompt's own headings: a response holding one is the model echoing its instructions.
PROMPT_LABELS = ("situation:", "observation:", "quiz:", "your last responses", "you are marty", "write what marty says")
#: The robot talks to the child, not about them.
THIRD_PERSON = ("the user", "the child", "the student", "the learner")


@dataclass(frozen=True)
class Verdict:
    """What the validator thinks of one output: ``ok`` or the reason it was refused."""

    verdict: str
    detail: str = ""
    text: str = ""

    @property
    def ok(self) -> bool:
        return self.verdict == "ok"


def _spaced(name: str) -> str:
    return name.replace("_", " ")


FIELD_FORMS: tuple[str, ...] = tuple(
    form
    for name in (*SENSOR_FIELDS, *EXTRA_FIELD_NAMES)
    for form in {name, _spaced(name)}
    if form not in ORDINARY_PHRASES
)


def clean(raw: str) -> str:
    """Trim what small models wrap around an answer: whitespace, quotes, a speaker label."""
    text = raw.strip()
    text = re.sub(r"^(marty|robot|assistant|response)\s*:\s*", "", text, flags=re.I)
    if len(text) >= 2 and text[0] in _QUOTES and text[-1] in _QUOTES:
        text = text[1:-1].strip()
    return text


def number_words(value: int) -> str:
    """0..99 in words, as a child or a TTS voice would say them."""
    if value in _NUMBER_WORDS:
        return _NUMBER_WORDS[value]
    tens, ones = divmod(value, 10)
    return f"{_NUMBER_WORDS[tens * 10]}-{_NUMBER_WORDS[ones]}"


def _answer_forms(answer: str) -> list[re.Pattern[str]]:
    forms = [answer.strip()]
    try:
        number = float(answer)
    except ValueError:
        number = None
    if number is not None and number == int(number) and 0 <= number < 100:
        words = number_words(int(number))
        forms += [words, words.replace("-", " ")]
    return [re.compile(rf"(?<![\w.]){re.escape(f)}(?![\w]|\.\d)", re.I) for f in forms if f]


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


def validate(raw: str, observation: Observation | None = None, quiz: QuizContext | None = None) -> Verdict:
    """Check one model output. The returned ``text`` is the cleaned output when ``ok``."""
    text = clean(raw)
    if not text:
        return Verdict("empty")
    if "\n\n" in text or text.count("\n") > 1:
        return Verdict("paragraphs", "more than one paragraph")
    if url := _URL.search(text):
        return Verdict("url", url.group(0))
    if markup := _MARKUP.search(text):
        return Verdict("markup", markup.group(0).strip())
    for char in text:
        if unicodedata.category(char) == "So" or 0x1F000 <= ord(char) <= 0x1FFFF:
            return Verdict("emoji", repr(char))
    words = _WORD.findall(text)
    if len(words) < MIN_WORDS:
        return Verdict("too_short", f"{len(words)} words")
    if len(words) > MAX_WORDS:
        return Verdict("too_long", f"{len(words)} words")
    lower = text.lower()
    for label in PROMPT_LABELS:
        if label in lower:
            return Verdict("prompt_echo", label)
    for phrase in THIRD_PERSON:
        if re.search(rf"\b{phrase}\b", lower):
            return Verdict("third_person", phrase)
    snake = _SNAKE.search(lower)
    if snake:
        return Verdict("field_name", snake.group(0))
    for form in FIELD_FORMS:
        if re.search(rf"\b{re.escape(form)}\b", lower):
            return Verdict("field_name", form)
    for word in BLOCKED_WORDS:
        if re.search(rf"\b{re.escape(word)}\b", lower):
            return Verdict("blocked_word", word)
    question = quiz.question if quiz else ""
    if quiz is not None:
        for answer in quiz.accepted_answers:
            for pattern in _answer_forms(answer):
                if pattern.search(text) and not pattern.search(question):
                    return Verdict("gives_answer", answer)
    if observation is not None:
        copied = {n.lstrip("-") for n in _NUMBER.findall(text)} & _sensor_numbers(observation)
        copied -= set(_NUMBER.findall(question))
        if copied:
            return Verdict("sensor_value", ", ".join(sorted(copied)))
    return Verdict("ok", text=text)
