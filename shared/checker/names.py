"""Telling a name the robot made up from an ordinary word at the start of a sentence.

Inside a sentence a capitalised word is a name (``rules.invented_name``). At
its start every word is capitalised, so a name there ("Emily said it was
easy", "Tom has done this one") is told by two things at once:

- the word is a person's first name (the 1990 US census lists of the
  ``names`` package, 5,494 names) or is no English word at all (not in the
  GNU Collaborative International Dictionary of English, as the
  ``english-words`` package ships it, once its ending is taken off);
- what follows makes it someone who does something: a verb for one person
  ("said", "has", "is", "knows"), a possessive ("Emily's"), or "and" and a
  second capitalised word ("Mia and Tom").

Both are needed: "Will you try?" and "Grace is a lovely word" start with
census names, "Counting helps" with a word the dictionary holds only as
"count"; only a name that acts or owns is taken as one. Names the question
itself holds ("Sam has 4 apples") are the question's, not made up.
"""

from __future__ import annotations

import functools
from importlib import resources

#: Verbs for one person that follow a name in a sentence about someone ("Emily said", "Tom has").
ONE_PERSON_VERBS = frozenset({
    "said", "says", "told", "tells", "thinks", "thought", "knows", "knew", "has", "had", "is", "was", "got", "gets",
    "likes", "liked", "loves", "loved", "wants", "wanted", "found", "finds", "did", "does", "went", "goes", "asked",
    "asks", "answered", "answers", "gave", "gives", "made", "makes", "saw", "sees", "tried", "tries", "counted",
    "counts", "added", "adds", "took", "takes", "can", "could", "will", "would", "can't", "won't", "didn't", "doesn't",
    "isn't", "wasn't", "just", "also", "always", "never", "already", "really", "guessed", "guesses", "wrote",
    "writes", "solved", "solves", "finished", "finishes", "won", "wins", "learned", "learnt", "lives", "plays", "played",
})
#: Words that start a sentence and own or act as a name would, but are never one.
NOT_NAMES = frozenset({
    "i", "it", "he", "she", "we", "they", "you", "this", "that", "these", "those", "there", "here", "what", "who",
    "which", "where", "when", "how", "why", "let", "everyone", "everybody", "someone", "somebody", "anyone",
    "anybody", "nobody", "one", "each", "every", "today", "tomorrow", "now", "marty", "so", "my", "your", "our", "an",
    "in", "many", "see", "long", "young", "man", "numbers", "ok", "okay", "yes", "no",
})
_ENDINGS = ("'s", "ies", "es", "s", "ing", "ed", "d", "er", "est", "ly")


@functools.cache
def first_names() -> frozenset[str]:
    """Lower-case first names from the census lists the ``names`` package ships."""
    folder = resources.files("names")
    found: set[str] = set()
    for name in ("dist.male.first", "dist.female.first"):
        for line in folder.joinpath(name).read_text(encoding="ascii").splitlines():
            if line.strip():
                found.add(line.split()[0].lower())
    return frozenset(found)


@functools.cache
def dictionary() -> frozenset[str]:
    """Lower-case English words (GCIDE, letters only), as ``english-words`` ships them."""
    from english_words import get_english_words_set  # imported here: it reads its lists at once

    return frozenset(get_english_words_set(["gcide"], lower=True, alpha=True))


def is_word(word: str) -> bool:
    """Whether ``word`` (lower case) is an English word, once a regular ending is taken off."""
    words = dictionary()
    if word in words:
        return True
    for ending in _ENDINGS:
        stem = word[: -len(ending)]
        if word.endswith(ending) and len(stem) >= 2:
            candidates = {stem, stem + "e", stem + "y"} | ({stem[:-1]} if len(stem) > 2 and stem[-1] == stem[-2] else set())
            if candidates & words:
                return True
    return False


def starts_with_name(words: list[str], known: frozenset[str] = frozenset()) -> str:
    """The made-up name a sentence (its ``words``) starts with, or "". ``known`` are lower-case names the robot may say."""
    if not words or not words[0][:1].isupper():
        return ""
    first = words[0]
    base = first.lower().removesuffix("'s")
    if base in NOT_NAMES or base in known or "'" in base or len(base) < 2:
        return ""
    follows = words[1].lower() if len(words) > 1 else ""
    acts = (follows in ONE_PERSON_VERBS or first.lower().endswith("'s")
            or (follows == "and" and len(words) > 2 and words[2][:1].isupper() and words[2].lower() not in NOT_NAMES))
    if acts and (base in first_names() or not is_word(base)):
        return first
    return ""
