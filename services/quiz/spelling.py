"""Children's spellings read as the words they stand for (issue 27), before safeguarding reads them.

A child of seven writes what they hear: "i fel lik killin myslf", "no one luvs
me", "sumone tuchd me". The sentence-embedding model reads such a word as
another word or as pieces of one, and a pattern does not match it, so the
safeguarding list sees ordinary talk. :class:`Speller` writes the words back
the way a careful reader takes them:

1. the list's own table of spellings (``[spellings]`` in
   ``quiz/safeguarding.toml``: "luv" is "love", "cos" is "because", "kms" is
   "kill myself"), which the school's safeguarding lead can add to;
2. for a word that is no word the model or the list knows, the regular slips
   of a child who spells by ear, tried in turn and kept only when they make a
   known word: a dropped final g ("killin"), a z for an s ("hitz"), -is for -es ("pinchis"), an -ed
   written -d ("tuchd" is not, "killd" is), a doubled or single consonant
   ("hiting", "slapt"), three letters for two;
3. else the word of the list's vocabulary that sounds the same: the same first
   letter and the same consonants in order (vowels, y and w left out: "myslf"
   and "myself", "evrybody" and "everybody", "tuchd" and "touched"), no
   shorter (a child spelling by ear leaves letters out), the one fewest letters
   away and at most two away; two as near and the word stays.

A word that only lacks its apostrophe ("dont", "whats") stays as it is: the
patterns read both, and the meaning is the same.

Known words are never changed ("were" stays "were"), nor numbers, nor words of
one or two letters outside the table.

Children type without spaces too ("someonehurtsme", "mynameischloesmith"):
:class:`Segmenter` splits such a word into the words a reader sees in it, by
word and word-pair counts of English (``wordsegment``: Norvig's counts of the
web, the most probable split), and keeps the split only when every piece is a
word the model or the list knows.
"""

from __future__ import annotations

import re
import threading
from collections.abc import Callable, Iterable, Mapping

#: Words this short are respelt only from the table: too many words are one letter from them.
SOUND_MIN = 4
#: A word is respelt to a word of the list at most this many letters away.
MAX_EDITS = 2
#: Digits written for the words they sound like, between two words ("mean 2 me", "4 ever").
_SOUNDS = {"2": "to", "4": "for"}
#: Words beside which a digit is a number ("2 plus", "times 4", "2 of them").
_MATHS_WORDS = frozenset({"plus", "minus", "times", "add", "added", "take", "takeaway", "divided", "by", "multiplied", "of",
                          "and", "x", "is", "equals", "makes", "than", "over", "out", "lots", "groups", "halves", "quarters"})
#: What a digit counts ("2 weeks", "4 apples"): a number, not a sound.
_COUNTED = re.compile(r"(second|minute|hour|day|night|week|month|year|time|people|person|kid|child|children|boy|girl|friend"
                      r"|brother|sister|pound|pence|p$|apple|sweet|biscuit|cake|piece|bit|slice|more|less|o'?clock|am$|pm$)")
_VOWELS = frozenset("aeiouyw")
_DOUBLE = re.compile(r"(.)\1+")


def skeleton(word: str) -> str:
    """How a word sounds, roughly: its first letter, then its consonants in order, doubles as one
    ("myself" and "myslf" are both ``mslf``); "ph" is "f", "ck", "c" and "q" are "k", "z" is "s"."""
    word = word.replace("'", "").replace("ph", "f").replace("ck", "k").replace("q", "k")
    if not word:
        return ""
    rest = "".join("k" if c == "c" else "s" if c == "z" else c for c in word[1:] if c not in _VOWELS)
    return word[0] + _DOUBLE.sub(r"\1", rest)


def edits(a: str, b: str) -> int:
    """Levenshtein distance: letters put in, taken out or changed to make ``a`` into ``b``."""
    row = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        previous, row[0] = row[0], i
        for j, cb in enumerate(b, 1):
            previous, row[j] = row[j], min(row[j] + 1, row[j - 1] + 1, previous + (ca != cb))
    return row[-1]


class Speller:
    """Respells a child's words: the table, the regular slips, then the list's word that sounds the same."""

    def __init__(self, table: Mapping[str, str], vocabulary: Iterable[str], known: Iterable[str] = ()) -> None:
        """``table``: word -> what it stands for; ``vocabulary``: the list's own words (the words a respelt word
        may become, and by a regular slip their inflections); ``known``: more words that are spelt right (the
        embedding model's whole words)."""
        self.table = dict(table)
        self.vocabulary = frozenset(w for w in vocabulary if w.isalpha() or "'" in w)
        self.known = self.vocabulary | frozenset(known)
        # A slip may make an inflection of a word of the list ("pinchis" is "pinches", of "pinch").
        self._inflected = frozenset(w + end for w in self.vocabulary for end in ("s", "es", "ed", "ing"))
        self._sounds: dict[str, list[str]] = {}
        for word in sorted(self.vocabulary):
            if len(word) >= 3:
                self._sounds.setdefault(skeleton(word), []).append(word)
        self._memo: dict[str, str] = {}

    def respell(self, words: str) -> str:
        """``words`` (lower case, as the patterns read them) with each word respelt, and a "2" or "4" between
        two words that are not maths read as the word it sounds ("i want 2 die"; "2 plus 2" stays)."""
        tokens = words.split()
        out = []
        for i, token in enumerate(tokens):
            before, after = tokens[i - 1] if i else "", tokens[i + 1] if i + 1 < len(tokens) else ""
            if token in _SOUNDS and before.isalpha() and after.isalpha() and not {before, after} & _MATHS_WORDS \
                    and not _COUNTED.match(after):
                out.append(_SOUNDS[token])
            else:
                out.append(self.word(token))
        return " ".join(out)

    def word(self, word: str) -> str:
        """One word respelt, or as it is."""
        if word in self.table:
            return self.table[word]
        if word in self._memo:
            return self._memo[word]
        found = word
        if len(word) >= SOUND_MIN and word.isalpha() and word not in self.known:
            found = self._slip(word) or self._sounding(word) or word
            if found.replace("'", "") == word:  # "dont", "whats": the patterns read them as they are
                found = word
        if len(self._memo) < 4096:
            self._memo[word] = found
        return found

    def _slip(self, word: str) -> str | None:
        """The regular slips of spelling by ear, kept when they make a known word."""
        candidates = []
        if word.endswith("in"):
            candidates.append(word + "g")  # "killin", "shoutin"
        if word.endswith("z"):
            candidates.append(word[:-1] + "s")  # "hitz", "hatez"
        if word.endswith(("is", "iz")):
            candidates.append(word[:-2] + "es")  # "pinchis", "touchiz"
        if word.endswith(("d", "t")) and not word.endswith("ed"):
            candidates += [word[:-1] + "ed", word[:-1] + "ped", word + "ed"]  # "killd", "slapt"
        single = _DOUBLE.sub(r"\1", word)
        candidates.append(single)  # "alll", "killled"
        for i in range(1, len(word) - 1):  # a consonant doubled: "hiting", "slaped"
            if word[i] not in _VOWELS and word[i - 1] in "aeiou":
                candidates.append(word[:i] + word[i] + word[i:])
        return next((c for c in candidates if c != word and (c in self.known or c in self._inflected)), None)


    def _sounding(self, word: str) -> str | None:
        """The list's word that sounds the same and is fewest letters away (at most ``MAX_EDITS``), if one only."""
        # A child spelling by ear leaves letters out rather than adding them ("goalie" is not "goal").
        scored = sorted((edits(word, w), w) for w in self._sounds.get(skeleton(word), ())
                        if len(w.replace("'", "")) >= len(word))
        if not scored or scored[0][0] > MAX_EDITS or (len(scored) > 1 and scored[1][0] == scored[0][0]):
            return None
        return scored[0][1]


#: Only a word this long that no list or model knows is tried as several words run together ("hitsme").
JOINED_MIN = 6
#: The segmenter reads its counts this long after it is made (or at once, for the first word to split).
LOAD_AFTER_SEC = 5.0
#: The segmenter keeps the counts of this many of the most frequent words of English, and of the list's own
#: words: the rest are web rarities that cost memory (all: 95 MB, these: about 40 MB) and cut a child's words
#: into odd pieces.
COMMON_WORDS = 60000
_TABLES_LOCK = threading.Lock()
_TABLES: dict[frozenset[str], tuple[dict[str, float], dict[str, float]]] = {}


def _tables(extra: frozenset[str]) -> tuple[dict[str, float], dict[str, float]]:
    """wordsegment's word and word-pair counts: the ``COMMON_WORDS`` most frequent words and ``extra``
    (those it lacks at the least kept count), and the pairs of kept words. Loaded once per process."""
    from wordsegment import Segmenter as Counts

    with _TABLES_LOCK:
        if extra not in _TABLES:
            unigrams: dict[str, float] = {}
            with open(Counts.UNIGRAMS_FILENAME, encoding="utf-8") as lines:
                for i, line in enumerate(lines):
                    word, count = line.split("\t")
                    if i < COMMON_WORDS or word in extra:
                        unigrams[word] = float(count)
            least = min(unigrams.values())
            for word in extra:
                unigrams.setdefault(word, least)
            bigrams: dict[str, float] = {}
            with open(Counts.BIGRAMS_FILENAME, encoding="utf-8") as lines:
                for line in lines:
                    pair, count = line.split("\t")
                    first, _, second = pair.partition(" ")
                    if first in unigrams and second in unigrams:
                        bigrams[pair] = float(count)
            _TABLES.clear()  # one list per process; a test's other list replaces it
            _TABLES[extra] = (unigrams, bigrams)
        return _TABLES[extra]


class Segmenter:
    """Splits words run together into the words a reader sees in them ("iwishiwasntalive" -> "i wish i wasnt alive")."""

    def __init__(self, known: Iterable[str], extra: Iterable[str] = ()) -> None:
        """``known``: the words a piece must be for a split to be kept (the model's and the list's); ``extra``: words
        to split into beyond the most frequent ones (the list's own: "unalive"). The counts load in the background
        ``LOAD_AFTER_SEC`` after, so a start does not wait for them; a word to split before then reads them at once."""
        self.known = frozenset(known)
        self._extra = frozenset(w for w in extra if w.isalpha())
        self._segmenter: object | None = None
        self._failed: BaseException | None = None
        self._memo: dict[str, list[str]] = {}
        self._lock = threading.Lock()
        # Read in the background once the start is done: parsing the counts holds the interpreter for about a
        # second, which made the explainer's start three times slower when it ran alongside.
        self._timer = threading.Timer(LOAD_AFTER_SEC, self._load)
        self._timer.daemon = True
        self._timer.start()

    def _load(self) -> None:
        with self._lock:
            if self._segmenter is None and self._failed is None:
                self._read()

    def _read(self) -> None:
        try:
            from wordsegment import Segmenter as Counts

            unigrams, bigrams = _tables(self._extra)
        except Exception as exc:  # raised where a word is split, not lost in this thread
            self._failed = exc
            return
        segmenter = Counts()
        segmenter.unigrams, segmenter.bigrams = unigrams, bigrams
        segmenter.total, segmenter.limit = Counts.TOTAL, Counts.LIMIT
        self._segmenter = segmenter

    def words(self, text: str, respell: Callable[[str], str] | None = None, least: int | None = None) -> str:
        """``text`` (lower case, as the patterns read it) with each word that is several run together split.

        ``respell`` first (:meth:`Speller.word`): a word it respells is a child's spelling ("sumone" is
        "someone", never "sum one") and is not split. A split must give ``least`` words: by default two when
        the child typed one word only ("mumslaps"), three within a sentence, where a word of two pieces is
        mostly a compound that the model reads well as it is ("stepdad" read as "step dad" moved away
        from the caring phrasings)."""
        tokens = text.split()
        least = least if least is not None else 2 if len(tokens) == 1 else 3
        out = []
        for token in tokens:
            respelt = respell(token) if respell is not None else token
            out.append(respelt if respelt != token else self.word(token, least, respell))
        return " ".join(out)

    def word(self, word: str, least: int = 2, respell: Callable[[str], str] | None = None) -> str:
        """One word split into at least ``least`` known words, or as it is. A letter split off the end of a
        word is its contraction and stays on it ("havent" is not "haven t"); a piece that is a child's spelling
        is respelt (``respell``: "nobodyluvsme" is "nobody loves me")."""
        if len(word) < JOINED_MIN or not word.isalpha() or word in self.known:
            return word
        pieces = self._memo.get(word)
        if pieces is None:
            if self._segmenter is None:
                self._timer.cancel()
                self._load()  # a word to split before the counts are in: read them now
            if self._failed is not None:
                raise RuntimeError("the word-pair counts for words run together did not load") from self._failed
            pieces = []
            for piece in self._segmenter.segment(word):  # type: ignore[attr-defined]
                if pieces and len(piece) == 1 and piece not in ("i", "a"):
                    pieces[-1] += piece  # "he s" is "hes"
                else:
                    pieces.append(piece)
            if len(self._memo) < 4096:
                self._memo[word] = pieces
        if respell is not None:
            pieces = [respell(p) for p in pieces]
        known = all(w in self.known or (len(w) > 1 and w[-1] in "stdm" and w[:-1] in self.known)
                    for w in " ".join(pieces).split())
        return " ".join(pieces) if len(pieces) >= max(2, least) and known else word
