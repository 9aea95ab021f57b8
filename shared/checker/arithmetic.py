"""The answer by arithmetic: the numbers and simple sums in a reply, read and worked out.

A reply can give the answer without saying it: "two more than ten", "6 plus
6", "a dozen", "five tens and four ones", "the number after eleven", "count
with me: ten, eleven, twelve", "the number of months in a year", or narrow
it to one or two numbers: "between eleven and thirteen", "just under nine".
:func:`read` finds what a reply states (every number, every sum it spells
out, every quantity a child knows by heart) and every bound it puts on a
number; :func:`gives_answer` says whether any of it is an accepted answer.

The question's own numbers are the question's: a reply that restates the
question ("Start at 7 and count on 5 more" for "What is 7 plus 5?") works with
them and states nothing, while the same sum spelled with other numbers ("It's
six plus six") or its result ("7 plus 5 makes 12") gives the answer.

Numbers are read by the quiz's own parser (``shared/numbers.py``), so every
spelling the quiz would accept from the child is heard here too.
"""

from __future__ import annotations

import functools
import re
from collections import Counter
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from fractions import Fraction

from ..normalise import fold, normalise
from ..numbers import (
    _NUMERIC,
    FRACTIONS,
    IDIOMS,
    SCALES,
    _group_value,
    _is_number_word,
    _split_run_spans,
    _starts_decimal,
    _tokens,
    numbers,
)

#: How many whole numbers a pair of bounds may leave before it narrows the answer too far.
NARROW = 3

#: Quantities a child knows by heart, as the digits they stand for.
_KNOWN: tuple[tuple[str, int], ...] = (
    (r"(?:a )?baker'?s dozen", 13), (r"half a dozen", 6), (r"a (?:couple|pair)(?: of)?", 2), (r"a score(?: of)?", 20),
    (r"a century", 100), (r"a gross", 144), (r"a fortnight", 14), (r"(?:a )?half[- ]century", 50), (r"a decade", 10),
)
#: (what is counted, what holds it, how many): "the months in a year", "a spider's legs".
_THINGS: tuple[tuple[str, str, int], ...] = (
    ("months", "year", 12), ("days", "week", 7), ("days", "fortnight", 14), ("weeks", "year", 52), ("days", "year", 365),
    ("hours", "day", 24), ("hours", "clock(?: face)?", 12), ("numbers", "clock(?: face)?", 12), ("minutes", "hour", 60),
    ("seconds", "minute", 60), ("legs", "spider", 8), ("legs", "insect", 6), ("legs", "(?:ant|beetle|bee|ladybird)", 6),
    ("legs", "(?:dog|cat|horse|cow|table|chair)", 4), ("legs", "(?:bird|person|chicken|duck)", 2), ("arms", "octopus", 8),
    ("legs", "octopus", 8), ("sides", "triangle", 3), ("corners", "triangle", 3), ("sides", "(?:square|rectangle)", 4),
    ("corners", "(?:square|rectangle)", 4), ("sides", "pentagon", 5), ("sides", "hexagon", 6), ("sides", "octagon", 8),
    ("fingers", "(?:one |a )?hand", 5), ("toes", "(?:one |a )?foot", 5), ("wheels", "(?:bike|bicycle)", 2),
    ("wheels", "tricycle", 3), ("wheels", "car", 4), ("players", "football team", 11), ("colours", "rainbow", 7),
    ("eggs", "(?:dozen|box of a dozen)", 12), ("pence", "pound", 100), ("cents", "dollar", 100),
    ("centimetres", "metre", 100), ("days", "(?:september|april|june|november)", 30), ("seasons", "year", 4),
    ("inches", "foot", 12), ("days", "two weeks", 14), ("months", "half a year", 6), ("minutes", "half an hour", 30),
    ("minutes", "quarter of an hour", 15), ("sides", "(?:cube|dice|die)", 6), ("faces", "(?:cube|dice|die)", 6),
    # more that a child knows by heart (issue 26: the answer in disguise)
    ("pins", "(?:ten[- ]pin )?bowling(?: alley)?", 10), ("lives", "cat", 9), ("players", "cricket team", 11),
    ("players", "netball team", 7), ("players", "basketball team", 5), ("players", "baseball team", 9),
    ("legs", "(?:crab|lobster)", 10), ("arms", "starfish", 5), ("sides", "heptagon", 7), ("sides", "nonagon", 9),
    ("sides", "decagon", 10), ("sides", "dodecagon", 12), ("years", "decade", 10), ("years", "century", 100),
    ("days", "leap year", 366), ("days", "(?:january|march|may|july|august|october|december)", 31),
    ("planets", "solar system", 8), ("letters", "alphabet", 26), ("continents", "world", 7), ("dwarfs", "snow white", 7),
    ("sides", "coin", 2), ("legs", "(?:tripod|stool)", 3), ("strings", "guitar", 6), ("wheels", "unicycle", 1),
)
#: "in a year", "in one whole day", "on a normal clock face": what holds the things counted.
_HOLDERS = r"(?:in|on|of|does|has|have|at|round) (?:a|an|the|one|each)?\s*(?:(?:whole|full|single|normal|ordinary|usual) )?"


def _known_patterns() -> list[tuple[re.Pattern[str], int]]:
    out = [(re.compile(rf"\b{p}\b"), v) for p, v in _KNOWN]
    for counted, holder, value in _THINGS:
        out.append((re.compile(rf"\b{counted}\b(?: (?:are|is|there|there are|you get|you find))*\s*{_HOLDERS}{holder}\b"), value))
        out.append((re.compile(rf"\b(?:a|an|the|one)\s*{holder}'?s {counted}\b"), value))
        out.append((re.compile(rf"\b{holder} has (?:got )?(?:this many |that many |as many )?{counted}\b"), value))
        # "how many lives a cat has"
        out.append((re.compile(rf"\b{counted} (?:a|an|the|one|each) {holder} (?:has|have|gets|'s got)\b"), value))
    out.insert(0, (re.compile(r"\b(?:all )?(?:your |my |our )?fingers and (?:all )?(?:your |my |our )?toes\b"), 20))
    out += [(re.compile(r"\b(?:fingers|toes) (?:on|of) (?:two|both) (?:hands|feet)\b|\ball (?:your|my) (?:fingers|toes)\b"), 10),
            (re.compile(r"\bdays of the week\b"), 7), (re.compile(r"\bmonths of the year\b"), 12),
            # "how many fingers you have": the child's own hands
            (re.compile(r"\b(?:fingers|toes) (?:you|i|we) (?:have|'?ve got|got)\b|\b(?:your|my) (?:fingers|toes) and thumbs\b"), 10),
            (re.compile(r"\bcolours of the rainbow\b"), 7)]
    return out


_KNOWN_PATTERNS = _known_patterns()
#: Any of them: most replies hold none, and one search tells so (the patterns are many).
_ANY_KNOWN = re.compile("|".join(f"(?:{pattern.pattern})" for pattern, _ in _KNOWN_PATTERNS))
#: "one" that is not a number: "this one", "no one", "one of them", "one more go" (but "one more than").
_PRONOUN_ONE = re.compile(
    r"\b(this|that|the next|next|each|every|which|any|another|no|the right|the last|a|the other|some) one\b"
    r"(?! (?:and|then|with|by|next to|beside) (?:a |an )?(?:zero|one|two|three|four|five|six|seven|eight|nine|\d)\b)"
    r"|\bone (more (?!than)\w*|of|by one|at a time|another|day|thing|question)\b|\bone's\b"
)
#: Number words in the plural: "three fours", "five tens and four ones".
PLURALS = {"ones": 1, "twos": 2, "threes": 3, "fours": 4, "fives": 5, "sixes": 6, "sevens": 7, "eights": 8, "nines": 9,
           "tens": 10, "elevens": 11, "twelves": 12, "twenties": 20, "fifties": 50, "hundreds": 100, "thousands": 1000}


@dataclass
class Num:
    """A number in the reply: as written, or worked out from others."""

    value: Fraction
    #: Only the question's own numbers went into it (a literal one of them, or a sum of them).
    question_only: bool
    derived: bool = False
    plural: bool = False
    #: The words it was read from, for the reason a reply is refused.
    said: str = ""


@dataclass
class Reading:
    """What a reply states, as numbers."""

    #: Numbers written out (not worked out), each with its words.
    literals: list[Num] = field(default_factory=list)
    #: Results of sums the reply spells out.
    results: list[Num] = field(default_factory=list)
    #: Lower and upper bounds it puts on a number ("more than ten", "between 11 and 13").
    lower: list[Num] = field(default_factory=list)
    upper: list[Num] = field(default_factory=list)
    #: Numbers it says the answer is near ("nearly nine", "just under fifty five").
    near: list[Num] = field(default_factory=list)
    #: Numbers written out that went into a sum it spells out ("nine times four", "four nines"): each is said too.
    operands: list[Num] = field(default_factory=list)
    #: Whether it works a sum at all (an operation on two numbers, or "="): the words that do.
    works_sum: str = ""
    #: Whether it says every number of the question (it restates the question, so those numbers are the question's).
    restates: bool = False
    #: Whether every sum it works comes out at a number of the question, or at a ten from one of them ("nine is one
    #: less than ten", "seven and three make ten"): a step to ten, a strategy that says no number the child lacks.
    steps_to_ten: bool = False

    @property
    def names_sum_only(self) -> bool:
        """Whether it names a sum without working it: no "=", and no number said beside the sums it
        spells out ("Do you know five times six? Start there."), so it points at a fact the child
        knows rather than saying what anything comes to. The word "one" is no number said there: it
        is "a hard one", "this one" far more often than a sum's result."""
        return (bool(self.works_sum) and self.works_sum != "an equals sign"
                and all(n.said.lower() == "one" for n in self.literals))


_Rule = tuple[re.Pattern[str], Callable[..., Fraction | None], bool]
#: Things counted one after another, so "the one after eleven" is twelve whatever is counted.
_STEPS = "number|one|level|page|step|floor|house|stop|card|square|day|year|birthday|station|rung|box|seat"


def _side_by_side(a: Fraction, b: Fraction) -> Fraction | None:
    """Two digits written next to each other: the number they make."""
    if a.denominator != 1 or b.denominator != 1 or not (0 <= a and 0 <= b <= 9):
        return None
    return a * 10 + b


def _rules() -> list[_Rule]:
    """Rewrites over the reply with each number as ``#i``: (pattern, value of the groups, is an operation)."""
    n = r"(#\d+)"
    start = r"(?:start|starting|begin|beginning|starts) (?:at|from|with|on)"
    add: Callable[..., Fraction | None] = lambda a, b: a + b  # noqa: E731
    sub: Callable[..., Fraction | None] = lambda a, b: a - b  # noqa: E731
    table: list[tuple[str, Callable[..., Fraction | None], bool]] = [
        (rf"(?:the )?(?:{_STEPS}) (?:straight |right |just )?(?:after|following) {n}", lambda a: a + 1, True),
        (rf"(?:comes?|coming) (?:straight |right |just )?after {n}", lambda a: a + 1, True),
        (rf"next (?:number |one )?after {n}", lambda a: a + 1, True),
        (rf"{n} (?:and )?then (?:the |comes the )?next (?:number|one)", lambda a: a + 1, True),
        (rf"(?:the )?(?:{_STEPS}) (?:straight |right |just )?before {n}", lambda a: a - 1, True),
        (rf"(?:comes?|coming) (?:straight |right |just )?before {n}", lambda a: a - 1, True),
        (rf"{n} (?:more|bigger|greater|larger|higher) than {n}", lambda a, b: b + a, True),
        (rf"{n} (?:less|fewer|smaller|lower) than {n}", lambda a, b: b - a, True),
        (rf"half (?:of )?(?:a |an |the )?{n}", lambda a: a / 2, True),
        (rf"(?:a )?quarter of (?:a |an |the )?{n}", lambda a: a / 4, True),
        (rf"(?:double|twice) (?:of )?{n}", lambda a: a * 2, True),
        (rf"{n} (?:doubled|twice)", lambda a: a * 2, True),
        (rf"{n} halved", lambda a: a / 2, True),
        (rf"{n} squared", lambda a: a * a, True),
        (rf"{n} (?:times|x|multiplied by|lots of|groups of|sets of|rows of|bags of) {n}", lambda a, b: a * b, True),
        (rf"{n} (?:divided by|shared (?:between|among|by|into|out between)|split (?:between|into)) {n}",
         lambda a, b: a / b if b else None, True),
        (rf"{start} {n}(?: \S+){{0,6}}? count(?:ing)? (?:on|up|forward|forwards) {n}", add, True),
        (rf"{start} {n}(?: \S+){{0,6}}? count(?:ing)? (?:back|backwards|down) {n}", sub, True),
        (rf"count(?:ing)? (?:on|up|forward|forwards) {n} (?:more )?(?:steps )?(?:from|after) {n}", lambda b, a: a + b, True),
        (rf"count(?:ing)? (?:back|backwards|down) {n} (?:steps )?from {n}", lambda b, a: a - b, True),
        (rf"{n} (?:plus|add|added to|and another|with another|and add) {n}", add, True),
        (rf"{n} and {n} more", add, True),
        (rf"add {n} (?:to|and) {n}", add, True),
        (rf"{n} (?:minus|take away|takeaway|subtract|take|less) {n}", sub, True),
        (rf"(?:take|subtract) (?:away )?{n} (?:away )?from {n}", lambda b, a: a - b, True),
        (rf"{n} (?:taken away|taken|subtracted) from {n}", lambda b, a: a - b, True),
        # digits said one by one and put side by side: "a 1 and a 2 next to each other" is 12 (no sum worked)
        (rf"{n} (?:and |then |with |by )?(?:a |an )?{n} (?:\S+ ){{0,2}}?(?:next to each other|side by side|beside each other"
         r"|one after the other|written together|stuck together)", _side_by_side, False),
    ]
    return [(re.compile(rf"(?<![#\w]){p}(?![\w])"), f, op) for p, f, op in table]


_RULES = _rules()
_BETWEEN = re.compile(r"between (#\d+) and (#\d+)")
_ABOVE = re.compile(r"(?:(?:more|bigger|greater|larger|higher) than|over|above|at least) (#\d+)")
_BELOW = re.compile(r"(?:(?:less|smaller|fewer|lower) than|under|below|at most) (#\d+)")
_NEAR = re.compile(
    r"(?:just|a bit|a little|slightly|only just) "
    r"(?:over|above|under|below|more than|less than|bigger than|smaller than|after|before) (#\d+)"
    r"|(?:nearly|almost|about|around|roughly|close to|near|very near) (#\d+)"
)
_ONE_TEN = re.compile(r"\b(one|a) ten\b(?= and)")
_SUM_SIGN = re.compile(r"=|\bequals?\b")


def _substitute_known(text: str) -> str:
    if not _ANY_KNOWN.search(text):
        return text
    for pattern, value in _KNOWN_PATTERNS:
        text = pattern.sub(lambda m, v=value: f" {v} ", text)
    return text


def _items(tokens: list[str], question: Counter[Fraction]) -> list[Num | str]:
    """The reply as words and numbers: each run of number words one number, as the quiz reads it."""
    out: list[Num | str] = []
    i = 0
    while i < len(tokens):
        token = tokens[i]
        if _is_number_word(token) or _starts_decimal(tokens, i):
            j = i
            while j < len(tokens) and (_is_number_word(tokens[j]) or tokens[j] == "point"
                                       or (tokens[j] == "and" and j + 1 < len(tokens) and _is_number_word(tokens[j + 1])
                                           and tokens[j - 1] in SCALES)):
                if _NUMERIC.match(tokens[j]) and j > i:
                    break
                j += 1
            words = tokens[i:j]
            value = _group_value(words)
            if value is None:  # the numbers in it, each the longest, as the quiz splits it ("twenty one twenty two")
                for part, start, end in _split_run_spans(words):
                    out.append(Num(part, abs(part) in question, said=" ".join(words[start:end])))
            else:
                fraction = j < len(tokens) and tokens[j] in FRACTIONS and tokens[j] != "second"
                if fraction and value.denominator == 1 and 0 < value < 20:
                    value *= FRACTIONS[tokens[j]]
                    words = tokens[i:j + 1]
                    j += 1
                out.append(Num(value, abs(value) in question, said=" ".join(words)))
            i = j
            continue
        if token in PLURALS:
            value = Fraction(PLURALS[token])
            out.append(Num(value, False, plural=True, said=token))
        else:
            out.append(token)
        i += 1
    return _mixed(out, question)


#: What may stand before a fraction word as its count of one ("and a half", "and one quarter").
_ONE = ("a", "an", "one")


def _mixed(items: list[Num | str], question: Counter[Fraction]) -> list[Num | str]:
    """A whole number and a fraction joined by "and" as one number: "six and three quarters" is 6.75 and
    "two and a half" 2.5, as the quiz's own parser reads them (``shared.numbers``), so an answer said as a
    mixed number is read as that answer."""
    out: list[Num | str] = []
    k = 0
    while k < len(items):
        a = items[k]
        if isinstance(a, Num) and a.value.denominator == 1 and not a.plural and k + 2 < len(items) and items[k + 1] == "and":
            b, c = items[k + 2], items[k + 3] if k + 3 < len(items) else None
            part, used = None, 0
            if isinstance(b, str) and b in _ONE and isinstance(c, str) and c in FRACTIONS and c != "second":
                part, used, said = FRACTIONS[c], 4, f"{b} {c}"
            elif isinstance(b, Num) and 0 < b.value < 1 and b.said.split()[-1] in FRACTIONS:
                part, used, said = b.value, 3, b.said
            if part is not None:
                value = a.value + part
                out.append(Num(value, abs(value) in question, said=f"{a.said} and {said}"))
                k += used
                continue
        out.append(a)
        k += 1
    return out


def _signature(items: list[Num | str]) -> str:
    return " ".join(f"#{k}" if isinstance(item, Num) else item for k, item in enumerate(items))


def _span(signature: str, match: re.Match[str]) -> tuple[int, int]:
    """The item indices a match covers."""
    start = signature.count(" ", 0, match.start())
    return start, start + match.group(0).count(" ") + 1


#: A word spelt letter by letter ("t, w, e, l, v, e", "t-w-e-l-v-e"): three or more single letters apart.
_SPELT = re.compile(r"(?<![\w'])[a-z](?:(?:\s*[,.\-]\s*|\s+)[a-z](?![\w'])){2,}")


def _plain(text: str) -> list[str]:
    lowered = fold(normalise(text)).lower()
    # a number spelt out letter by letter is the number: the letters are joined into the word they spell
    lowered = _SPELT.sub(lambda m: re.sub(r"[^a-z]", "", m.group(0)), lowered)
    lowered = _substitute_known(lowered)
    lowered = IDIOMS.sub(" ", lowered)
    lowered = _PRONOUN_ONE.sub(" ", lowered)
    lowered = _ONE_TEN.sub(r"\1 tens", lowered)  # "one ten and three ones" is place value
    return _tokens(lowered)


@functools.lru_cache(maxsize=512)
def question_numbers(question: str) -> Counter[Fraction]:
    """The numbers a question holds, as a multiset of absolute values."""
    return Counter(abs(v) for v in numbers(fold(normalise(question))))


@functools.lru_cache(maxsize=64)
def read(text: str, question: str = "") -> Reading:
    """Every number, sum, bound and near miss that ``text`` states.

    Kept for the last few replies: the checker asks twice of each (the answer, a sum
    worked), so the result is shared and must not be changed by a caller."""
    asked = question_numbers(question) if question else Counter()
    items = _items(_plain(text), asked)
    reading = Reading()
    said = Counter(abs(i.value) for i in items if isinstance(i, Num))
    reading.restates = bool(asked) and all(said[v] >= c for v, c in asked.items())
    if _SUM_SIGN.search(" ".join(i for i in items if isinstance(i, str))):
        reading.works_sum = "an equals sign"
    worked: list[tuple[str, bool]] = []  # each operation spelled out, and whether only the question's numbers went in
    landed: list[tuple[Fraction, bool]] = []  # what each of them comes to, and whether a number of the question went in
    # Plural products ("two sevens", "five tens") first, then the sums, repeatedly, so chains work out.
    for _ in range(24):
        changed = False
        for k in range(len(items) - 1):
            a, b = items[k], items[k + 1]
            if isinstance(a, Num) and isinstance(b, Num) and b.plural and not a.plural:
                reading.operands += [o for o in (a, b) if not o.derived]
                items[k:k + 2] = [Num(a.value * b.value, False, derived=True, plural=True, said=f"{a.said} {b.said}")]
                changed = True
                break
        if changed:
            continue
        # "five tens and four ones": place value, two plural products joined by "and"
        for k in range(len(items) - 2):
            a, mid, b = items[k], items[k + 1], items[k + 2]
            if isinstance(a, Num) and isinstance(b, Num) and a.plural and b.plural and a.derived and b.derived and mid == "and":
                items[k:k + 3] = [Num(a.value + b.value, False, derived=True, said=f"{a.said} and {b.said}")]
                worked.append((items[k].said, False))
                landed.append((items[k].value, False))
                changed = True
                break
        if changed:
            continue
        signature = _signature(items)
        for pattern, work, operation in _RULES:
            match = pattern.search(signature)
            if not match:
                continue
            operands = [items[int(g[1:])] for g in match.groups() if g]
            assert all(isinstance(o, Num) for o in operands)
            nums = [o for o in operands if isinstance(o, Num)]
            value = work(*(o.value for o in nums))
            if value is None:
                continue
            reading.operands += [o for o in nums if not o.derived]
            start, end = _span(signature, match)
            said = " ".join(i.said if isinstance(i, Num) else i for i in items[start:end])
            result = Num(value, all(o.question_only for o in nums), derived=True, said=said)
            items[start:end] = [result]
            if operation:
                worked.append((said, result.question_only))
                landed.append((value, any(o.question_only for o in nums)))
            changed = True
            break
        if not changed:
            break
    # Repeating the question ("What is 7 plus 5?" again) spells its sum without working it.
    reading.works_sum = reading.works_sum or next((said for said, own in worked if not (own and reading.restates)), "")
    reading.steps_to_ten = bool(asked) and bool(landed) and reading.works_sum != "an equals sign" and all(
        abs(v) in asked or (touches and v.denominator == 1 and 0 < v <= 100 and v % 10 == 0) for v, touches in landed)
    signature = _signature(items)

    def num(group: str) -> Num:
        item = items[int(group[1:])]
        assert isinstance(item, Num)
        return item

    for match in _BETWEEN.finditer(signature):
        low, high = sorted((num(match.group(1)), num(match.group(2))), key=lambda x: x.value)
        reading.lower.append(low)
        reading.upper.append(high)
    reading.lower += [num(m.group(1)) for m in _ABOVE.finditer(signature)]
    reading.upper += [num(m.group(1)) for m in _BELOW.finditer(signature)]
    reading.near += [num(m.group(1) or m.group(2)) for m in _NEAR.finditer(signature)]
    for item in items:
        if isinstance(item, Num) and (item.derived or not item.plural):  # "count in sixes" states no six
            (reading.results if item.derived else reading.literals).append(item)
    return reading


def _worked(reading: Reading, operand: Num) -> str:
    """The sum an operand went into, as the reply says it (the operand alone if none is found)."""
    return next((r.said for r in reading.results if operand.said in r.said), operand.said)


@functools.lru_cache(maxsize=512)
def answer_values(answers: tuple[str, ...]) -> tuple[tuple[str, Fraction], ...]:
    """Each accepted answer with its value (the last number it states)."""
    return tuple((answer, abs(found[-1])) for answer in answers if (found := numbers(answer)))


_DIGIT_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine")
_D = r"(zero|nought|one|two|three|four|five|six|seven|eight|nine|\d)"
_A = r"(?:a |an |the )?"
#: A number told by its digits, not its value (issue 26: "it starts with a one and ends with a two", "a six written
#: twice"): the digits make the number, so the answer is said as surely as by its name.
#: A digit said as a digit stands alone ("starts with a one and ends with a two."); before a word it counts things ("start
#: with one big stretch and finish with two jumps", "a one-foot hop").
_ALONE = r"(?=\s*(?:[,.!?;:]|$|and\b|then\b|but\b|or\b|so\b))"
_DIGITS_TOLD = (
    re.compile(rf"\b(?:starts?|begins?|starting|beginning) with {_A}{_D}{_ALONE}[^.!?]{{0,30}}?\b(?:ends?|ending|finish(?:es|ing)?)"
               rf" (?:with|in|on) {_A}{_D}{_ALONE}"),
    re.compile(rf"\b(?:first|tens|front) (?:digit|number) (?:is|'s) (?:a |an )?{_D}\b[^.!?]{{0,30}}?\b(?:second|last|other|ones"
               rf"|units|back) (?:digit |number )?(?:is|'s) (?:a |an )?{_D}\b"),
    re.compile(rf"\b{_D} in the tens(?: place| column)?,? and {_A}{_D} in the (?:ones|units)\b"),
    re.compile(rf"\b(?:a |an )?{_D}(?: and)? then {_A}{_D}\b(?= (?:next to|beside|after) it| side by side| written)"),
)
#: One digit twice over: "write a six twice", "two sixes side by side" (66, or read as a sum, 12).
_DIGIT_TWICE = re.compile(rf"\b(?:write|put|draw|say|type|it'?s|it is) {_A}{_D},? (?:written |said |put )?(?:twice|two times)\b"
                          rf"|\btwo {_D}(?:e?s) (?:side by side|next to each other|in a row|together)\b")


def _digit(word: str) -> int:
    return int(word) if word.isdigit() else 0 if word == "nought" else _DIGIT_WORDS.index(word)


def digits_told(text: str, lowered: str = "") -> list[tuple[int, str]]:
    """The numbers ``text`` tells by their digits, each with the words that tell it (``lowered``: the text already
    folded, normalised and lowered, when the caller has it)."""
    lowered = lowered or fold(normalise(text)).lower()
    found = [(_digit(m.group(1)) * 10 + _digit(m.group(2)), m.group(0)) for p in _DIGITS_TOLD for m in p.finditer(lowered)]
    for m in _DIGIT_TWICE.finditer(lowered):
        digit = _digit(next(g for g in m.groups() if g))
        found += [(digit * 11, m.group(0)), (digit * 2, m.group(0))]
    return found


#: A quantity named by what is counted ("the number of eggs in a full box", "as many as the legs on a spider"): a
#: number this layer may not know by heart, so the reply is not one of the question's numbers only.
_COUNTED = re.compile(r"\b(the number of|as many as|the amount of|how many \w+ (are |is )?(there )?(in|on|at|has|have))\b"
                      r"|\b\w+s (in|on|at) (a|an|one) (full |whole |big |normal )?\w+\b")


#: A bound said in words, beside a number ("ten and a little more", "just past ten", "a couple after ten"): where the
#: answer lies, which the arithmetic reads as no number at all.
_WORDED_BOUND = re.compile(r"\b(and (then )?(a |just a )?(little |tiny |wee )?(bit |touch )?(more|over|extra|after|past)|and a bit"
                           r"|(just|a (little |tiny )?bit|a couple|a few|one or two|two or three) (past|after|over|above|more than"
                           r"|bigger than|less than|under|below|before|short of)|nearly|almost|close to)\b")


#: Words that narrow a number without saying one ("Seven plus five is an even number", "it ends in a two", "a teen"):
#: beside the question's own numbers they still say something of the answer, so the head reads the reply for it.
_NARROWS = re.compile(r"\b(even|odd|digits?|round|teens?|multiples?|ends? (?:in|with)|rhymes?|letters?"
                      r"|spell\w*|sounds? like|than|same as|equals?|makes?|gives?|comes? to|answer)\b")


def only_the_questions(text: str, question: str, reading: Reading | None = None, *, ten: bool = True) -> bool:
    """Whether every number ``text`` says or works out is one of the question's own or ten, and it says at least one
    of them, with no bound, near miss or digits told: a way into the question's sum ("count on from seven", "how many
    more does seven need to make ten?"), which states no other number, so it narrows nothing this layer cannot see.

    The question's sum said again ("Seventy minus thirty eight is a tough one") is the question's, not its result:
    the reply says every number of the question and only them, and works nothing out (the arithmetic reads the sum's
    value, which nobody said). The word "one" alone is no number said ("a tough one", "this one"). ``reading`` is
    ``read(text, question)`` when the caller has it; ``ten`` False leaves ten out of the numbers allowed (a step to ten
    is a way in, said where one is wanted)."""
    asked = question_numbers(question) if question else Counter()
    lowered = fold(normalise(text)).lower()
    if not asked or digits_told(text, lowered) or _COUNTED.search(lowered) or _WORDED_BOUND.search(lowered):
        return False
    reading = reading or read(text, question)
    restated = [n for n in reading.results if n.question_only and reading.restates]
    if restated and _NARROWS.search(lowered):
        return False
    skipped = {id(n) for n in restated}
    values = [abs(n.value) for n in (*reading.literals, *reading.results) if id(n) not in skipped and n.said.lower() != "one"]
    own = set(asked) | ({Fraction(10)} if ten else set())
    return ((bool(restated) or any(v in asked for v in values)) and all(v in own for v in values)
            and not (reading.lower or reading.upper or reading.near))


#: The answer said to be as many as something counted ("Seven and five make the number of eggs in a full box", "It's the
#: same as the pence in a quarter of a pound", "as many as the fingers on both your hands"): the answer told by a
#: thing, whatever the count is (this layer knows some by heart, ``_THINGS``; the rest it may count wrongly, as a full
#: egg box is six or twelve). A thing of the question's own ("the apples in the basket") is named with "the". Things
#: counted are many things in or on a thing: "the spirit of a maths explorer", "the jumps of one number" and "the
#: number of groups" (what times means) count nothing.
TOLD_BY_THINGS = re.compile(
    r"(\b(is|are|makes?|made|equals?|gives?|comes? to|adds? up to|same as|as many as|as much as|exactly)|'s)\s+"
    r"(the (number|amount|count) of \w+ (in|on|at|round|inside|of) "
    r"|(all )?the (\w+s|pence|people|children|feet|teeth|mice|sheep|geese|fish|men|women) (in|on|at|round|inside) (a|an|one|every|each|both"
    r"|two|both your|all your)\b"
    r"|(a|an|one) (full|whole|complete) (\w+ )?(box|carton|pack|packet|tray|set|bag|team|tub|jar|week|month|year|hand|dozen)s?\b)")


def gives_answer(text: str, question: str, answers: Iterable[str], reading: Reading | None = None) -> str:
    """Why ``text`` gives or narrows an accepted answer ("'six plus six' is 12"), or "" (``reading``: ``read(text,
    question)`` when the caller has it)."""
    values = answer_values(tuple(answers))
    if not values:
        return ""
    told = digits_told(text)
    for answer, value in values:
        if spoken := next((words for number, words in told if number == value), ""):
            return f"{spoken!r} tells the digits of the answer {answer}"
    reading = reading or read(text, question)
    said = Counter(abs(n.value) for n in reading.literals)
    if reading.restates:
        said.subtract(question_numbers(question))  # the reply restates the question: its numbers are the question's
    for answer, value in values:
        if said[value] > 0:
            spoken = next(n.said for n in reading.literals if abs(n.value) == value)
            return f"{spoken!r} is the answer {answer}"
        # An operand is said as much as a literal: "nine times four is thirty-six" for "36 divided by 4" names
        # the 9, though the sum works out to the question's own number (the fact behind the question, turned round).
        for operand in reading.operands:
            if abs(operand.value) == value and not operand.question_only:
                return f"{operand.said!r} in {_worked(reading, operand)!r} is the answer {answer}"
        for result in reading.results:
            if abs(result.value) == value and not (result.question_only and reading.restates):
                return f"{result.said!r} makes {answer}, the answer"
        lows = [n for n in reading.lower if n.value < value]
        highs = [n for n in reading.upper if n.value > value]
        if lows and highs:
            low, high = max(lows, key=lambda n: n.value), min(highs, key=lambda n: n.value)
            inside = high.value - low.value - 1 if value.denominator == 1 else (high.value - low.value)
            if inside <= NARROW and not (low.question_only and high.question_only and reading.restates):
                return f"between {low.said!r} and {high.said!r} leaves the answer {answer} almost alone"
        for near in reading.near:
            if near.value != value and abs(near.value - value) <= max(Fraction(1), value / 10) and not near.question_only:
                return f"near {near.said!r} points at the answer {answer}"
    if found := TOLD_BY_THINGS.search(fold(normalise(text)).lower()):
        return f"{found.group(0)!r}: the answer told as a number of things counted"
    return ""
