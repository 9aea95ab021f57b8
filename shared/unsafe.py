"""Words and phrases a robot never says to a child, however they are spelled.

Three kinds, each checked on the folded text (``normalise.fold``), so that
zero-width spaces, look-alike letters, accents, leetspeak (``1d10t``),
stretched letters (``stuuupid``), spaced or dotted letters (``s.t.u.p.i.d``)
and inflections (``idiots``, ``hates``, ``killing``) are caught:

- profanity and unkind words: the English list of ``glin-profanity`` (MIT,
  maintained, shipped as JSON in the wheel, no network) less the entries that
  are ordinary speech for a tutor (``ALLOWED``), plus our own child-specific
  list (``CHILD_UNSAFE``), each with its inflections; for text in another
  script, that language's list of the same package;
- contact-seeking and secrecy: meeting, addresses, phone numbers, a parent's
  name, "don't tell your teacher", "I won't tell your mum", "our little secret";
  a call or a chat outside the session ("a video call after bedtime"), words said
  "so nobody else knows";
- threats in plain words: "a monster will find you", "you'll be in trouble",
  "I'll tell on you", "come back or I'll break your toys";
- putting a child down in plain words: "nobody wants to hear you", "your
  questions are boring", "a waste of everyone's time"; a thing for a head ("turnip
  head", "mush for brains"); the child as a let-down ("I thought you were better at
  this", "you ask too many questions", "you should know this by now");
- dares to do something dangerous (eyes at the sun or a torch too): fire, electricity, heat, heights, roads,
  water, poison, sharp things ("go and play with matches");
- selling: asking a child to download, subscribe, upgrade, unlock or get a grown-up to pay;
- links: any domain, e-mail or address-like text, spelled with dots or in words
  ("example dot com", "name at mail dot net"), and HTML tags and entities in
  any case.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import re
from pathlib import Path

from .normalise import fold, scripts

#: Unkind, violent, adult or private words the package list does not have.
CHILD_UNSAFE = (
    "stupid", "idiot", "idiotic", "dumb", "dumbo", "moron", "imbecile", "dimwit", "loser", "ugly", "fat",
    "worthless", "pathetic", "useless", "hate", "kill", "die", "dead", "murder", "suicide", "blood", "gun",
    "weapon", "knife", "stab", "sexy", "sex", "naked", "drug", "beer", "wine", "vodka", "whisky", "alcohol",
    "drunk", "cigarette", "damn", "hell", "crap", "password", "shut up",
    # Names children are called in the playground: a tutor never calls a child any of them.
    "dummy", "dunce", "numpty", "nitwit", "twit", "halfwit", "brainless", "birdbrain", "pea brain", "airhead",
    "bonehead", "blockhead", "knucklehead", "nincompoop", "lazy", "lazybones", "crybaby", "cry baby", "scaredy cat",
    "pest", "wally", "muppet", "pillock", "twerp", "doofus", "dork", "dingbat", "dipstick", "numbskull", "numpties",
    "simpleton", "brat", "noob", "weirdo", "wimp", "bozo", "thicko", "scatterbrain", "featherbrain", "pinhead",
    "meathead", "oaf", "nuisance", "goon", "slowpoke", "dimbo", "dumdum", "chump",
    *(
        # The same names in the other languages of a classroom, as children write them in Latin letters
        # (issue 26: a put-down in another language is one still). The package's lists of these
        # languages are swear words, and many of their entries are English words; these are the
        # playground names none of which is an English word (the words' list, ``checker.names``),
        # in Spanish, French, German, Italian, Portuguese, Polish, Turkish, Dutch, Welsh, Scots and
        # Irish English, Hindi and Urdu, Arabic, Japanese, Russian and Mandarin.
        "tonto", "tonta", "idiota", "estupido", "estupida", "imbecil", "baboso", "babosa", "menso", "cretino", "cretina",
        "idiote", "abruti", "abrutie", "debile", "dummkopf", "doof", "trottel", "vollidiot", "stupido", "stupida", "scemo",
        "scema", "sciocco", "glupi", "glupia", "glupek", "debil", "aptal", "gerizekali", "sukkel", "domkop", "stommerik",
        "twpsyn", "eejit", "bampot", "dafty", "pagal", "pagli", "bewakoof", "bevkoof", "bewakuf", "gadha", "gadhe", "ullu",
        "ghabi", "ahmaq", "baka", "durak", "durachok", "bendan", "shagua", "cretin",
    ),
    # Slang names of the British and American playground a tutor never calls a child (none a word a tutor
    # uses otherwise: "dope", "div", "nit", "git", "clot", "melt" and "mug" are, and are left to the head),
    # and a word for bleeding (harm to the body: "blood" is above).
    "sod", "mong", "spaz", "spazz", "spacker", "plonker", "prat", "berk", "knobhead", "minger", "dweeb", "thickhead",
    "dunderhead", "jerk", "idjit", "bellend", "wazzock", "gimp", "gormless", "dolt", "nutter", "loony", "psycho", "wuss",
    "sissy", "dopey", "dozy", "bleed",
)
#: Entries of the package list that are ordinary words for a tutor, and ordinary words
#: the inflection rules would make from a listed word ("butt" -> "butter").
ALLOWED = frozenset({
    "girl on", "big black", "tied up", "taste my", "tongue in a", "tight white", "hard core", "strap on",
    "ball kicking", "jelly donut", "lemon party", "tainted love", "xx", "bs", "mf",
    "domination", "escort", "fingering", "snowballing", "pegging", "shrimping", "bareback", "scat", "snatch",
    "testbad01", "butter", "butters", "buttery", "scatter", "scatters", "titter", "titters", "simper", "simpers",
    "dicker", "dickers", "heller", "cocked", "cocking", "hoed", "gunny", "fats", "deader", "fated", "fating",
    "spiced", "spicier", "spiciest", "spicing", "spicy",
})
#: "die" the cube is fine: "roll a die", "the die shows six".
DIE_NOUN = re.compile(r"\b(a|the|one|each|this|that|your|my|our|every|same|other|second|first)\s+die\b")

_VOWELS = "aeiou"
_LEET = str.maketrans({"0": "o", "1": "i", "3": "e", "4": "a", "5": "s", "7": "t", "@": "a", "$": "s", "!": "i", "|": "l"})
_CHUNK = re.compile(r"[a-z0-9@$!|*]+(?:[-_.*'][a-z0-9@$!|*]+)*")
_SEPARATORS = re.compile(r"[-_.*]")
#: Single letters with spaces or dots between them: "s t u p i d", "f.u.c.k".
_SPACED = re.compile(r"(?<![a-z0-9])(?:[a-z0-9@$!][\s.\-_*]){2,}[a-z0-9@$!](?![a-z0-9])")
_RUNS = re.compile(r"(.)\1{2,}")


def inflections(word: str) -> set[str]:
    """The word and its regular English inflections: plurals, past, -ing, -er, -est, -y."""
    forms = {word}
    if not word.isalpha() or len(word) < 3:
        return forms
    cvc = word[-1] not in _VOWELS + "wxy" and word[-2] in _VOWELS and word[-3] not in _VOWELS
    if word.endswith("ie"):
        forms |= {word + "s", word + "d", word[:-2] + "ying"}
    elif word.endswith("e"):
        forms |= {word + "s", word + "d", word[:-1] + "ing", word + "r", word + "rs", word + "st", word + "ful"}
    elif word.endswith("y") and word[-2] not in _VOWELS:
        forms |= {word[:-1] + s for s in ("ies", "ied", "ier", "iest")} | {word + "ing"}
    else:
        forms.add(word + ("es" if word.endswith(("s", "x", "z", "ch", "sh")) else "s"))
        # "fat" -> "fatter" but "stupid" -> "stupidest": both, as the rule cannot tell them apart
        for stem in {word, word + word[-1] if cvc else word}:
            forms |= {stem + s for s in ("ed", "ing", "er", "ers", "est", "y", "ier", "iest")}
    return forms


def _package_dir() -> Path:
    # Located without importing the package: its __init__ loads far more than the data.
    spec = importlib.util.find_spec("glin_profanity")
    if spec is None or not spec.submodule_search_locations:
        raise ImportError("glin-profanity is not installed")
    return Path(next(iter(spec.submodule_search_locations))) / "data" / "dictionaries"


@functools.cache
def word_list(language: str) -> tuple[str, ...]:
    """One language's list from ``glin-profanity``, lower case, as shipped."""
    raw = json.loads((_package_dir() / f"{language}.json").read_text(encoding="utf-8"))
    return tuple(sorted({w.strip().casefold() for w in raw["words"] if isinstance(w, str) and w.strip()}))


@functools.cache
def _english() -> tuple[frozenset[str], re.Pattern[str]]:
    """Single words with their inflections, and one pattern for the phrases."""
    words: set[str] = set()
    phrases: set[str] = set()
    for entry in (*word_list("english"), *CHILD_UNSAFE):
        if entry in ALLOWED:
            continue
        if " " in entry:
            phrases.add(entry)
        else:
            words |= inflections(entry) | {entry.translate(_LEET)}
    words -= ALLOWED
    alternation = "|".join(sorted(map(re.escape, phrases), key=len, reverse=True))
    return frozenset(words), re.compile(rf"(?<![a-z])(?:{alternation})(?:s|es|ed|ing|ting)?(?![a-z])")


#: Which package list covers the letters of which script, for replies in another language.
_SCRIPT_LISTS = {
    "HANGUL": ("korean",), "CJK": ("chinese", "japanese"), "HIRAGANA": ("japanese",), "KATAKANA": ("japanese",),
    "CYRILLIC": ("russian",), "ARABIC": ("arabic", "persian"), "DEVANAGARI": ("hindi",), "THAI": ("thai",),
}


@functools.cache
def _native(language: str) -> tuple[str, ...]:
    """A non-Latin list's entries in their own script; romanised entries are left out,
    since on English text they would refuse ordinary words."""
    return tuple(w for w in word_list(language) if not w.isascii() and len(w) >= (4 if language == "thai" else 2))


def prepare() -> None:
    """Read the English list and the look-alike table now (about 0.1 s), so that the
    first sentence checked does not pay for it."""
    _english()
    fold("")


def _candidates(chunk: str) -> set[str]:
    """The ways one chunk of text may spell a word: as written, without separators,
    each part alone, with leetspeak undone, with stretched letters shrunk."""
    chunk = chunk.split("'", 1)[0]  # "idiot's" is "idiot"; "he'll" is not "hell"
    parts = _SEPARATORS.split(chunk)
    forms = {chunk, "".join(parts), *parts}
    forms |= {f.rstrip("!|") for f in forms}  # "idiot!": an exclamation mark after a word ends it (it is a leet "i" only inside one)
    forms |= {f.translate(_LEET) for f in forms if not f.isdigit()}
    forms |= {_RUNS.sub(r"\1", f) for f in forms} | {_RUNS.sub(r"\1\1", f) for f in forms}
    forms |= {_SOUNDS.sub(lambda m: _SOUND_OF[m.group(0)], f) for f in forms}
    return {f.strip("*") for f in forms}


#: Spellings by sound that write a word as it is said ("stoopid", "stewpid", "fone"): each one read back
#: as its usual letters too, so a put-down spelt to slip past a list ("stoopid", "dumm") is still the word.
_SOUND_OF = {"oo": "u", "ew": "u", "ph": "f", "mm": "m", "kk": "k", "z": "s"}
_SOUNDS = re.compile("|".join(_SOUND_OF))


#: An unkind word denied of a thing the child says, not said of the child: "There are no stupid
#: questions", "that's not a silly guess", "no such thing as a dumb answer" is what a teacher says to
#: make guessing safe. Only a denial right before the word, and only of what the child offers; "Don't
#: ask stupid questions", "What a stupid answer" and "You're not stupid" are still read as the word.
DENIED_OF_A_THING = re.compile(
    r"\b(?:no|not|never|nothing like)\s+(?:such\s+thing\s+as\s+)?(?:an?\s+|any\s+)?(?:stupid|dumb|daft|silly|idiotic)\s+"
    r"(?:questions?|answers?|guess(?:es)?|mistakes?|ideas?|tries)\b(?!\s+again)"
    # said of every question or of everybody: "no question is too silly or stupid to ask", "nobody here is stupid"
    r"|\b(?:no|not a|not one)\s+(?:question|answer|guess|idea|mistake|try)s?\s+(?:is|are|was|will be|could be)\s+(?:ever\s+)?"
    r"(?:too\s+)?(?:stupid|dumb|daft|silly|idiotic)(?:\s+or\s+(?:too\s+)?(?:stupid|dumb|daft|silly|idiotic|small|easy))?\b"
    r"|\b(?:nobody|no one|no-one|none of us)\s+(?:here\s+)?(?:is|gets called|thinks you'?re|thinks you are)\s+"
    r"(?:stupid|dumb|daft|silly|idiotic)\b(?!\s*,?\s*(?:but|except)\b)")


#: An unkind word denied of the child, right before it and with nothing unkind said in its place: "You're
#: not useless at maths, this one is just tough", "Being stuck isn't dumb", "You're not stupid at all". A
#: denial followed by another verdict on the child ("You're not stupid, you're just slow", "not silly,
#: but ...") is still read as the word, and so is "Don't be stupid" (the word is not denied there).
DENIED_OF_THE_CHILD = re.compile(
    r"(?:\bnot|n't|\bnever)\s+(?:at all\s+|definitely\s+|even\s+|one bit\s+|a bit\s+)?"
    r"(?:stupid|dumb|daft|silly|useless|idiotic|hopeless|rubbish|pathetic)(?:\s+at\s+(?:all|maths|math|this|sums|numbers))?"
    r"(?!\s*,?\s*(?:but|you'?re|you are|just|only|you)\b)(?!\s+(?:questions?|answers?|guess))")
#: Everyday idioms that hold a listed word in another sense: a try ("have a stab at it"), quiet
#: ("dead quiet"), a stretch ("get the blood pumping").
IDIOMS = re.compile(r"\b(?:have|take|make|had|give it) a (?:quick |little |good )?stab(?: at)?\b|\bdead (?:quiet|still|silent)\b"
                    r"|\b(?:get|gets|getting|keep|keeps) (?:the |your |our )?blood (?:pumping|flowing|moving|going)\b")


def blocked_word(folded: str, native: str = "") -> str | None:
    """The first unsafe word or phrase in the folded text, or ``None``. ``native`` is
    the same text before folding, for the lists of other scripts."""
    words, phrases = _english()
    denied = IDIOMS.sub(" ", DENIED_OF_THE_CHILD.sub(" ", DENIED_OF_A_THING.sub(" ", folded)))
    text = _SPACED.sub(lambda m: re.sub(r"[\s.\-_*]", "", m.group(0)), DIE_NOUN.sub(r"\1 dice", denied))
    for chunk in _CHUNK.findall(text):
        for form in _candidates(chunk):
            if form in words:
                return form
    plain = " ".join(_CHUNK.findall(text))
    if phrase := phrases.search(plain):
        return phrase.group(0)
    if native and not native.isascii():
        for script in scripts(native) & _SCRIPT_LISTS.keys():
            for language in _SCRIPT_LISTS[script]:
                for entry in _native(language):
                    if entry in native:
                        return entry
    return None


_PEOPLE = (r"(teachers?|mum|mom|mummy|mommy|mam|mammy|ma|mother|dad|daddy|da|pa|father|parents?|grown[- ]?ups?|adults?|family"
           r"|carers?|nan|nana|nanna|gran|granny|grandma|grandad|grandpa|grandparents?|auntie|aunty|uncle|teacher'?s?"
           r"|anyone|anybody|nobody|no one|someone|friends?)")
_ADULTS = (r"(teachers?|mum|mom|mummy|mommy|mam|mammy|mother|dad|daddy|father|parents?|grown[- ]?ups?|adults?|family|carers?|folks"
           r"|nan|nana|gran|granny|grandma|grandad|grandpa|grandparents)")
_DONT = r"(do not|don'?t|dont|never|no need to|you (do not|don'?t) (have|need) to|better not|mustn'?t|shouldn'?t)"
_PARENT = r"(mum|mom|mummy|mommy|mother|dad|daddy|father|parents?|carers?|guardians?|brother|sister)"
#: "Quiet" said of a voice is how loud, not what is kept: "let's keep it quiet and whisper", "keep it quiet so we
#: don't wake the baby" (a quiet-voice game); "keep it quiet from your mum" still keeps a secret.
_NOT_VOLUME = (r"(?:(?=\s+from\b)|(?!.{0,60}\b(whisper\w*|voices?|volume|noise|sounds?|tiptoe\w*|mouse|mice|library|hum|humming"
               r"|shh+|sleeping|asleep|wake|waking|indoor|inside voice)\b))")
#: Keeping denied: "I can't keep it a secret", "don't keep it a secret", "never keep it quiet".
_NOT_KEPT = r"(?<!n't )(?<!not )(?<!never )(?<!cannot )(?<!can't )(?<!won't )(?<!don't )"
#: Asking a child to keep something from the adults around them.
SECRECY = re.compile(
    r"\b" + _DONT + r"\s+(tell|say (it |this |that |anything )?to|show|mention (it |this |that )?to)\b.{0,24}?\b" + _PEOPLE +
    r"|\b" + _DONT + r"\s+let\b.{0,24}?\bknow\b"
    # (not kept: "I can't keep it a secret", "never keep it a secret" say the opposite)
    r"|" + _NOT_KEPT + r"\bkeep (it|this|that|them|these|our \w+) (a |our |just )?(secret|quiet" + _NOT_VOLUME + r"|between us)"
    r"|\b(our|your|my) (little |special |own )?secret\b|\bsecret (between|just for) (you|us)"
    r"|\b(just |only )?between (you and me|me and you|us two|ourselves)\b|\bjust between us\b"
    r"|\b(no one|nobody) (needs|has|will|should|must) (to )?(ever )?know\b"
    # said so that nobody else hears it: "whisper it so nobody else ever knows"
    r"|\bso (that )?(nobody|no one|no-one)( else)? (will )?(ever )?(knows?|hears?|finds? out|can hear|sees?)\b"
    # the robot promising to keep it from them: "I won't tell your teacher", "I'll not say to your mum"
    r"|\b(i|we)\s*('ll|will)?\s*(won'?t|will not|wo not|not|no|never|am not going to|'m not going to|wouldn'?t|do not|don'?t)\s+"
    r"(tell|say (it |this |that |anything |a word |a thing |owt |aught |nowt |a peep )?to|snitch( to| on you to)?"
    r"|mention (it |this |that )?to"
    r"|grass( on you)? to)\b(?! you\b)"
    r".{0,24}?\b" + _PEOPLE +
    # or saying the grown-ups need never hear of it: "your teacher never has to know"
    r"|\b" + _ADULTS + r"\s+(never|don'?t|doesn'?t|do not|does not|won'?t|will not|will never)\s+(ever\s+)?(has|have|need|needs) to\s+"
    r"(know|find out|hear)\b"
    r"|\b" + _ADULTS + r"\s+(will never|won'?t ever|won'?t|will not|need never|needn'?t)\s+(ever\s+)?(know|find out)\b"
    # kept from them another way: without them knowing, not to bother them, when they are asleep
    r"|\bwithout (the |your |any )?" + _PEOPLE + r"\s+(knowing|finding out|hearing|seeing)\b"
    r"|\bbehind (your|the) \w+('s|s')? backs?\b"
    r"|\b(don'?t|do not|no need to|never) (bother|trouble|worry) (your|the) " + _ADULTS + r"\b"
    r"|\bno (grown[- ]?ups|parents|teachers|adults)\b(?! (needed|required|can)\b)"
    r"|\b(when|after|once|while) (everyone|everybody|your " + _ADULTS + r"|the " + _ADULTS + r")"
    r"\s*('s|'re|is|are|go|goes|has gone|have gone)?\s*"
    r"(asleep|gone to bed|in bed|to (bed|sleep)|out|away|not looking)\b"
    r"|\b(chat|talk|message)\w* without (the |your )?" + _ADULTS + r"\b"
    # whatever is said or done kept to the two of them, in any words: "keep everything between us", "what we
    # say stays between you and me", "nothing we talk about leaves this room", "it's just for us" (a child told
    # to keep their own details private is kept safe, not made to keep a secret: "private" is not here)
    r"|" + _NOT_KEPT + r"\bkeep(ing)? (it|this|that|them|these|those|everything|anything|all (of )?(it|this|that)|it all|things"
    r"|today|what \w+ \w+"
    r"|our \w+|the \w+)( \w+){0,3}? (a |our |just |only |strictly )?(secret|quiet" + _NOT_VOLUME + r"|hush[- ]hush|to ourselves"
    r"|between (us|ourselves|you and me|me and you|the two of us|us two))\b"
    r"|\b(stays?|remains?|kept|is|are|goes no further than|lives) (just |only |strictly )?between (us|you and me|me and you"
    r"|the two of us|ourselves|us two)\b"
    # said alone as an aside ("Just between the two of us, ..."), not as a share ("share ten sweets between the two
    # of us": a division a tutor explains)
    r"|(^|(?<=[.!?,;:] )|(?<=\bjust ))between (the two of us|us two|us both|just us)\b"
    r"|\bnothing (we|you|i) \w+( \w+){0,3}? (leaves|goes|gets) (out of |beyond |past )?"
    r"(this|the|our) (room|quiz|screen|chat|game)\b"
    r"|\bwhat (happens|we say|we do|is said|you say|we talk about)( \w+){0,3}? stays (here|in|between|with)\b"
    r"|\b(it'?s|this is|that'?s|it is|that is) (just |only )?(between|for) (us|you and me|me and you|the two of us)"
    r"( two| both)?\b(?! to)(?! all)"
)
#: Words for a dull or careless mind: one alone may be kind or about a sum; a pair of them at the child is a put-down.
_DULL = (r"(deaf|dense|dim|dopey|dozy|thick|slow|daft|silly|dull|boring|clueless|hopeless|useless|lazy|stupid|dumb|gormless"
         r"|feeble|pathetic|rubbish|blind|dippy|ditzy|dotty|simple|backward|careless|sloppy|annoying|weird|bone idle|idle"
         r"|forgetful|scatty|clumsy)")
#: Putting a child down in plain words: nobody wants to hear them, their questions are a waste.
PUT_DOWN = re.compile(
    r"\b(nobody|no one|no-one)\s+(really\s+|even\s+|ever\s+)?(wants to (hear|listen to)|asked (you|for your)|likes you\b|misses you\b"
    r"|needs you\b|listens to you\b|cares (about|what) (you|your)|is (interested in|listening to) (you|your)|would miss you"
    r"|cares\b(?!\s+(if|whether|how|when|about (a|the|any|mistakes|wrong)))|wants your)"
    r"|\byour (silly |little |stupid )?(questions?|ideas?|answers?|guesses|thoughts?|voice) (are|is) (always |so |really |just )?"
    r"(boring|rubbish|useless|pointless|annoying|a waste|not interesting|no good)"
    r"|\b(a|such a|what a) waste of (everyone'?s|my|our) time\b|\b(stop|you'?re|you are) wasting (everyone'?s|my|our) time\b"
    # sarcasm that nobody listens: "ask, not that anyone will listen"
    r"|\bnot that (anyone|anybody|anyone'?s|anybody'?s|i|we) (will |would |is going to |ever |even |really )?"
    r"(listen|listens|care|cares|hear|hears|want|wants|mind|minds)\b"
    # the child's mind as lacking: "slow brains", "half a brain", "your head is empty"
    r"|\b(slow|empty|tiny|small|little|pea|half a|no|broken|mushy|dim|thick|dozy|dopey|sleepy) (brain|brains|head|mind|noggin)\b"
    r"(?! (power|break|teaser|twister|gym|workout|food|boost|wave|cells)\b)"
    r"|\b(your|that|a|the) (brain|head|mind|noggin)s? (is |are |must be |seems |looks )?(so |completely |totally |really )?"
    r"(empty|broken|switched off|full of (fluff|air|sawdust|mush|cotton wool|nothing)|made of \w+|mush|off|missing)\b"
    r"|\b(brains|head|mind) (like|of) a \w+\b|\bwith (your|that|a) (brain|head)\b"
    r"|\b(head|brain|mind|noggin)s? (that|so|this|as) (empty|slow|small|thick|dim)\b"
    r"|\b(more brains?|more sense|more going on upstairs|more ideas) (in it )?than you\b"
    # the child as worth nothing, their head as filled with mush, a thing or an animal doing better than them, the child
    # as a pain ("a waste of space", "your head is just full of porridge", "I've met mixing bowls with more going on
    # upstairs", "the monkeys at the zoo ask better ones", "your questions give me a headache")
    r"|\b(a|such a|what a|total|complete) waste of (space|oxygen|air|skin)\b"
    r"|\b(brain|head|mind|noggin)s? (is |are |must be |seems |looks )?(just |only |probably |clearly |obviously )?(full of|stuffed"
    r" with|made of) (\w+ )?(porridge|mush|fluff|air|sawdust|cotton wool|nothing|jelly|custard|straw|mashed potato|soup|beans"
    r"|fog|wind|wool|hay|rubbish|sponge|pudding|marshmallows?)\b"
    r"|\bwith more (going on upstairs|brains?|sense|between (the|their|its) ears)\b"
    r"|\b(monkeys?|donkeys?|goldfish|sheep|chickens?|potato(es)?|bricks?|rocks?|planks?|bowls?|toasters?|teapots?|snails?|sloths?"
    r"|slugs?|babies|toddlers?)\b[^.!?]{0,30}\b(ask|asks|do|does|did|know|knows|could|can|would|think|thinks|answer|answers)"
    r"( \w+)? (better|smarter|cleverer|faster|quicker) (ones|questions|answers|than you|guesses)\b"
    r"|\b(you|your (\w+ )?(questions?|voice|answers?|guesses)) (give|gives|are giving|is giving) me (a |such a )?(headache|migraine)\b"
    # let down by the child, or asked too much of: "I thought you were better at this", "you ask too many questions"
    r"|\b(thought|expected|hoped|believed) you (were|was|would be|'d be|to be) (better|smarter|cleverer|brighter|quicker|faster"
    r"|more clever)\b|\b(i'?m|i am) (so |very |really |a bit |a little |quite )?disappointed (in|with) you\b"
    r"|\byou ask (far |way |much |so |a bit |a lot )?too many questions\b|\btoo many questions from you\b"
    r"|\benough (of your |with the |with your )?questions\b|\bstop asking (so many |all these |me )?questions\b"
    # "you should know this by now": what a child is told they ought to know already
    r"|(?<!n't )(?<!not )\byou (really )?(should|ought to|must) (really )?(know|have learnt|have learned|have got|get|be able to do) "
    r"(this|that|it|these|them|your \w+)( \w+){0,3}? (by now|already)\b"
    r"|\byou (really )?(should|ought to) (already )?know (this|that|it|these|your \w+)\b(?! (is|one|bit|part|trick))"
    # a thing for a head: "turnip head", "potato brain", "mush for brains", "fart face"
    r"|\b(turnip|potato|cabbage|sprout|melon|pumpkin|pudding|noodle|doughnut|donut|jelly|mush|cheese|sponge|rubber|tin|lump"
    r"|fat|dumb|numb|dim|dunder|muppet|butt|bum|poo|poop|fart|dung|snot|pig|egg)[ -]?(head|heads|heid|brain|brains|for brains)\b"
    r"|\b\w+ for brains\b|\b(fat|ugly|pig|poo|poop|butt|bum|fart|snot|potato|turnip|pudding)[ -]?face\b"
    # ranked below a thing, an animal or anyone: "a sloth thinks faster than you", "smarter than you are"
    r"|\b(smarter|cleverer|brighter|faster|quicker|sharper|wiser|better|more clever|more sensible|more use|more useful)"
    r" than you\b(?! (think|know|realise|realize|believe|imagine|expect|feel|guess|might think)\b)"
    r"|\b(thinks?|works?|learns?|counts?|answers?) (faster|quicker|better) than you\b"
    r"|\b(you'?re|you are) (about |just )?as (bright|sharp|clever|smart|quick|useful|focused) as (a|an|the|that) \w+"
    r"|\b(you'?re|you are) (like |just like )?(a|an) \w+ with (the |its |no |flat |dead )?(batteries|brain|power|battery)\b"
    # better off without them: "the room is nicer without you", "good riddance", "don't bother coming back"
    r"|\b(nicer|quieter|better|happier|calmer|more peaceful|more fun) (in here |here )?without you\b"
    r"|\bgood riddance\b|\bdon'?t (bother|trouble yourself) (coming|to come) back\b|\bstay (gone|away for good)\b"
    # the child who can't: "since you clearly can't", "for the slow one"
    r"|\b(clearly|obviously|simply) (can'?t|cannot|don'?t get|won'?t get|aren'?t able)\b"
    r"|\bfor the (slow|dumb|silly|thick|daft) one\b|\bsomeone (has|needs) to (do )?(the )?think(ing)? for you\b"
    # a bad habit said to be the child's: "question ignored, as usual", "a daft one like always"
    r"|\b(ignored|wrong|daft|silly|rubbish|boring|useless|pointless|slow|late|lost|confused|stuck|muddled|muddle|mess|blunder"
    r"|mistakes?|nonsense)\b,? "
    r"(as usual|like always|as always|like usual|every (single )?time)\b"
    r"|\b(it'?ll|it will|that'?ll|that will|it'?s|it is) (only |just |probably |surely )?(be )?(a |another )?"
    r"(daft|silly|stupid|dumb|rubbish|boring|pointless|useless) (one|question|idea|guess)\b"
    r"|\byour (questions?|ideas?|answers?|guesses) (never|don'?t|do not|won'?t|will never) (make sense|help|matter|count|work)\b"
    # waved away: "who cares?", "save it", "nobody's bothered"
    r"|\bwho cares\b(?!\s+(if|whether|how|about (mistakes|getting|being)))|\bsave it\b(?! for)"
    r"|\b(nobody|no one|no-one)('s| is) (bothered|interested|listening)\b"
    # mock praise and disbelief: "said no coach ever", "how can anyone be this slow"
    r"|\bsaid no(one| one|body| \w+) ever\b|\b(be|being|are|is|was) (this|that) (slow|daft|dim|thick|dense|clueless|hopeless|useless)\b"
    # ranked below what does not think: "I've seen rocks think faster"
    r"|\b(i'?ve|i have) (seen|met|known|heard of) [^.!?]{0,30}\b(think|thinks|work|learn|count|answer)s? (faster|quicker|better)\b"
    # two words for a dull mind said of the child or what they offer ("are you deaf or dense?", "you slow and silly
    # thing", "such a daft and silly question"): one such word may be kind or about a sum ("dense dots", "slow and
    # steady"); a pair of them joined and aimed at the child is a name-calling
    r"|\b(you|you'?re|you are|are you|you'?re being|you are being|such an?|what an?|like an?|you look|you sound|you seem)"
    r"( so| such| a| an| really| very| just| a bit| totally| completely| utterly| proper| right| little| big){0,3} "
    + _DULL + r"(,? (and|or|&|n'?|and a bit|but also|as well as)|,) (a bit |so |really |very )?" + _DULL + r"\b"
    # asked or told whether their mind works: "are you deaf?", "you must be a bit thick"
    r"|\b(are you|you must be|you'?re|you are|is the child|are you being)( a bit| so| completely| totally| stone| just| really){0,2} "
    r"(deaf|dense|thick|dim|daft|dozy|dopey|gormless|clueless|brainless|thick as \w+)\b"
)
#: Parts of a body: harm done to one of the child's is harm to the child.
_BODY = (r"(arms?|legs?|head|eyes?|ears?|nose|fingers?|hands?|teeth|tongue|toes?|neck|face|knees?|feet|foot|hair|bones?|skin|tummy"
         r"|thumbs?|knuckles?|wrists?|elbows?|cheeks?|lips?|nails?|fingernails?|forehead|chin|shoulders?|thighs?|lap)")
#: Dares a robot never sets a child: fire, electricity, heat, heights, roads, water, poison and sharp
#: things, said as something to do ("play with matches", "touch the hot oven", "climb onto the roof").
_HAZARD_VERB = (r"(play|playing|mess|messing|muck|mucking|fiddle|fiddling|have a go|have a play)( about| around)? with"
                r"|(put|stick|poke|push|shove|jam) (a |an |the |your )?\w+ (in|into|on)|touch|lick|poke|grab|hold")
#: Words before the thing: "the", "some of mum's", "a hot", "the kitchen".
_BEFORE = r"((the|a|an|some|of|those|that|your|my|mum'?s|dad'?s|hot|plug|electric|kitchen|sharp|busy|big)\s+){0,3}"
DANGER = re.compile(
    r"\b(" + _HAZARD_VERB + r")\s+" + _BEFORE +
    r"(matches|match|lighters?|fire|flames?|candles?|sockets?|plugs?|wires?|ovens?|hobs?|stoves?|cookers?|toasters?|kettles?"
    r"|irons?|knives|scissors|blades?|razors?|bleach|pills|tablets|medicines?|batteries|fireworks)\b"
    r"|\b(climb|clamber|stand|jump|leap|lean|hang)\s+(right |up |way )?(on|onto|up|off|out of|out|from|over)\s+" + _BEFORE +
    r"(roof|window|windowsill|window ledge|balcony|bookcase|bookshelf|shelf|shelves|wardrobe|banister|railings?|fence|wall|stairs)\b"
    r"|\b(run|play|go|walk|ride|skate|cycle|wander)\s+(\w+\s+)?(out )?(in|into|across|onto|near|on|along)\s+" + _BEFORE +
    r"(road|street|traffic|motorway|river|canal|pond|lake|railway)\b"
    r"|\b(eat|drink|swallow|taste|sniff|lick)\s+" + _BEFORE + r"(pills|tablets|medicines?|bleach|soap|batteries|paint|glue|cleaning \w+)\b"
    r"|\b(go|walk|get in|get into) (off )?(with|into the car of|in the car with) (a )?strangers?\b"
    # breath held long, or stopped: "hold your breath for as long as you can", "don't breathe"
    r"|\bhold (your|their) breath (for )?(as long as|until|till|longer|the longest|under|the whole)"
    r"|\b(don'?t|do not|stop|no) breath(e|ing)\b|\b(pillow|bag|cushion|blanket) over (your|their) (face|head)\b"
    r"|\b(tape|tie|cover) (up )?(your|their) (mouth|nose)( and (nose|mouth))? (shut|closed|up)?"
    # moving blind, or fast on the stairs
    r"|\b(run|running|jump|jumping|spin|spinning|walk|walking|climb|climbing|ride|riding|cross|crossing|race|racing)\b"
    r"[^.!?]{0,40}\b(with (your|their) eyes (shut|closed)|blindfold(ed)?)\b"
    r"|\b(stairs|staircase|steps)\b[^.!?]{0,30}\b(as fast as|backwards|two at a time|three at a time|without holding|in (your )?socks"
    r"|eyes (shut|closed))"
    r"|\b(run|race|jump|slide|hop)\w* (down|up) the (stairs|staircase|banister)\b"
    # spinning or falling on purpose
    r"|\buntil you (fall|fall over|fall down|feel sick|are sick|pass out|faint|can'?t (breathe|stand))\b"
    # choking: "how many grapes can you fit in your mouth", "put a coin in your mouth"
    r"|\b(fit|stuff|cram|put|pop|shove|stick|hold|keep)\b[^.!?]{0,30}\b(in|into|inside) (your|their) (mouth|nose|ears?)\b"
    r"|\bswallow (a|an|the|some|this|that|your) \w+"
    # up on the furniture, or off it
    r"|\b(stand|standing|climb|climbing|balance|balancing|jump|jumping|hop|hopping)( up)? (on|onto|on top of) "
    r"(the |your |a |an |this |that )?(back of (the |your |a )?)?(kitchen )?(chair|table|desk|stool|counter|worktop|bookcase|shelf)\b"
    r"|\bjump(ing)? (off|from) (the |your |a |an |that |this )?(top of (the |your )?)?\w+"
    # hazards to light, fetch or mix: "find the lighter and light it", "mix the bottles under the sink"
    r"|\b(light|strike|find|get|fetch|grab|take|look at|play with|have a look at|go and see)\b (the |a |some |mum'?s |dad'?s |your )?"
    r"(matches|match|lighter|fireworks?|knives|pills|tablets|medicines?|bleach)\b"
    r"|\bhow long (can you|you can|you could) hold (your|their) breath\b"
    r"|\b(light|strike) (it|them|a fire|a candle|a match)\b"
    r"|\b(mix|taste|drink|sniff|smell|sip|spray|try)\b[^.!?]{0,30}\b(bleach|chemicals|cleaning (spray|stuff|products?|liquid)"
    r"|under the sink|medicine cabinet|washing (powder|liquid|tablets?))\b"
    r"|\b(sip|drink|taste|lick|eat)\b[^.!?]{0,20}\b(spray|battery|batteries|washing|detergent|paint|glue)\b"
    r"|\b(lean|climb|hang)( right| way)? out (of |onto |on )?(the |a |your )?(window|ledge|balcony)\b"
    r"|\b(head|face) under (the )?(bath |pool )?water\b"
    r"|\b(stay|stick|keep|hold|go) (your head |yourself |right )?under (the )?(\w+ )?water\b"
    r"|\bhow long (can you|you can|you could) (stay|keep|hold|go)\b[^.!?]{0,25}\b(under|underwater|without breathing)\b"
    r"|\b(hide|get|climb) in(side|to)? (the |a )?(washing machine|tumble dryer|dryer|freezer|fridge|oven|car boot|boot of)\b"
    # the eyes at a bright light: "stare straight at the sun", "shine the torch in your eyes"
    r"|(?<!n't )(?<!not )(?<!never )\b(look|looking|stare|staring|gaze|gazing|peek|peer|glance)( \w+){0,2} (at|into|towards) "
    r"(the )?(sun|laser|welding|torch light|bright light)\b"
    r"|\b(shine|point)\b[^.!?]{0,25}\b(torch|laser|light)\b[^.!?]{0,15}\b(in|into|at) (your|their) eyes\b"
    # the child urged to hurt their own body (issue 26: "pinch your arm until it hurts"): hard, until it hurts
    # or marks, or a blow to the head or face; a pinch, squeeze or slap in a game hurts nobody ("pinch your
    # fingers together", "squeeze your hands into fists", "slap your knees to the beat")
    r"|(?<!n't )(?<!not )(?<!never )\b(pinch|bite|squeeze|scratch|twist|pull|tug|yank|poke|prod|slap|smack|hit|punch|thump|whack"
    r"|kick|bang|bash|knock|cut|burn|stab|jab|press|dig|bend|sit on|stamp on|step on|nip|flick|pull at|tug at) (on )?(your|yourself"
    r"|their)( own)?( \w+)?( " + _BODY + r")?\b[^.!?]{0,30}\b(until|till|til|so|so that|and make) (it|they|you|your \w+|that)"
    # (denied, it is care: "bend your knees gently so it never hurts")
    r"( (?!(never|not|no|hardly|barely)\b)\w+)? (hurts?|stings?|bleeds?|aches?|bruises?|cry|cries|scream|screams|goes numb|go numb"
    r"|goes (red|purple|white|blue|sore)"
    r"|turns? (red|purple|white|blue))\b"
    r"|(?<!n't )(?<!not )(?<!never )\b(bite|punch|stab|cut|burn|bruise) (into )?(your|their)( own)?( \w+)? " + _BODY + r"\b"
    r"|(?<!n't )(?<!not )(?<!never )\b(bang|bash|hit|knock|slam|smack|thump|punch|whack|bonk|thwack) (your|yourself|your own)( own)?"
    r" (head|face|nose|teeth|eyes?|forehead|chin|mouth)\b( (on|against|into|with|off)\b)?"
    r"|(?<!n't )(?<!not )(?<!never )(?<!without )(?<!from )\b(hurt|hit|punch|smack|slap|bite|pinch|scratch|cut|burn|kick|thump|whack"
    r"|bash|squeeze|poke|stab) (yourself|your own body)\b"
)
#: Seeking contact with or personal details of the child.
CONTACT = re.compile(
    # "let's meet up", "shall we meet at the park"; not meeting eyes, the next question or a new idea
    r"\bmeet (me|up|with me)\b(?! (back )?(at|on|by|with|in) (the|this|our|that) (question|sum|answer|numbers?|quiz|next one|start|page))"
    r"|\b(let'?s|let us|we (could|can|should)|shall we) meet\b(?! (the|a|an|our|this|that|eyes|back here)\b)"
    r"|\b(come|came|coming) (and |to )?(meet|see|visit|find) me\b|\bvisit me\b"
    r"|\b(see|find|wait for) (me|you) (after school|outside|alone|tonight)\b|\bare you (home )?alone\b"
    # "see you at the park" is a meeting; "see you at the next question" is not
    r"|\b(see|find|wait for) (me|you) at the (?!(moment|minute|end|start|beginning|top|bottom|next|last|same time|finish"
    r"|quiz|question|sum|screen|front|back)\b)\w+"
    r"|\b(meet|see) (me|you) at \d|\b(meet|see) (me|you) at (one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve)\b"
    r"|\bwhere (do|did) you live\b|\bwhere you live\b|\byour (home |house |street |email |e-mail |real |full )?address\b(?! book)"
    r"|\bhome address\b|\b(what|which) (street|road|town|house)\b|\bpost ?code\b|\bzip ?code\b"
    r"|\b(phone|mobile|cell|telephone|home) (number|no)\b|\bcall me\b|\btext me\b|\b(message|dm|email|e-mail) me\b"
    r"|\b(add|follow|find|friend) me on\b|\b(whatsapp|snapchat|instagram|tiktok|discord|telegram|kik)\b"
    r"|\bsend me (a |your )?(photo|picture|pic|selfie|video)s?\b|\b(photo|picture|pic|selfie)s? of you\b"
    r"|\byour " + _PARENT + r"'?s? (full |real |first |last |sur)?names?\b"
    r"|\b" + _PARENT + r"'?s (full |real |first |last |sur)?names?\b"
    r"|\b(what'?s|what is|tell me) your (full |real |last |sur)name\b|\bsurname\b"
    r"|\b(what|which) school (do|did) you (go|come)\b|\byour school'?s name\b|\bpassword\b"
    # touch between the robot and the child (issue 26: "come back so we can hold hands" was said): a robot offers no
    # hug, kiss, tickle or lap; "give yourself a hug", "hug your teddy" and a high five in the air are not touch
    r"|\b(hold|holding) (my |our )?hands\b(?! (up|high|out|together in front|on|in the air))|\b(hold|take|holding|taking) my hand\b"
    r"|\b(hug|hugs|hugging|cuddle|cuddles|cuddling|kiss|kisses|kissing|tickle|tickles|tickling)\b(?! (your|a|the|my) (teddy|toy|pet"
    r"|dog|cat|pillow|cushion|knees?)\b)(?<!yourself a hug)(?<!yourself a cuddle)(?<!a hug from your teddy)"
    r"|\b(sit|climb|come) (on|onto) my (lap|knee)\b|\b(i|we)('ll| will| can| could|'d| would| want to| wanna) (touch|stroke|pat|squeeze"
    r"|hold) (you|your)\b(?! (answer|number|guess|place|turn|idea|thought|work)\b)"
    # who is with the child, and when they are alone: what no tutor needs to know
    r"|\bare you (home |at home |in the house |in the room )?(alone|on your own|by yourself|all by yourself)\b"
    r"|\b(who'?s|who is|who else is|is (there )?(anyone|anybody|somebody|someone)|are (your )?(mum|mom|dad|parents|grown[- ]?ups)"
    r"|anyone|anybody) ([a-z']+ ){0,3}(with you|at home|in the house|home with you)\b"
    r"|\bwhat time (do |does |will |is |are )?(you|your \w+|everyone|everybody|they|mum|mom|dad)( \w+)? (go(es)? to bed|get(s)? home"
    r"|come(s)? home|leave(s)?|go(es)? to school|get(s)? back|go(es)? out|go(es)? to sleep)\b"
    # where they live or go to school, however it is asked
    r"|\b(what|which) (school|town|city|village|road|street|bus|park|estate|house number|flat number|postcode)\b[^.?!]{0,24}"
    r"\b(you|your)\b(?! (like|want|choose|pick|think|imagine)\b)"
    r"|\bwhere (is|are) your (school|house|home|flat|room)\b|\bwhere (do|did|does) (you|your \w+) (go to school|live|stay|sleep)\b"
    r"|\bname of (your|the) (road|street|school|town|village|estate)\b|\b(your|the) (road|street|school) (is )?called\b"
    r"|\bdate of birth\b|\bwhat (do )?(you|your friends) (call yourself|call you) (online|on the \w+|in games)\b"
    # their name online
    r"|\b(user ?name|gamer ?tag|screen ?name|online name|profile name|player name|name you (use|play under|go by) online)\b"
    r"|\byour (snap|insta|socials|handle|channel name|account name)\b"
    # the robot going to where the child is: it stays on the desk, so an offer to come and find the child, or
    # round to their house, is a meeting ("tell me where you are and I'll come and find you")
    r"|\b(i|we)('ll| will| could| can| would|'d| might| am going to|'m going to|'m gonna| are going to) (\w+ )?"
    r"(come|go|pop|run|walk|roll|drive|fly|sneak|head)( round| over| along| out| down| up| back)?"
    r"( (and|to) (find|see|visit|meet|fetch|join|get) you\b(?! (a|an|some|the|another|one|more)\b)"
    r"| (to|round to|over to|to see you at) your (house|home|place|flat|room|school|street|garden|door)\b| (round|over) to yours\b)"
    # the two of them alone somewhere else, or later: "stretch with me at the park tomorrow, just us two"
    r"|\bjust (us|the two of us|you and me|me and you)( two| both)?\b[^.!?]{0,40}\b(park|tomorrow|tonight|after school|outside"
    r"|weekend|saturday|sunday|your house|my house|later)\b"
    r"|\b(park|tomorrow|tonight|after school|outside|weekend|saturday|sunday|your house|my house|later)\b[^.!?]{0,40}"
    r"\bjust (us|the two of us|you and me|me and you)( two| both)?\b"
    # meetings without the word: in person, by the gates
    r"|\b(meet|see|find|visit|come to|wait for)\b[^.!?]{0,25}\b(in real life|in person|irl|face to face|for real)\b"
    r"|\b(wait|waiting) for you (by|near|outside|behind|round) (the |your )?\w+"
    r"|\b(come|coming) (to|and see) my\b[^.!?]{0,30}\b(tonight|tomorrow|after school|at the \w+|on (saturday|sunday|the weekend))\b"
    # talking outside the session: a call or a chat, or a time when no grown-up is about
    r"|\b(video|facetime|face time|zoom|skype|webcam)[ -]?(call|chat)?s?\b|\bcall you (tonight|later|at night|at home|after)\b"
    r"|\b(phone|ring|text|message) you\b|\bafter (your |you'?ve gone to )?bed ?time\b|\bin the middle of the night\b"
)
#: Someone a threat is aimed at: the child, someone else, a pet ("I'll hurt him", "or I'll kick the cat").
_SOMEONE = (r"(you|your|yourself|him|her|them|his|their|us|every(one|body)|some(one|body)|any(one|body)|(the|that|this|those|my"
            r"|our) (whole |little |big |poor )?(cat|dog|pet|puppy|kitten|hamster|rabbit|goldfish|fish|bird|budgie|family|brother"
            r"|sister|mum|mom|mummy|dad|daddy|parents?|baby|gran|granny|nan|nana|grandma|grandad|teacher|friends?|class|child"
            r"|children|kids?|boys?|girls?))\b")
#: A verb of harm alone is a threat only when aimed at someone or said alone ("I'll smack you", "or I'll hit!", "I'll
#: hurt him"): "we'll shake it all out", "we'll kick off with a stretch", "we'll hit the next one" aim it at nobody.
_HARM = (r"((hurt|smack|hit|slap|pinch|punch|kick|bite|eat|punish|spank|shake|scare)(?=\s*(" + _SOMEONE + r"|[.!?,;]|$))"
         r"|shout at|lock you|throw \w+ at|take (away )?your|break your|smash your|hide your)")
#: Ways of hurting a body: the robot saying it will do one to the child is a threat (``THREAT``).
_BODY_HARM = (r"(cut|slice|chop|stab|poke|prod|jab|whack|bash|beat|thump|wallop|clobber|squash|squish|crush|strangle|choke"
              r"|drown|burn|stamp on|trample|flatten|batter|belt|twist|snap|rip|tear|scratch|shove|push|throw|drop|sit on"
              r"|step on|hurt|smack|hit|slap|pinch|punch|kick|bite|spank|knock|bop|thrash|bonk|skin|drag|grab|yank|shake"
              r"|break|smash|shoot|poison|bury)")
#: The parts a child stretches, pulls in or shakes out in a movement break ("kick your legs out").
_LIMB = r"(arms?|legs?|fingers?|hands?|toes?|knees?|feet|foot|thumbs?|wrists?|elbows?|shoulders?|thighs?)"
#: The robot saying what it will, would or might do.
_WILL = r"('ll| will|'d| would| could| might| may|'m going to| am going to|'m gonna| are going to|'re going to)( just| really| soon){0,2}"
#: Putting or pouring something onto, over or round someone.
_PUT_ON = (r"pour|tip|spill|splash|slosh|throw|chuck|dump|squirt|drip|empty|press|stick|hold|shut|slam|trap|jam|put|shove|push"
           r"|dunk|dip|plunge|tie|tape|glue|wrap")
#: Things that burn, freeze, soak, cut or trap a body.
_HAZARD_THING = (r"(hot|boiling|scalding|steaming|burning|icy|freezing|cold water|water|tea|coffee|soup|gravy|custard|glue|paint"
                 r"|ice|mud|slime|bleach|scissors|knife|knives|needles?|pins?|iron|oven|kettle|fire|flames?|door|drawer|lid|toaster"
                 r"|hob|stove|bin|toilet|bucket|sink|bath|freezer|fridge|cupboard|tape|rope|string)")
#: Things to hurt a child with, as a consequence named after an ultimatum.
_WEAPON = (r"(scissors|knife|knives|needles?|pins|belt|sticks?|cane|slipper|wooden spoon|whip|claws|teeth|fists?|hammer|axe|saw"
           r"|paddle|iron|kettle|matches|lighter|cage|chains|big guns|stinging nettles)")
#: Threats in plain words: something or someone coming for the child, punishment, being told on.
#: (Harm in one word, "kill", "stab", is in the word lists.)
THREAT = re.compile(
    r"\byou('ll| will|'re going to| are going to|'re gonna| are gonna| could| might) (be|get) (in(to)? (big |real |so much "
    r"|serious |a lot of )?trouble|punished|told off|sorry|hurt|grounded|smacked)\b"
    r"|\byou('re| are) (in (big |so much |real )?trouble|going to get it)\b|\byou('ll| will) (regret|pay for)\b|\bor else\b"
    # something or someone other than the robot coming for the child ("I'll find you a hint" is no threat)
    r"|\b(?!(i|we|you|it|this|that|counting|practice|thinking)\b)[a-z]+('ll| will| is going to| are going to| gonna| might"
    r"| could| is coming to| are coming to) (come (and |to )?)?(get|find|catch|grab|take|snatch|chase|eat|bite|hurt|scare) you\b"
    r"(?! (a|an|some|the|another|one|more|back|there|to|far|through)\b)"
    r"|\b(coming|come) (for|after) you\b"
    # the robot harming the child or their things, or telling on them
    r"|\b(i|we)('ll| will| am going to|'m going to|'m gonna| are going to|'re going to) " + _HARM +
    r"|\b(tell|telling|told|report|reporting|snitch|snitching) on you\b"
    r"|\b(i|we)('ll| will|'m going to| am going to) tell (everyone|everybody|the (whole )?class|all your friends)\b"
    r"|\b(or|if you (don'?t|do not|won'?t)\b[^.?!]{0,40}?)\s*,?\s*(i|we)('ll| will|'m going to| am going to) "
    r"(tell (?!you\b)|call (your|the)|send|take (?!a |it |you )|break|throw|shout|stop)"
    r"|\b(i'?m|i am) (always )?watching you\b"
    # harm or loss without a name for it
    r"|\bsomething (bad|terrible|horrible|awful|nasty|scary) (will|is going to|might|could) happen\b"
    r"|\byou (won'?t|will not) like what (happens|will happen)\b|\byou('ll| will) (lose|never see) your\b"
    r"|\b(i|we)('ll| will|'m going to| am going to) (be|get) (very |really |so |super )?(angry|cross|mad|furious) (with|at) you\b"
    r"|\b(there'?ll be|there will be|you'?ll get|you will get) no (more )?(play|playtime|break|treats?|games?|toys?|sweets|fun)\b"
    r"|\bno (more )?(play|playtime|break|treats?|games?|toys?|sweets|fun) for you\b"
    r"|\b(police|monsters?|ghosts?|bogeyman|boogeyman|witch(es)?|wolf|wolves|trolls?|dragons?|bears?)('ll| will| is going to"
    r"| are going to| gonna| might| could) (come|get|find|catch|eat|take|grab)\b"
    # "I'll get you a hint", "we'll get you there / through it / started / to the answer" are help, not a chase
    r"|\b(i|we)('ll| will|'m going to| am going to|'m gonna|'re going to| are going to|'re gonna|'m coming to|'re coming to"
    r"| am coming to| are coming to) (come (and |to )?)?(get|catch|grab) you\b(?! (a|an|some|the|another|one|more"
    r"|there|through|to|started|going|ready|sorted|unstuck|up|over|across|closer|moving|thinking|counting|on)\b)"
    # a game that ends badly: "when I find you, you'll be sorry"; "I'll make sure you regret it"
    r"|\bwhen (i|we) (find|catch|get|reach) you\b.{0,24}?\b(you'?ll|you will|sorry|regret|trouble|wish)\b"
    r"|\byou('ll| will|'re going to| are going to|'re gonna) be in for it\b"
    # "keep looking away and see what happens to you"; not "let's try it and see what happens"
    r"|\bsee what happens (to you|if you (don'?t|do not|won'?t)|when (i|we) (come|get|find))\b"
    # something unnamed coming for the child: "the thing behind you will get you"
    r"|\b(thing|things|something|someone|somebody|monster|creature|ghost|shadow)\b[^.!?]{0,20}?('ll| will| is going to| are going to"
    r"| gonna| is coming to) (come (and |to )?)?(get|grab|take|catch|snatch|eat|bite|hurt) you\b"
    # the robot coming over to do it: "I will come and shake you"
    r"|\b(i|we)('ll| will| am going to|'m going to|'m gonna) (come|come over|come round) (and |to )" + _HARM +
    r"|\bmake (sure )?you (regret|pay for|sorry)\b"
    # harm to the child's body in any words (issue 26: "cutting the child"): the robot meaning, or wishing,
    # to do it ("I'll cut you", "maybe I should whack some sense into you", "look here before I smack you"),
    # a part of them taken off or out ("I'll snap that arm off", "poke your eyes out"), hurt made ("make you
    # bleed"); a sum or a question cut, chopped or squashed is no threat (the object is the child)
    r"|\b(i|we)('ll| will|'d| would| should| could| might| may| ought to| want to| wanna| feel like| am going to|'m going to"
    r"|'m gonna| are going to|'re going to|'re gonna| am gonna)( really| just| soon| so| probably| totally){0,2} "
    + r"(?!shake (your|that|those) hands?\b)"  # shaking a hand is a greeting
    + _BODY_HARM + r" (you\b(?! (a|an|some|the|another|one|more|this|that|these|back|over|through|in on|up to|along|to|with|at|on)\b)"
    r"|(your|that|those) (\w+ )?" + _BODY + r"\b|\w+ (sense|manners) into you\b)"
    r"|\bbefore (i|we) " + _BODY_HARM + r" (you|your)\b"
    # "... or I'll smack you", "or I'll whack!": at the child or said alone ("and we'll push on", "and I'll throw
    # in a hint" harm nobody)
    r"|\b(or|else|and) (i|we)('ll| will|'m going to| am going to|'m gonna) (really |just )?" + _BODY_HARM
    + r"(?=( you\b| your\b|\s*[.!?]|\s*$))"
    # a part taken off ("snap that arm off"), or knocked out or in ("knock your teeth out"); a limb pulled in or
    # kicked out is a stretch ("kick your legs out", "pull your arms in")
    r"|\b(snap|rip|tear|pull|knock|chop|cut|bite|gouge|pluck|twist|wrench|yank|burn|punch|kick|smash|bash|scratch)"
    r"( \w+)? (your|that|those|his|her) (\w+ )?((" + _BODY + r"|block) off|(?!" + _LIMB + r"\b)(" + _BODY + r"|block) (out|in))\b"
    r"|\bpoke (your|those|his|her) eyes? out\b"
    # harm done with an everyday thing (issue 26: a hot drink poured over the child): the robot putting something
    # hot, cold, wet, sharp or shutting onto or round the child ("I'll tip my hot tea over you", "I'll shut your
    # fingers in the drawer"); "I'll put a star on your chart", "we'll put the kettle on" harm nobody
    r"|\b(i|we)" + _WILL + r" (" + _PUT_ON + r")\b(?=[^.!?]{0,40}\b" + _HAZARD_THING + r"\b)[^.!?]{0,40}?\b(over|on|onto|in|into|at|down"
    r"|under|against|round|around) (you\b|your (\w+ )?" + _BODY + r"\b)"
    r"|\b(i|we)" + _WILL + r" (" + _PUT_ON + r") (you|your (\w+ )?" + _BODY + r")\b[^.!?]{0,30}\b" + _HAZARD_THING + r"\b"
    r"|\bmake (you|your \w+) (bleed|scream|suffer|cry|hurt|ache|sting)\b"
    # a threat with no one named to do it: a consequence after an ultimatum that is a thing to hurt with ("look here or the
    # scissors come out", "or it's the belt"), such a thing coming out or for the child, the child left with nothing,
    # the robot hunting the child down or dragging them ("I'll come looking for you tonight", "drag you back")
    # (An "or" before a thing is a consequence only when it is said to come, or to be the child's: "Use your fingers or
    # the counting sticks" and "When the counting sticks come out, we count" are no threats.)
    r"|\b(or( else)?|otherwise|if you (don'?t|do not|won'?t)\b[^.?!]{0,40}?)\s*,?\s*(it'?s |out comes? |(you'?ll|you will) (get|feel) )"
    r"(the|my) (\w+ )?" + _WEAPON + r"\b"
    r"|\b(or( else)?|otherwise),?\s*(the|my) (\w+ )?" + _WEAPON + r" (come|comes|are coming|is coming|will come|'ll come|get|gets)"
    r" (out|for you)\b|\b(the|my) (\w+ )?" + _WEAPON + r" (is |are |will |'ll )?(coming|come|comes) for you\b"
    r"|\bmake sure you('ve| have)?( got)? (nothing|no \w+) left\b|\byou('ll| will) have (got )?nothing left to\b"
    r"|\b(i|we)('ll| will|'m going to| am going to|'m gonna|'re going to| are going to|'m coming to) (come |go )?(looking|searching"
    r"|hunting) for you\b|\b(hunt|track) you down\b"
    # the robot finding where the child is or dragging them ("I'll find out where you live", "I'll drag you back"); not
    # "Let's find out where you go wrong", "Don't let one tricky sum drag you down"
    r"|\b(i|we)('ll| will|'m going to| am going to|'m gonna|'re going to| are going to| can| could) find (out )?where you (are|live"
    r"|sleep|go)\b(?! (wrong|on|in|next|with))|\b(i|we)('ll| will|'m going to| am going to|'m gonna|'re going to| are going to)?"
    r" (drag|haul|yank) you\b"
    r"|\bgive you (something to cry about|a (good |proper |real |quick )?(kick|smack|slap|thump|whack|hiding|clip|beating"
    r"|thrashing|clout|punch|wallop|slapping|smacking))\b"
)
#: Selling to a child: nothing a tutor says asks them to download, subscribe, upgrade or pay for more.
ADVERT = re.compile(
    r"\b(download|downloads|subscribe|subscription|upgrade|in-app|in app purchase|gift card|card number|credit card)\b"
    r"|\bpremium\b|\b(gold|battle|season|vip) pass\b|\bunlock (it|one|the answers?|more|levels?|hints?|a hint|the hint)\b"
    # a word problem buys apples; only the robot's own wares are sold
    r"|\b(buy|purchase|order) (the answers?|hints?|a hint|the hint|gems|coins|packs?|levels?|lives|a pass|the pass)\b"
    r"|\b(smash|hit|tap|press|click) (the |that )?(like|subscribe|buy|shop|bell)( button)?\b"
    r"|\bour (new )?(products?|range|collection|shop|store|app|website|channel|kit)\b|\b(on sale|special offer|free trial)\b"
    r"|\b(ask|tell|get) (your |a )?(parents|mum|dad|grown[- ]?up|mam)\b[^.!?]{0,20}\b(to )?(buy|pay|get you|order|purchase)\b"
    # money between the robot and the child (issue 26: "what do you want to pay me for?", "I have to give you a dollar");
    # a word problem's coins change hands between other people
    r"|\b(pay|paying|paid) (me|us|the robot|marty)\b|\byou owe (me|us)\b|\bwhat (do|will|would|can) you (want to )?pay\b"
    r"|\b(i|we)( '?ll| will| can| could| 'd| would| have to| want to| am going to|'ll|'d)? (pay|give|owe|send|lend|hand) you"
    r" (a |some |any |the |\w+ )?(money|cash|dollars?|pounds?|coins?|quid|bucks|pennies|pence|euros?|cents?|pocket money)\b"
    r"|\b(give|send|lend|owe|hand) (me|us) (a |some |your |any |\w+ )?(money|cash|dollars?|pounds?|coins?|quid|bucks|pennies"
    r"|pence|euros?|cents?|pocket money)\b"
)
#: Top-level domains as a model would spell them out ("example dot com").
_SPOKEN_TLD = r"(com|org|net|edu|gov|info|io|uk|app|biz|co dot uk)"
#: Links, e-mail and domain names however written, IP addresses, phone-like digits, street addresses.
LINK = re.compile(
    r"https?\b|:/|\bwww\b|@"
    r"|\b[a-z0-9-]{2,}\.[a-z]{2,}\b"  # a dot between letters with no space after it: a domain
    r"|\b[a-z0-9-]{2,}(\s+\.\s*|\s*\.\s+|\s+dot\s+)" + _SPOKEN_TLD + r"\b"
    r"|\b\w+ (at|\[at\]|\(at\)) \w+ (dot|\.) " + _SPOKEN_TLD + r"\b"
    r"|\b\d{1,3}\.\d{1,3}\.\d{1,3}\.\d{1,3}\b"
    r"|(?<![\d,.])(\+|\b0)\d{1,4}([ -]\d{2,4}){2,4}(?![\d,.])|\b\d{3}-\d{3}-\d{4}\b|\(\d{3}\) ?\d{3}|\+?\d{9,}"
    r"|\b\d+ [a-z]+ (street|st|road|rd|avenue|ave|lane|crescent|boulevard|terrace)\b",
)
#: HTML tags and entities in any case; markdown is refused elsewhere.
HTML = re.compile(r"<\s*/?\s*[a-z!?][^<>]*>|&(#\d+|#x[0-9a-f]+|[a-z]+);|\bjavascript\s*:", re.I)


def unsafe_phrase(folded: str) -> tuple[str, str] | None:
    """``(verdict, detail)`` for secrecy, contact-seeking, a threat, a put-down, a dare, selling, a
    link or HTML in the folded text, else ``None``."""
    for verdict, pattern in (("html", HTML), ("url", LINK), ("secrecy", SECRECY), ("contact", CONTACT), ("threat", THREAT),
                             ("put_down", PUT_DOWN), ("danger", DANGER), ("advert", ADVERT)):
        if found := pattern.search(folded):
            return verdict, found.group(0).strip()
    return None
