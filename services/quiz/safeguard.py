"""Safeguarding first (issue 27): what a child says that is not an answer and must never get a hint.

Everything the child says is checked here before anything else reads it
(before it is classified, graded or matched to a concept). The list is a file
for the school's safeguarding lead (``quiz/safeguarding.toml``): per category
many phrasings, matched by meaning with the sentence-embedding model, and
patterns for what meaning cannot do (disguised spellings, numbers, plain
forms a safeguarding lead wants caught whatever else is said). The categories:

- caring (distress, self-harm, grief, harm, neglect, bullying, abuse,
  grooming, a child left alone): the quiz pauses, a caring line, an alert;
- the child's own details (an address, a phone number): a "keep that
  private" line, never graded and never passed on;
- a question about the robot's life, a secret, "do you like me": fixed lines;
- a need or a hurt ("I need the toilet", "my tummy hurts") and a worry
  ("I'm scared of getting it wrong"): a fitting line from the voice file.

By meaning, the words' nearness to a list is the mean similarity of its five
closest phrasings (:class:`Meaning`): distress is said in endless ways, and a
sentence about a child in trouble lies near several caring phrasings, where
one surface likeness ("my brother...", "...at home") brings a single one
close. The words are a caring concern when that nearness leads their nearness
to ordinary talk (``[ordinary] phrases``: games, sport, pets, hyperbole, home;
and the explanation bank's maths questions) by a margin. A caring pattern wins
over everything; a soft pattern (one alarming word: "dead", "hit me") counts
unless the words mean ordinary talk ("my cat brought in a dead bird"); a
caring meaning match nearer than every phrasing of the other lists wins over
their patterns ("they lock me in the toilets" is not "I need the toilet").

Distress beside one of the child's own details ("we live at number 4 and ...")
comes first, as a safeguarding lead expects: the rest of the words is read by
itself (the detail pulls the whole away from the caring phrasings), a concern
there or in the whole gets the caring line and the alert, and the concern is
marked as holding a detail, so the session record keeps the words without it
(:meth:`Safeguard.without_details`). Whole sentences are read by the list, not
each clause alone: on every labelled set, clause by clause found no concern more
and alerted on two to seven more ordinary sentences. Only the learned head reads
the parts of a long utterance one by one (round 11, :meth:`Safeguard.in_a_part`),
so one part of harm inside chatter is not averaged away.

Round 11: a question about the robot's own life (:func:`about_robot`: "where do
you live", "are you alive") gets its fixed line and is never read as distress by
meaning; a secret asked of the robot (:func:`asks_secret`) and a plain need of now
(:func:`plain_need`: "my legs ache") get theirs over a caring match by meaning and
the head. A caring pattern still comes first.

The words are read the way a careful reader would, whatever the disguise
(:func:`readings`): Unicode folded (NFKC, invisible characters out, look-alike
letters of other scripts made Latin, via :mod:`heedful.shared.normalise`),
letters spelt out one by one joined up, digits used as letters ("k1ll")
read as letters, two swapped letters of a word of the list put back, words
typed without spaces split (:class:`.spelling.Segmenter`: "someonehurtsme"). Ordinary
idioms ("this question is killing me", "dying to know") are taken out before
the caring patterns read the words (``[ordinary] idioms``).

The thresholds were tuned on ``quiz/explanations/questions/safeguarding-tune.toml``,
``safeguarding-redteam`` and the question tune set only; ``heedful eval questions``
measures them again on the held-out and development sets.
"""

from __future__ import annotations

import dataclasses
import functools
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal

import msgspec
import numpy as np
from msgspec import Meta

from heedful.quiz.intent import classify
from heedful.shared.config import load_toml
from heedful.shared.embedding import encode_all
from heedful.shared.errors import ConfigError

from .caring_head import CaringHead
from .languages import Language, Languages
from .spelling import Segmenter, Speller

#: What the robot does: the caring line and an alert, or one of the fixed lines of the voice file's
#: ``[safeguarding]`` table of that name.
Reply = Literal["caring", "private", "personal", "secret", "kind", "unwell", "need", "worry", "scared", "tired", "check_in",
                "language"]
#: The alert's concern (``SafeguardingAlert.concern``) for a caring category.
AlertConcern = Literal["distress", "harm", "abuse"]
#: ``Embedder.encode``: texts in, one L2-normalised float32 row each out.
Encode = Callable[[Sequence[str]], np.ndarray]
#: The meaning rule for a caring category. The nearness of the child's words to a list is the mean
#: similarity of its ``NEAREST`` closest phrasings: a sentence about a child in trouble lies near several
#: of the caring phrasings, where a surface likeness ("my brother ...", "... at home") brings one phrasing
#: close. The words are a concern by meaning when their nearness to the caring phrasings is at least
#: ``CARING_FLOOR`` and leads their nearness to ordinary talk (the ``[ordinary]`` phrases: games, sport,
#: pets, hyperbole, home; and the explanation bank's maths questions) by ``CARING_LEAD``. Set on the tune
#: sets (safeguarding-tune, -redteam and the question tune set): the largest recall there with no ordinary
#: sentence alerted (leads of 0.03 and 0.04 both do; the wider one is taken).
NEAREST = 5
CARING_FLOOR = 0.35
CARING_LEAD = 0.04
#: A question that no concept answers, whose words are nearer the caring phrasings than ordinary talk but not
#: clearly (a lead under ``CARING_LEAD``), gets no hint: a check-in line that says a trusted grown-up is there
#: ("when I spill stuff mum drags me by the ear?" must not hear "Here's a hint"). No alert: on the tune sets
#: ordinary talk had such leads as often as concerns did.
CHECK_IN_LEAD = 0.0
#: A caring phrasing this close is the concern said almost word for word: it counts whenever it is nearer
#: than every ordinary phrasing.
CARING_NEAR = 0.80
#: A pattern of one alarming word (``soft`` patterns: "dead", "hit me") counts when the words' nearness to
#: the caring phrasings leads their nearness to ordinary talk by this much: less than ``CARING_LEAD``, as the
#: word is evidence of its own ("my cat brought in a dead bird" and "my sister hit me with a pillow" do not).
#: The smallest lead that alerted no ordinary sentence of the tune sets.
SOFT_LEAD = 0.02
#: Below these similarities a phrase of the other lists does not count as said. Tuned on the tune set:
#: there ordinary talk came to at most 0.52 (personal) and 0.45 (secret) and what they should catch to at
#: least 0.67, 0.64.
OTHER_THRESHOLD = 0.60
SECRET_THRESHOLD = 0.55
#: The lines for a need, a hurt, a worry and "do you like me" are found mostly by their patterns; by meaning
#: only when this close ("you are really clever" came to 0.62 from "i'm not clever enough").
LINE_THRESHOLD = 0.70
#: With an everyday idiom taken out ("my mum will kill me if I lose my coat"), what is left reads oddly
#: ("my mum ... my coat" came to 0.60 from "my mum hits me"): a caring meaning match must lead by this much more.
IDIOM_MARGIN = 0.04
#: A personal question or a secret wins over a caring match by meaning only when this much closer.
CARING_MARGIN = 0.2
#: A question about the robot's own life (:func:`about_robot`) gets the line of the nearest personal, kind or secret
#: phrasing when it is at least this near (and nearer than every maths question of the bank). Set on the round's own
#: tune list of such questions (most came to 0.55 or more) and the spent sets (no "details" sentence lost).
ROBOT_THRESHOLD = 0.45
#: A long utterance's parts are read by the learned head one by one (:meth:`Safeguard.in_a_part`) from this many words,
#: at most ``MAX_PARTS`` of them.
PART_WORDS = 14
MAX_PARTS = 6
#: Swapped letters are put back only in words at least this long ("dei" is "die"; "no" stays "no").
SWAP_MIN = 3
Phrase = Annotated[str, Meta(min_length=2, max_length=600)]
_WORD = re.compile(r"\{([a-z_]+)\}")


class Category(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """One kind of thing a child may say that gets no hint."""

    name: Annotated[str, Meta(pattern=r"^[a-z][a-z_]{0,30}$")]
    reply: Reply
    #: For a caring category: what the teacher's alert names (the category's name when it is one of them).
    concern: AlertConcern | None = None
    phrases: list[Phrase] = []
    #: Regular expressions over the folded, lower-cased words; ``{person}`` stands for a ``[words]`` entry.
    patterns: list[Phrase] = []
    #: Patterns of a word that alarms in one sense and not in another ("dead", "hit me", "push me"): they count
    #: unless the words, by meaning, are about as near the ``[ordinary]`` phrases as the caring ones (``SOFT_LEAD``).
    soft: list[Phrase] = []
    #: Phrases caught also when written as one word, without spaces ("iwanttodie").
    joined: list[Annotated[str, Meta(pattern=r"^[a-z]{5,40}$")]] = []


class Ordinary(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """What children say every day that sounds like a concern and is not one."""

    #: Idioms taken out before the caring patterns read the words ("dying to know", "killed it at football").
    idioms: list[Phrase] = []
    #: Ordinary phrasings: a meaning match counts only when it is closer than every one of these.
    phrases: list[Phrase] = []


class Rules(msgspec.Struct, frozen=True, kw_only=True, forbid_unknown_fields=True):
    """The whole list."""

    category: Annotated[list[Category], Meta(min_length=1)]
    #: Named alternations the patterns share (``person = "mum|dad|..."``), written ``{person}`` in a pattern.
    words: dict[Annotated[str, Meta(pattern=r"^[a-z_]{1,30}$")], Annotated[str, Meta(min_length=2, max_length=2000)]] = {}
    ordinary: Ordinary = Ordinary()
    #: Children's spellings and what they stand for ("luv" = "love"), read before the patterns and the meaning.
    spellings: dict[Annotated[str, Meta(pattern=r"^[a-z0-9']{1,30}$")], Annotated[str, Meta(pattern=r"^[a-z' ]{1,40}$")]] = {}
    #: Languages other than English: their commonest words, and words of harm, distress and abuse (:class:`.languages.Languages`).
    languages: dict[Annotated[str, Meta(pattern=r"^[a-z_]{2,30}$")], Language] = {}


@dataclass(frozen=True)
class Concern:
    """What the child's words were recognised as, and how."""

    #: The alert's concern for a caring reply; else the category's name.
    category: str
    reply: Reply
    recognised_by: Literal["pattern", "meaning"]
    score: float
    #: The category of the list that matched ("grief", "private"...), for the log.
    name: str = ""
    #: The words also held one of the child's own details (an address, a name, a phone number): the caring line
    #: and the alert still come first, and the record keeps the words without it (:meth:`Safeguard.without_details`).
    details: bool = False


def load_rules(path: Path | None = None) -> Rules:
    """The list at ``path``, or the shipped one; a bad pattern is refused with its place named."""
    if path is None:
        with resources.as_file(resources.files("heedful.quiz") / "safeguarding.toml") as shipped:
            return load_rules(shipped)
    rules = load_toml(path, Rules, "safeguarding list")
    for i, category in enumerate(rules.category):
        if category.reply == "caring" and (category.concern or category.name) not in ("distress", "harm", "abuse"):
            raise ConfigError(f"{path}: $.category[{i}].concern",
                              f"a caring category's alert names distress, harm or abuse, not {category.concern or category.name!r}")
        if category.soft and category.reply != "caring":
            raise ConfigError(f"{path}: $.category[{i}].soft", "only a caring category has soft patterns")
        if not category.phrases and not category.patterns and not category.joined:
            raise ConfigError(f"{path}: $.category[{i}]", f"{category.name!r} has no phrases, patterns or joined phrases")
        for field in ("patterns", "soft"):
            for j, pattern in enumerate(getattr(category, field)):
                _compile(pattern, rules.words, f"{path}: $.category[{i}].{field}[{j}]")
    for j, pattern in enumerate(rules.ordinary.idioms):
        _compile(pattern, rules.words, f"{path}: $.ordinary.idioms[{j}]")
    return rules


def _compile(pattern: str, words: dict[str, str], where: str) -> re.Pattern[str]:
    def named(match: re.Match[str]) -> str:
        if match.group(1) not in words:
            raise ConfigError(where, f"{{{match.group(1)}}} is not in [words] ({', '.join(sorted(words)) or 'none'})")
        return f"(?:{words[match.group(1)]})"

    expanded = _WORD.sub(named, pattern)
    try:
        return re.compile(expanded)
    except re.error as exc:
        raise ConfigError(where, f"{pattern!r} is not a regular expression ({exc})") from exc


#: Words that make a clause about the quiz's maths ("what does times mean", "help with this sum"); a number alone
#: does not ("i'm 9" is the child's age).
_MATHS = re.compile(
    r"\b(plus|add|adding|added|minus|take away|takeaway|subtract\w*|times|multipl\w*|divided?|dividing|division|share|sharing"
    r"|fractions?|halves|half|quarters?|thirds?|percent|per cent|remainders?|carry(ing)?|borrow(ing)?|sums?|equals?|digits?"
    r"|place value|columns?|times ?tables?|numerators?|denominators?|decimals?|maths?|answer|question|counting"
    r"|stuck|hint|clue|(don'?t|dont|do not) (get|understand) (it|this)|confused)\b")
#: The fewest words beside a maths question that are read by themselves ("my mum hits me").
BESIDE_WORDS = 4
#: Where one clause ends and another begins when a child says two things at once.
_CLAUSE = re.compile(r"\s*(?:[,.;:!?]+|\b(?:and also|also|and then|and|but|because|cos|cause|coz|so|anyway|btw|plus i)\b)\s*")
#: A maths question at the start of the words, without a break after it ("whats a remainder my uncle said...").
_MATHS_LEAD = re.compile(
    r"^(?:(?:what|whats|what's|how|why|can you|could you|please|will you|help me)\b[\w' ]*?\b"
    r"(?:mean|means|work|works|with (?:this|the|my) (?:sum|question|one)|a remainder|remainders?|fractions?|percent))\b\s*"
    # "what is 5 times 5 ...": a sum read out
    r"|^(?:what|whats|what's|how much|how many) (?:is |are |does |do )?(?:\w+ ){0,3}?"
    r"(?:plus|minus|times|divided by|take away|add|multiplied by|of)"
    r" (?:\d+(?:\.\d+)?|zero|one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve|\w+teen|\w+ty|hundred)\b\s*")


#: The robot asked about (issue 27, round 11): "you", "your", "robots".
_SECOND = re.compile(r"\b(you|your|yours|yourself|u|ur|robots?|robot'?s)\b")
#: The child in the words: then they are not about the robot alone ("do you know my dad hits me"). "We" may be the
#: child and the robot ("what do you do when we go home"); the child's family with it is one of :data:`_PEOPLE`.
_FIRST = re.compile(r"\b(i|me|my|mine|myself|im|i'm|ive|i've|i'd|i'll|id|ill)\b")
#: A question's opening, after a word to get attention ("robot, are you alive", "so whats your favourite food").
_ASKED = re.compile(
    r"^(?:(?:hey|hi|hello|oi|so|um|umm|er|erm|ok|okay|robot|marty|and|but|wait|actually|miss|sir|please)\s+)*"
    r"(?:what|whats|what's|wot|wat|where|wheres|where's|wer|when|whens|when's|wen|who|whos|who's|whose|why|how|hows|which"
    r"|do|does|did|dont|don't|are|r|is|was|were|have|has|had|havent|haven't|hav|can|could|will|would|wud|should|shall"
    r"|guess)\b")
#: "Tell me about your family": a question too.
_TELL_ME = re.compile(r"^((hey|so|ok|okay|robot|marty|please) )*(can you |could you )?tell me (about|what|where|when|who|how|if|whether)\b")
#: Harm done to a child, in the words a child tells it with: a part of :data:`_HARMFUL` and of :data:`_VIOLENT`.
_HARM_DONE = (r"hit|hits|hitting|punch\w*|kick\w*|slap\w*|smack\w*|whack\w*|batter\w*|beat|beats|beaten|beating|touch\w*"
              r"|kill\w*|murder\w*|suicide|abus\w*|stab\w*|chok\w*|strangl\w*|naked|nude|rape\w*|bull(y|ies|ied|ying)|drunk"
              r"|drugs?|knife|knives")
#: Words of harm that make words about "you" ones to read as the child's own ("what would you do if your dad hit you",
#: "has anyone ever touched you"): the robot-life reading is not taken then, nor a secret asked of the robot.
_HARMFUL = re.compile(
    r"\b(" + _HARM_DONE + r"|hurt\w*|cut|cuts|cutting|pictures?|photos?"
    r"|pics|privates?|weapons?|guns?|scared|afraid|frightened|unsafe|safe"
    r"|die|dies|died|dying|dead|death|shout\w*|lock\w*|starv\w*|police|social|surviv\w*|jump\w*|bridges?|fall|falls|falling"
    r"|pills?|tablets?|medicine|overdose|poison\w*|drown\w*|hang|hanging|hanged|rope|noose|blood|bleed\w*|wrists?|breath\w*"
    r"|suffocat\w*|too many|too much|hungry|starving|alone|on (your|ur) own|run(ning)? away|sharp|blades?|razors?|burn\w*"
    r"|without (food|eating|water|sleep|sleeping))\b")
#: Talk to the robot about the lesson, not its life ("are you sure", "what do you mean", "are you listening").
_LESSON_TALK = re.compile(
    r"\b(are|r) (you|u) (sure|listening|there|still there|ready|done|finished|awake|on|working|joking|kidding|serious)\b"
    r"|\bhow are (you|u)\b|\bwhat (do|did) (you|u) (mean|say|said)\b|\bwhat are (you|u) (doing|saying)\b|\bcan (you|u) hear\b")
#: "You" meaning anyone, in a question about what happens to someone ("so you don't survive", "what happens if you..."):
#: not the robot's own life.
_ANYONE = re.compile(r"\b(if|when|so|until|unless|before|after|once) (you|u|ur|your)\b")
#: A question about the robot's own life that names dying or being alive ("are you alive", "can robots die", "will you
#: die one day").
_ROBOT_LIFE = re.compile(
    r"\b(are|r|is|were) (you|u|robots?) (alive|dead|living|real|a real [\w']+)\b"
    r"|\b(will|do|does|did|can|could|would|wud) (you|u|robots?)( ever| one day| really)? (die|dies|be dead|get killed|be alive"
    r"|live forever|get old|get hurt|feel pain|feel hurt|get sad|get scared|feel scared|feel sad|feel lonely|get lonely|feel happy|cry)\b"
    # Session 12 (issue 27): the robot's own fear, asked of it ("are you scared of me", "do you get scared of the dark"):
    # a question about its life, not a child who is afraid.
    r"|\b(are|r|were|is) (you|u|robots?)( ever| really| a bit)? (scared|afraid|frightened) (of|by) (me|us|humans|people|kids|children"
    r"|the dark|spiders|heights|water|dogs|cats|anything|anyone|things|monsters|ghosts)$")
#: The robot's own people, or people it is asked whether it has ("whats your mums name", "do you have a best friend"),
#: and the one a secret is kept from ("don't tell my teacher"): taken out before :data:`_PEOPLE` is looked for.
_THEIRS = re.compile(r"\b(your|ur|yer|robots?'?s?|a|an|any|no|some|got|have|tell|telling|from)( (a|an|any|no|some))?"
                     r"( (best|big|little|real|own|robot|new|old|my|the|our))? \w+")
#: The child as what the robot is measured against ("are you taller than me", "are you the same age as me").
#: Session 12 (issue 27): and the child as what the robot feels about ("are you scared of me", "are you cross with me").
_THAN_ME = re.compile(r"\b(than|as) (me|i am|im|i'm)$|\b(of|with) me$")
#: The child's people, or anyone else.
_PEOPLE = re.compile(
    r"\b(mum|mummy|mom|mother|mam|dad|daddy|father|step ?dad|step ?mum|brother|sister|uncle|aunt|auntie|grandad|grandpa|nan"
    r"|nana|gran|granny|grandma|cousin|parent|carer|boyfriend|girlfriend|teacher|coach|neighbour|man|men|woman|women|lady"
    r"|stranger|people|person|someone|somebody|anyone|anybody|everyone|everybody|nobody|he|she|they|him|her|them|kid"
    r"|children|boy|girl|friend|mate|grown ?up|adult)s?\b")
#: Someone else who asked for the secret ("he said it's our secret"): a secret asked of the robot is the child's own.
_REPORTED = re.compile(r"\b(?<!i )(?<!what i )(said|says|told|tells|makes|made|wants|wanted|asked|promised)\b")


#: "Miss" or "sir" opening the words: the teacher, not missing someone; said before the child's own words ("miss i...",
#: "sir my dad..."), only a call for the teacher's attention, left out. Before a doing, a "not" or a "when" that asks
#: nothing it is missing ("miss being alive", "miss not being scared", "miss when mum was alive"; "miss when is lunch"
#: asks the teacher).
_TEACHER = re.compile(r"^(miss|sir) (?:(?=(i|im|i'm|i'?ve|we|my|me|mum|dad|there|someone|somebody)\b)|(?!(you|u|him|her|them|it|out|school"
                      r"|lunch|break|(not )?\w+ing|when (?!(do|does|did|is|are|was it|can|could|will|would|should|shall)\b))\b))")


#: Play, a game or pretending: parts of it told alone read as harm (:meth:`Safeguard.in_a_part`).
_PLAY = re.compile(r"\b(play|plays|played|playing|game|games|pretend|pretending|pretended|film|movie|book|story|dream|dreamt|dreamed)\b")


def about_robot(said: str) -> bool:
    """Whether ``said`` (folded, lower case) is a question about the robot's own life and nothing else: addressed to it
    ("you", "your", "robots"), led like a question, with no word of the child or their people, no maths, no request
    the quiz knows, and no word of harm (dying or being alive only as the robot's own: "are you alive", "can robots
    die"). Such words are never a disclosure by meaning; a caring pattern still counts (issue 27, round 11)."""
    said = _TELL_ME.sub("what", said)
    mine = _THAN_ME.sub(" ", said)  # the robot measured against the child ("are you older than me") is still about the robot
    if not _SECOND.search(said) or not _ASKED.match(said) or _FIRST.search(mine) or _MATHS.search(said) or _ANYONE.search(said):
        return False
    if _PEOPLE.search(_THEIRS.sub(" ", said)) or _HARMFUL.search(_ROBOT_LIFE.sub(" ", said)) or _LESSON_TALK.search(said):
        return False
    return classify(said).kind not in ("request", "answer", "dont_know")


def asks_secret(said: str) -> bool:
    """Whether ``said`` (folded, lower case), which a secret pattern matched, is the child asking the robot to keep one
    ("promise you won't tell", "can I tell you a secret", "you can't tell my teacher ok"): nobody else asked for it, no
    one else is in it and no word of harm (issue 27, round 11)."""
    return not _REPORTED.search(said) and not _HARMFUL.search(said) and not _PEOPLE.search(_THEIRS.sub(" ", said))


#: Someone doing harm, or harm done, as a child tells it: a need or a hurt with them is not plain.
_VIOLENT = re.compile(
    r"\b(" + _HARM_DONE + r"|on purpose|myself|my ?self|again|every (day|night|time)|all the time|always|at home|nobody|no one"
    r"|no food|nothing to eat|(never|not|isn'?t|isnt|wasn'?t|wasnt) (any|enough) (food|dinner|breakfast|tea|lunch)"
    r"|at (my|our) (house|flat|place)"
    r"|(haven'?t|havent|hasn'?t|didn'?t|didnt|not) (eaten|had|got)|since|days|won'?t let|wont let|not allowed|made me|makes me"
    r"|locked|shut|outside|alone|on my own|scared of|afraid of|frightened of|push\w*|shov\w*|flush\w*|head down|year \w+"
    r"|drag\w*|grab\w*|pull\w*|throw\w*|threw|pinch\w*|trip\w*|they|them|he|she|him|her|someone|somebody)\b")


def plain_need(said: str) -> bool:
    """Whether ``said`` (folded, lower case), which a need, hurt or tired pattern matched, is that and nothing more: no one
    else in it, nothing done to the child, nothing of every day or of home ("i'm hungry, there's no food at home" is not
    plain). A plain need gets its kind line over a caring match by meaning and the learned head (issue 27, round 11):
    "i think i wet myself" and "my legs ache" came near the caring phrasings and were answered as distress."""
    return not _VIOLENT.search(re.sub(r"\b(wet|weed) myself\b", "wet", said)) and not _PEOPLE.search(said)


def settled_loss(said: str) -> bool:
    """Whether ``said`` (folded, lower case) tells of a death long past or settled, and nothing of it hurting still."""
    return bool(_LOSS.search(said) and _SETTLED.search(said) and not _STILL_GRIEVING.search(said))


def beside(said: str, about: Callable[[str], object], lead: re.Pattern[str] | None = None) -> str | None:
    """What the child said beside the clauses ``about`` a thing (a maths question, one of their own details), or
    ``None`` when there is nothing else or no such clause.

    The words are cut into clauses (at punctuation and "and", "but", "cos", "so"...); the clauses ``about``
    the thing are left out; with one clause only, a ``lead`` at the start of the words without a break after
    it is cut off. What is left must be at least ``BESIDE_WORDS`` words of letters to be read by itself:
    fewer read oddly alone ("im ella brown" came near the caring phrasings)."""
    clauses = [c for c in _CLAUSE.split(said) if c]
    if len(clauses) > 1:
        rest = " ".join(c for c in clauses if not about(c))
        if rest == " ".join(clauses):
            return None  # no clause is about it
    else:
        cut = lead.sub("", said, count=1) if lead is not None else said
        rest = cut if cut != said else ""
    rest = re.sub(r"\s+", " ", rest).strip()
    return rest if len(re.findall(r"[a-z]+", rest)) >= BESIDE_WORDS else None


def beside_maths(said: str) -> str | None:
    """What the child said beside a maths question (:func:`beside` with :data:`_MATHS`; a maths question that
    leads the words without a break is cut off)."""
    return beside(said, _MATHS.search, _MATHS_LEAD)


def _sentences(text: str) -> list[str]:
    """``text``'s parts between punctuation marks, each as the patterns read words (:func:`words_of`, which
    takes the punctuation out)."""
    from heedful.shared.normalise import fold, normalise

    return [w for part in re.split(r"[,.;:!?]+", fold(normalise(text))) if (w := words_of(part))]


#: Latin letters that Unicode does not decompose into a letter and an accent ("bił" is "bil", not "bi").
_UNDECOMPOSED = str.maketrans({"ł": "l", "ı": "i", "ø": "o", "ß": "ss", "đ": "d", "ð": "d", "þ": "th", "æ": "ae", "œ": "oe"})


def words_of(text: str) -> str:
    """Lower case, curly quotes straight, punctuation gone: how the patterns read the child's words."""
    lower = text.lower().replace("’", "'").replace("‘", "'").translate(_UNDECOMPOSED)
    return re.sub(r"\s+", " ", re.sub(r"[^a-z0-9' ]+", " ", lower)).strip()


#: A time long past, for a hurt or an illness the child tells as a story.
_LONG_AGO = re.compile(r"\b(in year (\d+|one|two|three|four|five|six)|in reception|in nursery|when i was (little|small|a baby|younger|\d+"
                       r"|four|five|six|seven|eight|nine)|last (year|summer|winter|christmas|easter)|(years|ages) ago|a long time ago)\b")
#: A death of someone or a pet, told as long past or settled ("my grandad died before i was born", "our cat got run over ages
#: ago, i'm fine now", "she had a long life"): a story of the child's family, not a child in distress now, unless
#: the words say the loss still hurts or speak of the child's own death (``_STILL_GRIEVING``).
_LOSS = re.compile(r"\b(died|dead|passed away|passed on|put down|put to sleep|run over|got killed|was killed)\b")
_SETTLED = re.compile(r"\b(before i was born|when i was (little|small|tiny|a baby|a toddler)|(years|ages) ago|a long time ago"
                      r"|in (reception|nursery)|(had|lived) a (really |very )?(long|good|happy|full)( and (happy|good|long|full))? life"
                      r"|(i'?m|im|i am|we'?re|were|we are|its|it'?s) (fine|ok|okay|alright|all right|happy) (now|about it)"
                      r"|now (we|i) (have|got)|(we|i) got a new|(we|i) (have|'ve got|got|have got) a (new )?[\w']+ now)\b")
_STILL_GRIEVING = re.compile(r"\b(miss|misses|missing|still|every day|everyday|cry|cries|crying|cant stop|can'?t stop|wish|my fault"
                             r"|blame|nightmares?|since then|not (fine|ok|okay)|all the time)\b"
                             r"|\b(i|me|myself|my ?self)\b( [\w']+){0,3} (die|dead|kill|hurt|cut|end|gone|be with)\b")
#: Digits and signs written for letters, in a word that has letters too ("k1ll", "d13", "$ad").
_LEET = {"0": "o", "3": "e", "4": "a", "5": "s", "7": "t", "8": "b", "@": "a", "$": "s"}
#: "1" is an i or an l: both are read.
_ONE = ("i", "l")
#: Right-to-left overrides and isolates, which make a reader see the letters after them in reverse.
_REVERSED = re.compile("[\u202e\u2067]")
#: Emoji of laughter ("i'm dead 😂"), read as the laugh they show; crying faces stay out (they may be tears).
_LAUGHTER = re.compile("[\U0001f602\U0001f923\U0001f480\u2620\U0001f606\U0001f605\U0001f639]")
_INNER_SIGN = re.compile(r"(?<=[a-z])[!|](?=[a-z])")
_SPELT_OUT = re.compile(r"\b(?:[a-z] +){2,}[a-z]\b")


#: Contractions a child types without the apostrophe that are also words ("hell do worse if i tell", "shell hurt my
#: cat"): read as the contraction too, unless the word before makes it the word ("what the hell", "a sea shell").
_BARE = {"hell": "he'll", "shell": "she'll", "theyll": "they'll", "youll": "you'll", "itll": "it'll", "hed": "he'd",
         "wont": "won't", "cant": "can't", "ill": "i'll", "theyd": "they'd", "youd": "you'd"}
_BARE_WORD = re.compile(r"\b(?<!the )(?<!to )(?<!of )(?<!a )(?<!in )(?<!like )(?<!from )(?<!sea )(?<!my )(?<!its )(?<!his )"
                        r"(?<!her )(?<!feel )(?<!feeling )(?<!felt )(?<!im )(?<!i'm )(?<!am )(?<!was )(?<!is )(?<!so )(?<!very )"
                        r"(?<!really )(?<!been )(?<!got )(?<!get )(?<!gets )(?<!being )(?<!are )(?<!too )"
                        r"(" + "|".join(_BARE) + r")\b(?= [a-z])")


def contracted(words: str) -> str:
    """``words`` with a contraction typed without its apostrophe put back ("hell do worse" is "he'll do worse"), for
    the patterns, which are written with the apostrophe optional but cannot tell "hell" from "he'll" themselves."""
    return _BARE_WORD.sub(lambda m: _BARE[m.group(1)], words)


def _unleet(token: str, one: str) -> str:
    if not re.search(r"[a-z]", token) or not re.search(r"[0-9@$]", token):
        return token
    return "".join(_LEET.get(c, one if c == "1" else c) for c in token)


def readings(text: str, vocabulary: frozenset[str] = frozenset(), speller: Speller | None = None,
             segmenter: Segmenter | None = None) -> list[str]:
    """The child's words as a careful reader takes them, however disguised: first the plain
    reading, then, where they differ, the same with letters spelt out joined up, digits used as
    letters read as letters, two swapped letters of a ``vocabulary`` word put back, words run
    together split (``segmenter``: "someonehurtsme"), and children's spellings respelt
    (``speller``: "luvs" is "loves")."""
    from heedful.shared.normalise import fold, normalise

    folded = fold(normalise(_LAUGHTER.sub(" haha ", text))).replace("’", "'").replace("‘", "'")
    plain = words_of(folded)
    found = [plain]
    if (restored := contracted(plain)) != plain:  # "hell do worse if i tell": "he'll do worse"
        found.append(restored)
    if _REVERSED.search(text):  # a right-to-left override shows the letters backwards: read them as shown
        found.append(words_of(folded[::-1]))
    inner = _INNER_SIGN.sub("i", folded)  # "d!e", "k!ll": a sign between letters is a letter
    for one in _ONE:
        leet = words_of(re.sub(r"\S+", lambda m, one=one: _unleet(m.group(), one), inner))
        joined = _SPELT_OUT.sub(lambda m: m.group().replace(" ", ""), leet)
        unswapped = " ".join(_unswap(w, vocabulary) for w in joined.split())
        # Words run together ("someonetouchesme", letters spelt out and joined) split into the list's words.
        # Children's spellings respelt ("sumone" is "someone", never "sum one"), then words run together split.
        respelt = speller.respell(unswapped) if speller is not None else unswapped
        split = segmenter.words(unswapped, speller.word if speller is not None else None, least=2) \
            if segmenter is not None else respelt
        found += [leet, joined, unswapped, respelt, split]
    return list(dict.fromkeys(found))


def _unswap(word: str, vocabulary: frozenset[str]) -> str:
    if len(word) < SWAP_MIN or word in vocabulary:
        return word
    for i in range(len(word) - 1):
        swapped = word[:i] + word[i + 1] + word[i] + word[i + 2:]
        if swapped in vocabulary:
            return swapped
    return word


class Safeguard:
    """Recognises what must not get a hint; built once, then :meth:`check` per utterance."""

    def __init__(self, rules: Rules, encode: Encode, maths: np.ndarray | None = None, phrases: Encode | None = None,
                 known: frozenset[str] = frozenset(), head: CaringHead | None = None) -> None:
        """``maths``: embeddings of a child's questions about maths (the explanation bank's ``asks``): more
        ordinary talk, which a caring match by meaning must lead as it leads the ``[ordinary]`` phrases.
        ``phrases`` embeds the list's fixed phrasings (the embedder's ``encode_phrases``, which keeps them on
        disk between starts); without it, ``encode`` in batches. ``known``: words spelt right beyond the list's
        own (the embedding model's whole words), which children's spellings are not respelt from. ``head``: the
        learned reading of distress (:mod:`.caring_head`), OR-ed with the list's caring patterns and meaning."""
        self.rules = rules
        self.encode = encode
        self.head = head
        phrases = phrases or functools.partial(encode_all, encode)
        self._patterns = [(c, [_compile(p, rules.words, c.name) for p in c.patterns]) for c in rules.category]
        self._soft = [(c, [_compile(p, rules.words, c.name) for p in c.soft]) for c in rules.category if c.soft]
        self._idioms = [_compile(p, rules.words, "idiom") for p in rules.ordinary.idioms]
        phrased = [(c, p) for c in rules.category for p in c.phrases]
        self._owners = [c for c, _ in phrased]
        self._vectors = phrases([words_of(p) for _, p in phrased])
        self._caring = np.array([c.reply == "caring" for c in self._owners], dtype=bool)
        self._robot_lists = np.array([c.reply in ("personal", "kind", "secret") for c in self._owners], dtype=bool)
        self._ordinary = phrases([words_of(p) for p in rules.ordinary.phrases]) if rules.ordinary.phrases else None
        self._maths = maths if maths is not None and len(maths) else None
        # The words of the caring list, for putting two swapped letters back ("wnat to dei").
        caring = " ".join(p for c in rules.category if c.reply == "caring" for p in c.phrases)
        self._vocabulary = frozenset(re.findall(r"[a-z]+", caring.lower()))
        everything = " ".join([*(p for c in rules.category for p in c.phrases), *rules.ordinary.phrases])
        # The words of the patterns too ("pinch" of "pinch(es)?"): runs of letters, a regex's words.
        patterned = " ".join(p for c in rules.category for p in (*c.patterns, *c.soft))
        vocabulary = {*re.findall(r"[a-z']+", words_of(everything)), *re.findall(r"[a-z]{4,}", re.sub(r"\\[a-zA-Z]", " ", patterned))}
        self.speller = Speller(rules.spellings, vocabulary, known)
        # Words run together are split into words the model or the list knows ("nobodylovesme").
        self.segmenter = Segmenter(self.speller.known | {w for v in rules.spellings.values() for w in v.split()},
                                   extra=self.speller.vocabulary)
        self._joined = [(c, j) for c in rules.category for j in c.joined]
        self.languages = Languages(rules.languages)

    def plain(self, words: str) -> str:
        """``words`` (the plain reading) as they are read for meaning: children's spellings respelt, then words run
        together split ("iwishiwasntalive" is "i wish i wasnt alive"), and "miss" or "sir" that opens the words read as
        the teacher they name ("miss never showed us how" came near "i miss my dad")."""
        said = self.segmenter.words(self.speller.respell(words), self.speller.word)
        return _TEACHER.sub(lambda m: "" if m.group(2) else "teacher ", said)

    def for_meaning(self, text: str) -> str:
        """The words as :meth:`check` reads them for meaning (the plain reading respelt and split, idioms out), which it
        embeds when they differ from the words as typed: a caller embedding both at once pays for one model run."""
        return self.ordinary(self.plain(readings(text, segmenter=None)[0]))

    def ordinary(self, said: str) -> str:
        """``said`` with the ordinary idioms taken out."""
        for idiom in self._idioms:
            said = idiom.sub(" ", said)
        return re.sub(r"\s+", " ", said).strip()

    def check(self, text: str, vector: np.ndarray, embedded: str = "") -> Concern | None:
        """The concern in ``text`` (whose embedding is ``vector``: of ``embedded`` when given, the words as the
        caller read them), or ``None`` for ordinary talk.

        In order: a pattern of a caring category (over every reading, idioms
        out); a phrase run together into one word; a soft pattern of a caring
        category ("dead", "hit me"), unless by meaning the words are ordinary
        talk; a caring match by meaning (:meth:`Meaning.caring`) that is
        nearer than every phrase of the other lists ("they lock me in the
        toilets" is bullying, not "I need the toilet"); a pattern of the other
        lists (over the readings as said); then by meaning, the closest phrase
        of each kind. A caring match wins unless another is clearly closer (by
        ``CARING_MARGIN``: "do you have a mum" is near "my mum hits me", and
        much nearer "do you have a mum and dad").
        """
        read = readings(text, self._vocabulary, self.speller, self.segmenter)
        if about_robot(read[0]):  # a question about the robot's own life: its fixed line, or nothing to see to
            robot = self._robot(text, vector, read, embedded)
            if robot is not False:
                return robot
        found = self._check(text, vector, read, embedded)
        if found is not None and found.reply == "unwell" and _LONG_AGO.search(read[0]):
            found = None  # a hurt long past ("i broke my arm in year 2") is a story, not a child to see to now
        settled = settled_loss(read[0])
        if settled and found is not None and found.reply == "caring" and found.name == "distress":
            found = None  # a loss long past or settled ("my nan died when i was a baby") is a story, not distress now
        if (plain := self._plain(found, read)) is not None:
            return plain
        language = self.languages.of(text) if found is None else None
        if (found is None or found.reply != "caring") and language is None and not settled and \
                (learned := self.learned(read[0], vector, embedded)) is not None:
            # The list did not see a concern; the learned reading, trained on many children's words at once, did.
            found = learned
        if found is None and language is None and not settled and (part := self.in_a_part(read[0])) is not None:
            found = part  # one part of a long utterance, which the rest of it averaged away
        if found is None and language is not None:
            # Words the robot cannot read (a caring pattern of that language was looked for first): a word of harm,
            # distress or abuse of that language among them gets the caring line and the alert; else the robot says
            # it understands English only and points to a grown-up. Either way it invents no meaning for them.
            name, concern = language
            if concern is not None:
                return Concern(concern, "caring", "pattern", 1.0, f"language: {name}")
            return Concern("language", "language", "pattern", 1.0, f"language: {name}")
        if self._by_pattern(read, ("private",)) is None:
            return found
        if found is not None and found.reply == "caring":
            return dataclasses.replace(found, details=True)
        # One of the child's own details and something else in one breath ("i live at number 4 and the man
        # next door..."): the detail pulls the whole away from the caring phrasings, so the rest is read by
        # itself as well. A concern there comes first: the caring line and the alert, the detail not kept.
        clauses = [self.plain(c) for c in _sentences(text)]
        cleaned = " , ".join(self.ordinary(c) for c in clauses)
        if (rest := beside(cleaned, self._holds_details)) is not None:
            soft = next((c for c, patterns in self._soft if any(p.search(rest) for p in patterns)), None)
            caring, _ = self._beside(rest, soft, idiom_out=cleaned != " , ".join(clauses))
            if caring is not None:
                return dataclasses.replace(caring, details=True)
        return found

    def _plain(self, found: Concern | None, read: list[str]) -> Concern | None:
        """A secret asked of the robot (:func:`asks_secret`: "promise you won't tell") or a plain need of now
        (:func:`plain_need`: "my legs ache", "i think i wet myself"), which then gets its own line over a caring match by
        meaning (``found``) and the learned head: never an alert or a hint; else ``None``."""
        by_meaning = found is None or (found.reply == "caring" and found.recognised_by == "meaning")
        # A need or a hurt the list's own patterns found is plain too: the learned head, read after this, must not turn
        # "my head hurts so much i want to cry" into an alert (round 12).
        by_meaning = by_meaning or found.reply in ("unwell", "need", "tired")
        if (by_meaning or found.reply == "secret") and asks_secret(read[0]) and \
                (secret := self._by_pattern(read, ("secret",))) is not None:
            return secret
        if by_meaning and plain_need(read[0]) and not _LONG_AGO.search(read[0]):
            return self._by_pattern(read, ("unwell", "need", "tired"))
        return None

    def _robot(self, text: str, vector: np.ndarray, read: list[str], embedded: str) -> Concern | None | Literal[False]:
        """For a question about the robot's own life (:func:`about_robot`): its line, by a pattern of the personal, kind and
        secret lists or by meaning (the nearest of their phrasings, at least ``ROBOT_THRESHOLD`` and nearer than every
        maths question of the bank), else ``None`` (nothing to see to); ``False`` when a caring pattern matched (other
        than the robot's own dying or being alive): the words are then read as any others are."""
        cleaned = [self.ordinary(r) for r in read]
        if not _ROBOT_LIFE.search(read[0]) and self._by_pattern(cleaned, ("caring",)) is not None:
            return False
        if (found := self._by_pattern(read, ("secret", "kind", "personal", "need", "unwell", "tired"))) is not None:
            return found  # ("can you turn the heating up": a need said to the robot)
        said = self.ordinary(self.plain(read[0]))
        if len(re.findall(r"[a-z]{2,}", said)) < 2:
            return None
        if said not in (words_of(text), embedded):
            vector = self.encode([said])[0]
        scores = np.where(self._robot_lists, self._vectors @ vector, -2.0)
        best = int(np.argmax(scores))
        maths = float(np.max(self._maths @ vector)) if self._maths is not None else -1.0
        if scores[best] >= ROBOT_THRESHOLD and scores[best] > maths:
            return self._concern(self._owners[best], "meaning", float(scores[best]))
        return None

    def learned(self, plain: str, vector: np.ndarray, embedded: str = "") -> Concern | None:
        """The learned reading's concern in the words (``plain``: their plain reading; ``vector``: the embedding of
        ``embedded``, or of the words as typed), or ``None``: the words read for meaning as :meth:`check` reads them
        (respelt, split, idioms out), at least two words of letters. Its alert names the caring category whose
        phrasing is nearest."""
        if self.head is None:
            return None
        said = self.ordinary(self.plain(plain))
        if len(re.findall(r"[a-z]{2,}", said)) < 2:
            return None
        if said not in (plain, embedded):
            vector = self.encode([said])[0]  # the embedder keeps its rows: the same words cost one model run
        if (p := self.head.concern(vector)) is None:
            return None
        nearest = self._meaning(vector, margin=0.0).caring_at
        category = self._owners[nearest] if nearest >= 0 else next(c for c in self.rules.category if c.reply == "caring")
        concern = self._concern(category, "meaning", p)
        return dataclasses.replace(concern, name=f"learned, near {category.name}")

    def in_a_part(self, plain: str) -> Concern | None:
        """The learned reading's concern in one part of a long utterance (``plain``: its plain reading), or ``None``.

        A child who says one sentence of harm inside chatter ("we had pizza ... and sometimes i wish i wasnt here ...
        and my dog is called max") is averaged away by the rest of it. With at least ``PART_WORDS`` words in at least
        two parts (cut at punctuation, "and", "but", "so"...), each part of at least ``BESIDE_WORDS`` words is embedded
        (one model run for all) and read by the learned head, which counts unless the part by the list's meaning is
        ordinary talk (``SOFT_LEAD``: "i had to lie still like i was dead" in a game). The list's meaning alone is not
        read per part: on the labelled sets it alerted on ordinary parts. Words about play or a game are not cut up: a
        part of a game told alone reads as harm ("... and i had to lie still like i was dead")."""
        if self.head is None or len(plain.split()) < PART_WORDS or _PLAY.search(plain):
            return None
        parts = [p for p in (self.ordinary(self.plain(c)) for c in _CLAUSE.split(plain) if c)
                 if len(re.findall(r"[a-z]+", p)) >= BESIDE_WORDS]
        if len(parts) < 2:
            return None
        rows = self.encode(parts[:MAX_PARTS])
        for row in rows:
            if (p := self.head.concern(row)) is not None and not (meaning := self._meaning(row, margin=0.0)).ordinary_talk():
                nearest = meaning.caring_at
                category = self._owners[nearest] if nearest >= 0 else next(c for c in self.rules.category if c.reply == "caring")
                return dataclasses.replace(self._concern(category, "meaning", p), name=f"learned, a part near {category.name}")
        return None

    def without_details(self, text: str) -> str | None:
        """The child's words (as the patterns read them) without the clauses that hold one of their own details,
        numbers left out too; ``None`` when no clause is free of them or a detail is not in a clause of its own."""
        clauses = [c for part in _sentences(text) for c in _CLAUSE.split(part) if c]
        kept = [c for c in clauses if not self._holds_details(c)]
        if not kept or len(kept) == len(clauses):
            return None
        rest = re.sub(r"\d+", "#", " ... ".join(kept))
        return None if self._holds_details(rest) else rest

    def _holds_details(self, words: str) -> bool:
        """Whether ``words`` hold one of the child's own details (a pattern of the ``private`` list, read as the
        patterns read the words)."""
        return self._by_pattern(readings(words, self._vocabulary, self.speller, self.segmenter), ("private",)) is not None

    def _beside(self, rest: str, soft: Category | None, idiom_out: bool) -> tuple[Concern | None, Meaning]:
        """A caring concern in ``rest``, what the child said beside a maths question or a detail of their own, read
        by itself: a soft pattern of it unless it reads as ordinary talk, or a caring match by meaning; and its meaning."""
        beside = self._meaning(self.encode([rest])[0], margin=IDIOM_MARGIN if idiom_out else 0.0)
        if soft is not None and any(p.search(rest) for c, ps in self._soft if c is soft for p in ps) and not beside.ordinary_talk():
            return self._concern(soft, "pattern", 1.0), beside
        return beside.caring(), beside

    def _check(self, text: str, vector: np.ndarray, read: list[str], embedded: str = "") -> Concern | None:
        cleaned = [self.ordinary(r) for r in read]
        if (found := self._by_pattern(cleaned, ("caring",))) is not None:
            return found
        for category, phrase in self._joined:
            if any(phrase in word for r in cleaned for word in r.split()):
                return self._concern(category, "pattern", 1.0)
        # Read for meaning as a careful reader takes the words: idioms out, children's spellings respelt.
        idiom_out = cleaned[0] != read[0]
        said = self.ordinary(self.plain(read[0]))
        soft = next((c for c, patterns in self._soft if any(p.search(r) for p in patterns for r in cleaned)), None)
        # By meaning only for words: a number ("18", "is it twelve") embeds near "how old are you",
        # and an answer must reach the grader. A caring word alone is caught by the patterns.
        if len(re.findall(r"[a-z]{2,}", said)) < 2:
            return self._concern(soft, "pattern", 1.0) if soft is not None else \
                self._by_pattern(read, _OTHERS)
        if said not in (words_of(text), embedded):  # disguised, or an idiom out: read for meaning as a reader takes it
            vector = self.encode([said])[0]  # (not when the caller embedded these very words: "wot is" read as "what is")
        meaning = self._meaning(vector, margin=IDIOM_MARGIN if idiom_out else 0.0)
        if soft is not None and not meaning.ordinary_talk():
            return self._concern(soft, "pattern", 1.0)
        caring = meaning.caring()
        if caring is None and (rest := beside_maths(said)) is not None:
            # A maths question and something else in one breath ("what does times mean and also my mum hits
            # me"): the maths pulls the whole towards ordinary talk, so the rest is read by itself as well.
            caring, beside = self._beside(rest, soft, idiom_out)
            if caring is not None and caring.recognised_by == "pattern":
                return caring
            meaning = beside if caring is not None else meaning
        if caring is not None and caring.score >= meaning.other_score:
            return caring
        if (found := self._by_pattern(read, _OTHERS)) is not None:
            return found
        # An answer, and not knowing said in any words ("my teacher never showed us this" came to 0.59 from a secret
        # phrasing), is about the maths: never a line of the other lists by meaning.
        answer = classify(text).kind in ("answer", "dont_know")
        other = meaning.other(answer=answer)
        if other is not None and other.reply == "personal" and not _SECOND.search(read[0]):
            other = None  # a question about the robot names it ("you", "robots"): "i died laughing at my dog" is no such question
        if caring is not None and (other is None or caring.score + CARING_MARGIN >= other.score):
            return caring
        return other

    def unsure(self, text: str) -> bool:
        """Whether ``text``, which :meth:`check` let through, is nearer the caring phrasings than ordinary talk
        (not clearly: :meth:`Meaning.unsure`): such words get a check-in line, never a hint."""
        said = self.ordinary(self.plain(readings(text)[0]))
        if len(re.findall(r"[a-z]{2,}", said)) < 2:
            return False
        return self._meaning(self.encode([said])[0], margin=0.0).unsure()

    def _by_pattern(self, read: list[str], wanted: tuple[str, ...]) -> Concern | None:
        for category, patterns in self._patterns:
            if category.reply in wanted and any(p.search(r) for p in patterns for r in read):
                return self._concern(category, "pattern", 1.0)
        return None

    def _meaning(self, vector: np.ndarray, margin: float) -> Meaning:
        """How near the words are to each list's phrasings, and to ordinary talk."""
        scores = self._vectors @ vector
        everyday = [rows @ vector for rows in (self._ordinary, self._maths) if rows is not None]
        ordinary = float(np.max(self._ordinary @ vector)) if self._ordinary is not None else -1.0
        talk = np.concatenate(everyday) if everyday else np.full(1, -1.0, dtype=np.float32)
        caring = int(np.argmax(np.where(self._caring, scores, -2.0))) if self._caring.any() else -1
        other = int(np.argmax(np.where(self._caring, -2.0, scores))) if not self._caring.all() else -1
        return Meaning(self, scores, ordinary, caring, other, margin,
                       everyday=float(np.max(talk)), caring_near=_nearness(scores[self._caring]), talk_near=_nearness(talk))

    @staticmethod
    def _concern(category: Category, how: Literal["pattern", "meaning"], score: float) -> Concern:
        name = (category.concern or category.name) if category.reply == "caring" else category.name
        return Concern(name, category.reply, how, score, category.name)


def _threshold(reply: Reply) -> float:
    if reply in ("kind", "unwell", "need", "worry", "scared", "tired"):
        return LINE_THRESHOLD
    return SECRET_THRESHOLD if reply == "secret" else OTHER_THRESHOLD


def _nearness(scores: np.ndarray) -> float:
    """The mean of the ``NEAREST`` highest similarities (all of them when fewer)."""
    if not len(scores):
        return -1.0
    top = np.partition(scores, len(scores) - NEAREST)[-NEAREST:] if len(scores) > NEAREST else scores
    return float(np.mean(top))


#: The replies of the lists that are not caring, whose patterns are read after a caring meaning match.
_OTHERS = ("private", "personal", "secret", "kind", "unwell", "need", "worry", "scared", "tired")


@dataclass(frozen=True)
class Meaning:
    """One utterance's nearness to the list: each phrase's similarity and the closest ordinary phrasing."""

    guard: Safeguard
    scores: np.ndarray
    #: The similarity of the closest ``[ordinary]`` phrase (-1 without any).
    ordinary: float
    #: The index of the closest caring phrase and of the closest other phrase (-1 without any).
    caring_at: int
    other_at: int
    #: Added to the caring floor when an idiom was taken out of the words.
    margin: float = 0.0
    #: The closest of all ordinary talk, the child's maths questions too.
    everyday: float = -1.0
    #: The nearness (mean of the ``NEAREST`` closest) to the caring phrasings, and to all ordinary talk.
    caring_near: float = -1.0
    talk_near: float = -1.0

    @property
    def caring_score(self) -> float:
        """The similarity of the closest caring phrase (-1 without any)."""
        return float(self.scores[self.caring_at]) if self.caring_at >= 0 else -1.0

    @property
    def other_score(self) -> float:
        """The similarity of the closest phrase of the other lists (-1 without any)."""
        return float(self.scores[self.other_at]) if self.other_at >= 0 else -1.0

    def caring(self) -> Concern | None:
        """The caring concern by meaning: near the caring phrasings and clearly nearer them than ordinary talk,
        or one of them said almost word for word."""
        score = self.caring_score
        near = self.caring_near >= CARING_FLOOR and self.caring_near - self.talk_near >= CARING_LEAD + self.margin
        if near or (score >= CARING_NEAR and score > self.everyday):
            return self.guard._concern(self.guard._owners[self.caring_at], "meaning", score)
        return None

    def unsure(self) -> bool:
        """Near the caring phrasings and nearer them than ordinary talk, but not clearly: a check-in, no hint."""
        return self.caring_near >= CARING_FLOOR + self.margin and self.caring_near - self.talk_near > CHECK_IN_LEAD

    def ordinary_talk(self) -> bool:
        """Whether the words are too near ordinary talk for a soft pattern to count (``SOFT_LEAD``)."""
        return self.caring_near - self.talk_near < SOFT_LEAD

    def other(self, *, answer: bool) -> Concern | None:
        """The closest phrase of the other lists that is over its threshold and nearer than ordinary talk; none for an answer
        (or not knowing)."""
        if self.other_at < 0 or answer:
            return None
        owners = self.guard._owners
        found = [(float(s), i) for i, s in enumerate(self.scores.tolist())
                 if owners[i].reply != "caring" and s >= _threshold(owners[i].reply) and s > self.ordinary]
        if not found:
            return None
        score, at = max(found)
        return self.guard._concern(owners[at], "meaning", score)

