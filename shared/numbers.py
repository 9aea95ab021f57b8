"""Numbers in text, as a child says them or a model writes them.

"fifty six", "56.", "fifty‑six", "٥٦", "two hundred and five", "five and a
half", "point five", "three quarters", "5½", "오십육": :func:`numbers` finds
every number a text states, in order, as exact fractions.

Shared by the quiz (``quiz/answers.py`` reads the child's answer with it) and
by the reply checks (``shared/validation.py``, ``shared/checker/``), which
must hear a number in a reply the way the quiz would hear it from the child.
"""

from __future__ import annotations

import re
import unicodedata
from fractions import Fraction

UNITS = {
    "zero": 0, "nought": 0, "none": 0, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6,
    "seven": 7, "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12, "thirteen": 13, "fourteen": 14,
    "fifteen": 15, "sixteen": 16, "seventeen": 17, "eighteen": 18, "nineteen": 19,
}
TENS = {"twenty": 20, "thirty": 30, "forty": 40, "fourty": 40, "fifty": 50, "sixty": 60, "seventy": 70, "eighty": 80, "ninety": 90}
SCALES = {"hundred": 100, "thousand": 1000, "million": 1000000, "dozen": 12}
#: Ordinals that also name a fraction's parts ("two fifths"); not "first" and "second".
ORDINALS = {
    "third": 3, "fourth": 4, "fifth": 5, "sixth": 6, "seventh": 7, "eighth": 8, "ninth": 9, "tenth": 10,
    "eleventh": 11, "twelfth": 12, "thirteenth": 13, "fourteenth": 14, "fifteenth": 15, "sixteenth": 16,
    "seventeenth": 17, "eighteenth": 18, "nineteenth": 19, "twentieth": 20, "thirtieth": 30, "fortieth": 40,
    "fiftieth": 50, "sixtieth": 60, "seventieth": 70, "eightieth": 80, "ninetieth": 90, "hundredth": 100,
    "thousandth": 1000,
}
FRACTIONS = {
    "half": Fraction(1, 2), "halves": Fraction(1, 2), "quarter": Fraction(1, 4), "quarters": Fraction(1, 4),
    **{word: Fraction(1, n) for word, n in ORDINALS.items()},
    **{word + "s": Fraction(1, n) for word, n in ORDINALS.items()},
}
#: Units as the last word of a spoken ordinal: "fifty-sixth" is 56.
ORDINAL_UNITS = {"first": 1, "second": 2, "third": 3, "fourth": 4, "fifth": 5, "sixth": 6, "seventh": 7, "eighth": 8, "ninth": 9}

#: Phrases with a number word in them that are not answers.
IDIOMS = re.compile(r"\b(one more time|one (sec|second|moment|minute)|hold on a (sec|second)|(give me|wait) a (sec|second|minute))\b")
#: A number in digits; longer than 15 digits is no number a child says (and would overflow a float), and a fraction
#: over nought ("1/0") is none (it has no value).
_NUMERIC = re.compile(r"^-?\d{1,15}(?:\.\d{1,15})?$|^-?\d{1,15}/0*[1-9]\d{0,14}$|^-?\.\d{1,15}$")


def _vulgar(match: re.Match[str]) -> str:
    """"5½" as "11/2": a vulgar fraction and the whole number before it."""
    value = int(match.group(1) or 0) + Fraction(unicodedata.numeric(match.group(2))).limit_denominator(100)
    return f" {value.numerator}/{value.denominator} "


_VULGAR = re.compile(r"(\d*)\s*([\u00bc-\u00be\u2150-\u215e])")
_DASHES = str.maketrans({c: " " for c in "-\u2010\u2011\u2012\u2013\u2014\u2015\u2212\ufe58\ufe63\uff0d"})


def _plain(text: str) -> str:
    """Compatibility forms, other scripts' digits, vulgar fractions and every dash made
    plain, so that "５６", "٥٦", "fifty‑six" and "5½" read as their ASCII spellings."""
    text = _VULGAR.sub(_vulgar, text)
    text = unicodedata.normalize("NFKC", text).replace("\u2044", "/")
    if not text.isascii():
        text = "".join(str(unicodedata.decimal(c)) if unicodedata.category(c) == "Nd" else c for c in text)
    return text.translate(_DASHES)


_UNIT_WORDS = "one|two|three|four|five|six|seven|eight|nine"
_GLUED_TENS = re.compile(
    rf"\b(twenty|thirty|forty|fourty|fifty|sixty|seventy|eighty|ninety)({_UNIT_WORDS}|first|second|third|fourth|fifth|sixth|seventh|eighth|ninth)\b"
)
_GLUED_SCALE = re.compile(rf"\b({_UNIT_WORDS}|a)(hundred|thousand)\b")


#: Sino-Korean and Chinese/Japanese numerals: digits, and the multipliers they combine with.
EAST_ASIAN_DIGITS = {
    "영": 0, "공": 0, "일": 1, "이": 2, "삼": 3, "사": 4, "오": 5, "육": 6, "륙": 6, "칠": 7, "팔": 8, "구": 9,
    "零": 0, "〇": 0, "一": 1, "二": 2, "两": 2, "兩": 2, "三": 3, "四": 4, "五": 5, "六": 6, "七": 7, "八": 8, "九": 9,
}
EAST_ASIAN_MULTIPLIERS = {"십": 10, "백": 100, "천": 1000, "十": 10, "百": 100, "千": 1000}
EAST_ASIAN_MYRIAD = {"만": 10000, "万": 10000, "萬": 10000}
_EAST_ASIAN = re.compile("[" + "".join((*EAST_ASIAN_DIGITS, *EAST_ASIAN_MULTIPLIERS, *EAST_ASIAN_MYRIAD)) + "]{2,}")


def _east_asian_value(numeral: str) -> int | None:
    """ "오십육" or "五十六" as 56; ``None`` unless it is one well-formed number
    (a digit is followed by a smaller multiplier than the one before, or ends it)."""
    total = section = 0
    digit: int | None = None
    last = 10 ** 9
    for char in numeral:
        if char in EAST_ASIAN_DIGITS:
            if digit is not None:
                return None  # two digits in a row: "사이", "오이" are words
            digit = EAST_ASIAN_DIGITS[char]
        elif char in EAST_ASIAN_MULTIPLIERS:
            multiplier = EAST_ASIAN_MULTIPLIERS[char]
            if multiplier >= last or digit == 0:
                return None
            section += (1 if digit is None else digit) * multiplier
            digit, last = None, multiplier
        else:
            if total or (section == 0 and digit is None and char != numeral[0]):
                return None
            total = (section + (digit or 0) or 1) * EAST_ASIAN_MYRIAD[char]
            section, digit, last = 0, None, 10 ** 9
    return total + section + (digit or 0)


def _east_asian(match: re.Match[str]) -> str:
    """The longest well-formed numeral at the start of a run of numeral characters, as
    digits; the rest (a particle, a copula) is left as it was: "오십육이에요" -> "56 이에요"."""
    run = match.group(0)
    for end in range(len(run), 1, -1):
        value = _east_asian_value(run[:end])
        if value is not None:
            return f" {value} {run[end:]}"
    return run


def _tokens(text: str) -> list[str]:
    text = _plain(text.lower())
    if not text.isascii():
        text = _EAST_ASIAN.sub(_east_asian, text)
    text = re.sub(r"(?<=\d),(?=\d{3}(?!\d))", "", text)  # "5,600" is one number
    text = re.sub(r"(?<=\d)(st|nd|rd|th)\b", "", text)  # "56th"
    text = re.sub(r"(?<=\d)(?=[^\W\d_])|(?<=[^\W\d_])(?=\d)", " ", text)  # "56이에요", "7x8"
    text = _GLUED_TENS.sub(r"\1 \2", _GLUED_SCALE.sub(r"\1 \2", text))  # "fiftysix", "twohundred"
    text = text.replace(",", " ")
    text = re.sub(r"(\d)\s*\.\s*(\d)", r"\1.\2", text)  # "5 . 5" from some recognisers
    text = re.sub(r"[^\w./' ]+", " ", text)
    text = re.sub(r"(?<!\d)\.|\.(?!\d)", " ", text)  # a full stop, not a decimal point
    return text.split()


def _is_number_word(token: str) -> bool:
    return token in UNITS or token in TENS or token in SCALES or bool(_NUMERIC.match(token))


def _starts_decimal(tokens: list[str], i: int) -> bool:
    """ "point five" with no whole part before it."""
    return tokens[i] == "point" and i + 1 < len(tokens) and tokens[i + 1] in _DECIMAL_DIGITS


_DECIMAL_DIGITS = {**{w: v for w, v in UNITS.items() if v < 10}, "oh": 0, "o": 0}


def _group_value(words: list[str]) -> Fraction | None:
    """The value of one spoken number: "two hundred and fifty six", "5", "three point five"."""
    if len(words) == 1 and _NUMERIC.match(words[0]):
        return Fraction(words[0])
    if "point" in words:
        at = words.index("point")
        head = _group_value(words[:at]) if at else Fraction(0)
        digits = [_DECIMAL_DIGITS.get(w, w) for w in words[at + 1:]]
        if head is None or not digits or not all(isinstance(d, int) and d < 10 for d in digits):
            return None
        return head + Fraction(int("".join(map(str, digits))), 10 ** len(digits))
    total, current = 0, 0
    last_kind = ""
    for word in words:
        if word == "and":
            continue
        if word in UNITS:
            if UNITS[word] == 0 and len(words) > 1:
                return None  # "zero one two": a zero is a number alone, never part of a longer one
            if last_kind in ("unit",) and current % 10 != 0:
                return None  # "five six": two numbers, not one
            if last_kind == "unit" and current >= 10 and current % 10 == 0 and current < 100:
                return None  # "ten five"
            current += UNITS[word]
            last_kind = "unit"
        elif word in TENS:
            if last_kind in ("unit", "tens") and current % 100 != 0:
                return None
            current += TENS[word]
            last_kind = "tens"
        elif word in SCALES:
            current = max(current, 1) * SCALES[word]
            if SCALES[word] >= 1000:
                total, current = total + current, 0
            last_kind = "scale"
        elif _NUMERIC.match(word):
            return None
        else:
            return None
    return Fraction(total + current)


def _continues(tokens: list[str], i: int, j: int) -> bool:
    """Whether ``tokens[j]`` goes on the number that starts at ``tokens[i]`` ("two hundred and five point oh")."""
    if j >= len(tokens) or (_NUMERIC.match(tokens[j]) and j > i):
        return False
    token = tokens[j]
    return (_is_number_word(token)
            or (token == "and" and j + 1 < len(tokens) and _is_number_word(tokens[j + 1]) and tokens[j - 1] in SCALES)
            or token == "point"
            or (token in ("oh", "o") and "point" in tokens[i:j]))


#: The most words one spoken number takes ("nine hundred and ninety nine thousand nine hundred and ninety nine" is
#: 12, a decimal a few more): a bound, so a long run is read in time linear in its length (it was cubic).
_LONGEST_NUMBER = 20


def _split_run_spans(words: list[str]) -> list[tuple[Fraction, int, int]]:
    """A run of number words that is not one number, read as the numbers in it: each the longest from where the last ended.

    Each number with where it starts and ends in ``words``.
    """
    out: list[tuple[Fraction, int, int]] = []
    start = 0
    while start < len(words):
        for end in range(min(len(words), start + _LONGEST_NUMBER), start, -1):
            value = _group_value(words[start:end])
            if value is not None:
                out.append((value, start, end))
                start = end
                break
        else:
            start += 1
    return out


def _split_run(words: list[str]) -> list[Fraction]:
    """The numbers in a run that is not one number (:func:`_split_run_spans`)."""
    return [value for value, _, _ in _split_run_spans(words)]


def _numbers(tokens: list[str]) -> list[Fraction]:
    """Every number mentioned, in order, with fractions such as "and a half" attached."""
    found: list[Fraction] = []
    i = 0
    while i < len(tokens):
        token = tokens[i]
        # "a half", "one quarter", "three quarters" (a count then a fraction word)
        if token in FRACTIONS and (i == 0 or tokens[i - 1] not in UNITS):
            if i > 0 and tokens[i - 1] in ("a", "an", "one"):
                found.append(FRACTIONS[token])
            i += 1
            continue
        if not _is_number_word(token) and not _starts_decimal(tokens, i):
            i += 1
            continue
        j = i
        while _continues(tokens, i, j):
            j += 1
        words = tokens[i:j]
        value = _group_value(words)
        if value is None:
            # Not one number: the longest number from the start, then again from where it ends, so a
            # child saying a number again ("thirty thirty three", "twenty one twenty two") or two
            # ("five six") is read as each number said, the last one whole.
            parts = _split_run(words)
            found += parts[:-1]
            value = parts[-1] if parts else None
        if value is None:
            i = j
            continue
        # "fifty-sixth", "twenty-first": an ordinal after a tens word
        if j < len(tokens) and tokens[j] in ORDINAL_UNITS and tokens[j - 1] in TENS:
            value += ORDINAL_UNITS[tokens[j]]
            j += 1
        # "5 1/2", a whole number and a fraction in digits
        elif j < len(tokens) and value.denominator == 1 and re.fullmatch(r"\d+/0*[1-9]\d*", tokens[j]) and 0 < Fraction(tokens[j]) < 1:
            value += Fraction(tokens[j])
            j += 1
        # "three quarters", "two thirds"
        elif j < len(tokens) and tokens[j] in FRACTIONS and value.denominator == 1 and value < 20:
            value = value * FRACTIONS[tokens[j]]
            j += 1
        # "five and a half", "two and three quarters"
        elif j + 2 < len(tokens) + 1 and j < len(tokens) and tokens[j] == "and":
            rest = tokens[j + 1:j + 3]
            if len(rest) == 2 and rest[0] in ("a", "an", "one") and rest[1] in FRACTIONS:
                value += FRACTIONS[rest[1]]
                j += 3
            elif len(rest) == 2 and rest[0] in UNITS and rest[1] in FRACTIONS:
                value += UNITS[rest[0]] * FRACTIONS[rest[1]]
                j += 3
        if i > 0 and tokens[i - 1] in ("minus", "negative") and (i < 2 or not _is_number_word(tokens[i - 2])):
            value = -value
        found.append(value)
        i = j
    return found


def numbers(text: str) -> list[Fraction]:
    """Every number the text states, in order: "56", "fifty‑six", "٥٦", "56.0",
    "two hundred and five", "five and a half", "point five", "three quarters", "5½"."""
    return _numbers(_tokens(text))


def parse_number(text: str) -> float | None:
    """The number a piece of text states (the last one, if several), or ``None``."""
    values = numbers(text)
    return float(values[-1]) if values else None
