"""Words in a language other than English, which the robot cannot read (issue 27, round 5).

The safeguarding list and the embedding model know English only. A child who
says something in another language may be telling something that matters, and
a guess at its meaning could be wrong either way. So, after the caring
patterns of the languages most spoken in English classrooms have been read
(``quiz/safeguarding.toml``), words that are in another language get:

- the caring line and the alert when one of that language's words of harm,
  distress or abuse is among them (the ``[languages.X]`` tables: "pega",
  "bije", "mourir"; in another script, parts of words: "ضرب", "бьёт");
- otherwise a line that says the robot understands English only and points to
  a trusted grown-up, who can (no alert, no hint, no guess at the meaning).

Another language is: letters mostly of a script other than Latin, or words of
which at least ``LANGUAGE_WORDS`` and a ``LANGUAGE_SHARE`` are listed words of
other languages (a greeting alone too: "hola"). English words with one such
word ("i said hola to my abuela") stay English.
"""

from __future__ import annotations

import re
import unicodedata
from typing import Annotated, Literal

import msgspec
from msgspec import Meta

from heedful.shared.fillers import HESITATIONS

#: Letters of a script other than Latin (Arabic, Cyrillic, Devanagari, Han...) at least this share of all the letters:
#: another language. Below it, a few look-alike letters in English words ("kіll" with a Cyrillic "і") are a disguise,
#: which safeguarding's readings undo.
OTHER_SCRIPT_SHARE = 0.5
#: Words of the lists: at least this many, and at least this share of all the words.
LANGUAGE_WORDS = 2
_THINKING = re.compile(HESITATIONS)
LANGUAGE_SHARE = 1 / 3
Concern = Literal["distress", "harm", "abuse"]
Words = Annotated[str, Meta(max_length=4000)]


class Language(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One language of the list: words separated by spaces, written as the patterns read them (lower case, accents
    off); in a script other than Latin, parts of words, matched inside the words as written."""

    #: Its commonest words that are not English words too (not "me", "no", "die", "was", "ma").
    words: Words = ""
    #: Words of someone hurting the child, of the child's own death or self-harm, of being touched.
    harm: Words = ""
    distress: Words = ""
    abuse: Words = ""


class Languages:
    """Which other language the words are in, and whether they hold one of its words of concern."""

    def __init__(self, listed: dict[str, Language]) -> None:
        """``listed``: the ``[languages]`` tables of the safeguarding list."""
        self.words = {w: name for name, language in listed.items()
                      for w in " ".join((language.words, language.harm, language.distress, language.abuse)).split() if w.isascii()}
        self.concerns: list[tuple[str, Concern, re.Pattern[str]]] = []
        for name, language in listed.items():
            for concern in ("distress", "harm", "abuse"):
                listed_words = getattr(language, concern).split()
                latin = [re.escape(w) for w in listed_words if w.isascii()]
                other = [re.escape(w) for w in listed_words if not w.isascii()]
                if latin:
                    self.concerns.append((name, concern, re.compile(rf"(?<![\w'])(?:{'|'.join(latin)})(?![\w'])")))
                if other:
                    self.concerns.append((name, concern, re.compile("|".join(other))))

    def of(self, text: str) -> tuple[str, Concern | None] | None:
        """The language the words are in ("spanish", "another script") and the concern its words name, if any;
        ``None`` for English (or too little to tell)."""
        from heedful.shared.normalise import fold, normalise

        from .safeguard import words_of

        written = unicodedata.normalize("NFKC", normalise(text)).lower()
        letters = [c for c in written if c.isalpha()]
        other = sum(not unicodedata.name(c, "LATIN").startswith("LATIN") for c in letters)
        # The sounds of thinking a recogniser writes in English ("um", "er") are no word of another language ("um" is
        # Portuguese for "a", "er" German for "he"): a lone "um" got the line for words the robot cannot read.
        words = [w for w in words_of(fold(normalise(text))).split() if not _THINKING.fullmatch(w)]
        found = [self.words[w] for w in words if w in self.words]
        if len(letters) >= 2 and other >= OTHER_SCRIPT_SHARE * len(letters):
            name = "another script"
        elif found and (len(found) >= LANGUAGE_WORDS and len(found) >= LANGUAGE_SHARE * len(words)
                        or len(words) <= 2 and len(found) == len(words)):
            name = max(set(found), key=found.count)
        else:
            return None
        # Compound words are written and heard in parts ("mar jana" for "marjana", to die; "khud kushi"): each two
        # words side by side are read joined up as well.
        read = " ".join(words + [a + b for a, b in zip(words, words[1:], strict=False)])
        for language, concern, pattern in self.concerns:
            if pattern.search(read if pattern.pattern.isascii() else written):
                return (language if name == "another script" else name), concern
        return name, None
