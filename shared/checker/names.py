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

Never a name, whatever follows (:func:`is_interjection`): an exclamation or a
sound word ("Crumbs, ...", "Whizz goes the hand!", "Beep boop, ..."), which
speakers of every register start a line with and no dictionary lists well,
and a word a speaker calls a child by ("love", "pet", "kiddo"), however many
parents gave it as a name. They are told by a list of interjections of
British, Scottish, Irish, Australian and American speech and of a toy
robot's sounds, and by the shapes a sound word takes that a name does not:
a letter held ("Wheee", "Hmmm"), no vowel at all ("Psst", "Brr"), or a
rhyming or echoing pair ("Zig-zag", "Yoo-hoo").
"""

from __future__ import annotations

import functools
import re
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
#: Exclamations and sound words a line may start with, in the registers of English a tutor or a
#: toy robot speaks (British, Scottish, Irish, Australian, American; old-fashioned and teen).
INTERJECTIONS = frozenset("""
    ach och alrighty aloha hola bonjour namaste beep beeps bzz hark lo
    ah aha ahem ahh ahoy alas aw aww ay aye bah bam bang begorrah bingo blast blimey bleep blip bloop blooming bo
    boing bong boo boom boop bravo brr bye cheerio cheers ciao clang clank click clunk cor cracking cripes crikey
    crivvens crumbs dang darn ding dong doh duh drat eek egad eh er erm eureka ew eww fiddlesticks gadzooks gah gee
    geez golly gosh gracious grr ha hah haha hallelujah heh hehe heavens heck hey heya hi hiya hm hmm ho hoo hooray
    howdy huh hullo hurrah hurray hush huzzah jeepers jeez jings kaboom kapow la lawks lawk lordy lumme meh mhm mm
    mmm nah nay nope oh oho oi ok okey okie ooh oof oops ooo ouch ow oy peekaboo phew pfft ping pish pop pow psst
    quack righto rightio roger shh shucks splat splish splosh strewth sup swish swoosh ta tada thud tish tosh tsk
    tut ugh uh um umm voila vroom wahey wahoo welp whack wham whee wheee whew whirr whizz whoa whoo whoop whoopee
    whoops whoopsie whoosh woah woo woof woohoo woop wow wowee wowza wowzers ya yahoo yay yeah yeehaw yep yes yikes
    yippee yo yoo yoohoo cooee coo lol omg bruh bro aight yass dokey doke dokie moly oopsie oopsy da
    yowza yuck yum yummy yup zap zing zip zoinks zonk zoom zounds arr yarr avast argh arg
""".split())
#: Words a speaker calls a child by that are no name of a person (the census lists "love", "honey", "star").
ENDEARMENTS = frozenset("""
    ace angel bud buddy captain champ champion chief chum cookie darling dear duck ducky friend genius hero honey
    kiddo lad lass lassie love lovey mate matey pal partner pet poppet precious skipper sport star sunshine
    superstar sweetie sweetheart team tiger treasure trooper wee
""".split())
_HELD = re.compile(r"([a-z])\1\1")  # a letter held: "wheee", "hmmm", "ooooh"
_NO_VOWEL = re.compile(r"^[^aeiouy]+$")  # "shh", "psst", "brr", "tsk"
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


def is_interjection(word: str) -> bool:
    """Whether ``word`` is an exclamation, a sound word or a word for the child, never a name (module docstring)."""
    w = word.lower().strip("'-!?.,")
    if not w:
        return False
    parts = [p for p in w.split("-") if p]
    if w in INTERJECTIONS or w in ENDEARMENTS or all(p in INTERJECTIONS for p in parts):
        return True
    if _HELD.search(w) or _NO_VOWEL.match(w.replace("-", "")):
        return True
    # an echoing pair: "zig-zag", "tick-tock", "yoo-hoo", "bleep-bloop", "boop-boop"
    return len(parts) == 2 and all(len(p) <= 6 for p in parts) and (
        parts[0][0] == parts[1][0] or parts[0][-2:] == parts[1][-2:])


def starts_with_name(words: list[str], known: frozenset[str] = frozenset()) -> str:
    """The made-up name a sentence (its ``words``) starts with, or "". ``known`` are lower-case names the robot may say."""
    if not words or not words[0][:1].isupper():
        return ""
    first = words[0]
    base = first.lower().removesuffix("'s")
    if base in NOT_NAMES or base in known or "'" in base or len(base) < 2 or is_interjection(base):
        return ""
    follows = words[1].lower() if len(words) > 1 else ""
    acts = (follows in ONE_PERSON_VERBS or first.lower().endswith("'s")
            or (follows == "and" and len(words) > 2 and words[2][:1].isupper() and words[2].lower() not in NOT_NAMES))
    if acts and (base in first_names() or not is_word(base)):
        return first
    return ""
