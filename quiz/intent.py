"""What the child meant: an answer, a question, a request, "I don't know", or neither.

Every transcript is classified before anything grades it, so that "is it
more than ten?" is a question about the problem and not the answer 10, and
"can you give me a hint" is a request, not an unclear answer. The rules are a
table checked in order; the first that matches decides. Numbers are read by
the quiz's own parser (:func:`heedful.quiz.answers.parse_number`), so an
answer here is valued exactly as the grader values it.

Order matters and follows how children talk:

1. fillers ("um", "er", "like", "so") are dropped;
2. requests ("say it again", "slower please", "a hint", "skip") come first,
   even when they are worded as questions;
3. "I don't know" and its kin;
4. a tentative answer worded as a question ("is it 12?", "could it be
   fifty six?", "twelve?") is an answer;
5. off-topic remarks, some with numbers in them ("I'm 8 years old", "can I
   go to the toilet?");
6. anything else worded as a question is a question about the problem, even
   with numbers in it ("is it more than ten?", "what does times mean?");
7. a number is an answer, the last one counting ("twelve, no, thirteen");
8. everything else is unclear.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Literal

from heedful.shared.fillers import FILLER_WORDS, HESITATIONS

from .answers import parse_number

Kind = Literal["answer", "question", "request", "dont_know", "off_topic", "unclear"]
Request = Literal["", "repeat", "hint", "slower", "skip"]


@dataclass(frozen=True)
class Intent:
    """One classified utterance: its kind, the answer's value, or which request."""

    kind: Kind
    value: float | None = None
    request: Request = ""

    @property
    def wire_kind(self) -> str:
        """The kind as ``AnswerHeard.kind`` carries it (``number`` for an answer)."""
        if self.kind == "answer":
            return "number"
        if self.kind == "request":
            return self.request
        return self.kind


#: Words a child puts around what they mean. Dropped before the rules run.
FILLERS = re.compile(rf"\b({FILLER_WORDS})\b[,.]?")

#: (request, pattern): checked before anything else.
REQUESTS: tuple[tuple[Request, re.Pattern[str]], ...] = (
    # "Slow down", or "slowed down" and "slowing down" asked for ("could you try slowing down", "I'd like it slowed
    # down"): "The car slowed down" tells, it does not ask.
    # "Too fast" as a recogniser may spell it ("Two fast.", "talking to fast"): nobody answers a number "fast".
    ("slower", re.compile(r"\b(slow(er|ly)?|slow (it |things )?down|(too|two|to) fast|not (so )?fast"
                          r"|(can|could|would|will|i'?d|want|like|need|try|keep) (\w+ ){0,3}slow(ed|ing)? down"
                          # Session 12 (issue 27): the pace said with "quick" or as rushing ("not so quick", "a bit
                          # quick for me", "you're going too quickly", "don't rush"): what the robot says is too fast.
                          # ("so" is a filler, gone by now: "not so quick" reads "not quick")
                          r"|(too|two|to|not|a bit|bit|way too) (fast|quick|quickly|speedy)"
                          r"|(you'?re|you are|you) (going|talking|speaking|saying it|reading it|reading|talk|speak|say it|read it|go)"
                          r"( really| very| a bit| way| too| super)* (fast|quick|quickly)"
                          r"|(you'?re|you are) rushing|(don'?t|do not|no need to) rush)\b")),
    # "Can I have a hand?": help, as children ask for it (and as tiny.en hears "a hint").
    ("hint", re.compile(r"\b(hint|(?<!no )clue|tip|help|(can|could|may) (i|we) have a hand|(need|want|give me|lend me) a hand)\b")),
    # "Another one" asks for another question, not "a multiple of another one" or "bigger than another one".
    ("skip", re.compile(r"\b(skip|next (one|question)|pass|move on|(?<!\bof )(?<!\bthan )(?<!\bfrom )(?<!\binto )(?<!\bby )(?<!\bto )"
                        r"(?<!\bwith )(?<!\band )(?<!\bas )another (one|question))\b")),
    ("repeat", re.compile(
        # "What is the question asking" asks what it wants, not to hear it again.
        r"\b(again|repeat|pardon|what was the question|what('?s| is) the question(?! (asking|about|want|wants|wanting|mean|means"
        r"|saying|telling|on about|looking for|trying))|say (it|that)|(say|read|tell me) the question"
        # Session 12: "once more" ("once more please"), what the robot said missed, or gone over once more.
        # ("once more" after a doing is the child's own: "i will count once more and its twelve", "let me try once more")
        r"|(^|(say|read|ask|tell me|do|go over|go through) (it |that |this |the question )?|please )once more(?! than)"
        r"|i (missed|didn'?t get) (that|it|what you said|the question|the numbers)$"
        r"|(can|could|would|will) you (go over|go through|run through|read out) (that|it|the question|the sum)( for me)?$"
        # what the robot said forgotten is the question to say again, not not knowing ("i forgot what you said")
        r"|(forgot|forgotten|can'?t remember|cannot remember|don'?t remember) (what )?(the question|you (just )?(said|asked)"
        r"|the numbers|the sum\b(?! (is|was) (\w+ )?(hard|tricky|about)))"
        r"|what did you say"
        r"|didn'?t (hear|catch)|one more time|come again|sorry what(?!'?s? (is|are|does|do|a|an|the (\w+ )?(of|for|in)|\w+ing)\b)|huh)\b"
        r"|^((wait|eh|huh|sorry|miss|sir) )?what\??$|^sorry\??$"
    )),
)
#: "help" inside a question about whether something helps ("do times tables help with sharing", "how does a number line
#: help"): a question, not a request for the hint; "can you help", "can i have some help" still ask for it.
HELPS = re.compile(r"^(do|does|did|will|would|can|could|is|are|isn'?t|won'?t|wouldn'?t|how (do|does|can|could|will|would)|why (do|does)) "
                   r"(?!(you|u|i|me|someone|somebody|anyone|anybody|we)\b)(\w+ ){1,5}helps?\b(?!.*\b(hint|clue|tip)\b)")
#: Not knowing asked about ("what if i don't know and just guess", "what happens if i'm stuck"): a question.
WHAT_IF = re.compile(r"^(what if|what happens if|what happens when|what (do|should|can) i do (if|when)"
                     r"|is it (ok|okay|alright|bad|wrong) (if|to))\b")
#: Said after a guess ("is it seventeen then?", "17 miss"): the guess is still only a number.
_TRAIL = re.compile(r"\s+(then|right|yeah|sir|miss|mate)$")
#: A tag that makes a question of what came before ("it's more than 15 isn't it"), with a comparison: narrowing, not an answer.
TAG = re.compile(r"\b(isn'?t it|is it|aren'?t they|right|innit|yeah|am i right)$")
DONT_KNOW = re.compile(
    r"\b(i\s*(do\s*n[o']?t|dont|really\s+don'?t)\s+know|no\s+idea|not\s+(really\s+|quite\s+)?sure|dunno|i\s+give\s+up|i\s+can'?t\s+do\s+(it|this)"
    r"|(i'?m|im|i\s+am)\s+((so|really|totally|completely|well|proper|a\s+bit|properly|just|still)\s+)?stuck|no\s+clue|too\s+hard"
    r"|i\s+((really|just|still|honestly|totally)\s+)?(don'?t|dont|do\s+not)\s+get\s+(it|this|that)(\s+one)?(\s+at\s+all)?$"
    r"|i\s+don'?t\s+get\s+it|i\s+can'?t\s+(work|figure)\s+it\s+out)\b"
    # Round 12 (issue 27), not knowing said in other words. What the child has in them is gone or never came: a head
    # gone blank or empty, a way forgotten, a clue or an idea not had; what the class was never taught ("we haven't
    # learned this yet", "we never did these at school"); a problem too hard said any way; and another question
    # asked for instead of this one ("can i swap this one"), which gets the hint first, as not knowing does.
    r"|\b(my|me)\s+(brain|brains|head|mind)('?s)?(\s+(is|has|went|goes|just|feels?|gone|all|totally|completely|so|really|like|a))*"
    r"\s+(empty|blank|switched\s+off|frozen|froze|not\s+working"
    r"|isn'?t\s+working|stopped(\s+working)?|mush|nothing\s+in\s+it)\b"
    r"|\b(i|we)('?ve|\s+have)?\s+(forgot|forgotten|forget|can'?t\s+remember|cannot\s+remember|don'?t\s+remember|do\s+not\s+remember)"
    r"(\s+(how|what|it|this|that|these|them|the\s+(answer|way|rule|method|trick)|what\s+to\s+do)\b.*)?$"
    r"|\b(haven'?t|have\s+not|not|never)\s+(got\s+)?(a|any|the\s+(slightest|foggiest))\s+(clue|idea)\b"
    r"|\b(we|i|our\s+class)\s+(haven'?t|have\s+not|hasn'?t|never|didn'?t|did\s+not|don'?t|do\s+not|ain'?t)(\s+(even|ever|yet|actually|really))?"
    r"\s+(learn|learnt|learned|done|did|do|doing|covered|had|seen|been\s+(taught|shown)|practised|practiced)\s+(this|these|that|those|them|it|any)\b"
    r"|\b(we|i|our\s+class)\s+(haven'?t|havent|have\s+not|hasn'?t|never|didn'?t|didnt|did\s+not)(\s+(even|ever|actually|really))?"
    r"\s+(learn|learnt|learned|done|did|do|covered|had|practised|practiced)\s+([a-z]+\s+){0,3}(yet|before|at\s+school|in\s+class)$"
    r"|\b(never|not|haven'?t|havent)\s+(ever\s+)?(seen|done|had|met)\s+(a|an|one|any)?\s*(sum|question|problem|one)s?\s+like\s+(this|that|these)\b"
    r"|\b(not|never|haven'?t|havent|hasn'?t|hasnt|have\s+not|has\s+not|didn'?t|didnt|did\s+not)(\s+(even|ever|yet|actually|really))?"
    r"\s+(been\s+)?(taught|teach|shown|showed|show|learned|learnt)\s+(us\s+|me\s+)?(this|these|that|those|them|it|how|yet)\b"
    r"|\b(too|way\s+too|so|really)\s+(hard|tricky|difficult)\s+for\s+me\b|\b(this|it|that)('?s|\s+is)\s+(way\s+)?too\s+(tricky|difficult)\b"
    r"|\b(swap|change|switch)\s+(this|that|it)(\s+(one|question|sum))?\b(?!\s+(round|around|over|to|for|into|with|by)\b)"
    r"|\b(swap|change|switch)\s+(the|my)\s+(question|sum)\b|\b(a|an|another)\s+(different|easier|other|new)\s+(one|question|sum)\b"
    r"|\banother\s+sum\b|\bi\s+(do\s*n'?t|dont)\s+get\s+(this|that|these|them|any\s+of\s+(this|it))\b"
    # nothing there, or lost: "i got nothing", "blank", "i literally can't", "i'm so confused"
    r"|^(i\s+)?('?ve\s+)?(got|have)\s+nothing(\s+at\s+all)?$|^(my\s+)?(mind\s+|brain\s+|head\s+)?(blank|empty)$"
    r"|^i\s+(literally\s+|just\s+|really\s+|honestly\s+)?can'?t(\s+do\s+(it|this|these))?$|^(i'?m|im|i\s+am)\s+(so\s+|really\s+|totally\s+|well\s+|completely\s+)?(confused|lost)$"
    # Session 12 (issue 27), not knowing as the listening bench heard it: a problem that cannot be worked, figured or
    # sussed out ("i can't figure this out at all"), that is beyond the child or over their head, a child lost,
    # stumped or baffled by it ("i'm a bit lost on this one"), which gets the hint as "i don't know" does.
    r"|\bi\s+(just\s+|really\s+|still\s+|honestly\s+|genuinely\s+|literally\s+|simply\s+|totally\s+)?(can'?t|cannot|can\s+not|couldn'?t)"
    r"\s+(work|figure|suss|sort)\s+(it|this|that|these|them)(\s+one)?\s+out\b"
    # ... and sure said as certain, a problem that is confusing the child, clues none ("not certain", "this is confusing
    # me", "no clues, sorry")
    r"|\bnot\s+(really\s+|quite\s+|totally\s+|completely\s+|a\s+hundred\s+percent\s+)?certain$|\bconfusing\s+me\b"
    r"|\b(this|that|it)(\s+one)?('?s|\s+is)\s+(so\s+|really\s+|a\s+bit\s+|well\s+|very\s+)?confusing$|\bno\s+clues\b"
    r"|\b(beyond|over)\s+my\s+head\b|\b(that'?s|it'?s|this\s+is|that\s+is|(this|that)\s+one('?s|\s+is))\s+(way\s+|totally\s+|well\s+)?beyond\s+me\b"
    r"|^(i'?m|im|i\s+am)\s+(a\s+bit\s+|a\s+little\s+|bit\s+|so\s+|really\s+|totally\s+|completely\s+|well\s+|just\s+)?"
    r"(lost|stumped|baffled|puzzled|clueless|confused)(\s+(on|with|by|about)\s+(this|that|it|these)(\s+(one|sum|question))?)?(\s+(now|here|again))?$"
    r"|^(you'?ve|you\s+have|this\s+has|this\s+one\s+has|that\s+has)\s+(got\s+)?(me\s+)?(stumped|lost|baffled)$"
    # ... and in the words the spent child-words sets showed (their kinds, other words): a problem called impossible, a
    # child who will never get it or cannot (a "nah" or "honestly" first), who gives up, has not the foggiest, sees no
    # way to do it, a "beats me" or "idk", or asks to leave this one out (the hint first, as for a swap).
    r"|\b(this|that|it)(\s+(one|sum|question|problem))?('?s|s|\s+is)\s+(just\s+|totally\s+|literally\s+|so\s+|actually\s+)?impossible\b|^impossible$"
    r"|\bi('?ll|\s+will)\s+never\s+(get|do|solve|work\s+out|understand|manage)\s+(this|it|that|these)\b"
    r"|^((nah|no|nope|sorry|honestly|seriously|yeah|like)\s+)+i\s+(just\s+|really\s+)?(can'?t|cannot)(\s+do\s+(it|this|these|that))?$"
    r"|^(i\s+)?(just\s+)?give\s+up$|\b(haven'?t|havent|not)\s+(got\s+)?the\s+(foggiest|faintest)\b"
    r"|\bno\s+way\s+(i|can\s+i)\s+(can\s+)?(do|get|solve|work\s+out|manage)\s+(this|that|it)\b|^(that|it|this)?\s*beats\s+me$|\bidk\b"
    r"|^((honestly|seriously|really|like|nah)\s+)+(i'?m|im|i\s+am)\s+(so\s+|totally\s+|completely\s+|a\s+bit\s+)?(clueless|lost|stumped|confused)\b"
    r"|^(i'?m|im|i\s+am)\s+clueless\b"
    r"|\b(leave|miss)\s+(this|that|it)(\s+one)?\s+out\b|\bmiss\s+(this|that)\s+one\b"
)
#: Only the sounds of thinking ("um", "hmm"), and then nothing more: a child who has not found it (:data:`HESITATIONS`).
ONLY_THINKING = re.compile(rf"^(\s*({HESITATIONS})[\s,.?…]*)+$")
#: A guess worded as a question: the lead-in, then nothing but a number.
TENTATIVE = re.compile(
    r"^(is it|is that|is the answer|it'?s|it is|the answer is|could it be|can it be|would it be|maybe|perhaps|i think( it'?s)?)?"
    r"[\s,.]*(?P<rest>.+?)\s*\??$"  # "is it, twenty four?": a pause after the lead-in
)
#: "Again" or "one more time" said inside a question about something of the lesson ("what does times mean again", "whats
#: a half again", "how do you carry the one again"): the child asks about it again, not to hear the question again.
AGAIN = re.compile(r"\b(again|one more time)\b")
_ASKS_ABOUT = re.compile(r"\b(mean|means|meant|meaning|what|whats|what'?s|how|why|explain|tell me)\b")
#: Words that say nothing of what the child asks about ("what was that again", "what were the numbers again").
_NO_SUBJECT = frozenset(
    "what whats what's wat wot is was were are it its it's that this these those the a an again can could would will you u "
    "please say said tell me do does did how i we one more time sorry number numbers sum question bit part first last second "
    "end start middle just then there".split())


def again_in_a_question(words: str) -> bool:
    """Whether ``words``, which ask for something again, ask about something of the lesson rather than for the question
    to be said again: without "again", no request to repeat is left and a word of what they ask about is."""
    if not AGAIN.search(words):
        return False
    rest = re.sub(r"\s+", " ", AGAIN.sub(" ", words)).strip()
    repeat = next(pattern for request, pattern in REQUESTS if request == "repeat")
    if not rest or repeat.search(rest) or not _ASKS_ABOUT.search(rest):
        return False
    return any(w not in _NO_SUBJECT for w in re.findall(r"[a-z']+", rest))


#: A guess said as a comparison with no number of its own ("more than ten", "it's bigger than 50"): a question about
#: the answer, never the answer 10 or 50.
COMPARED = re.compile(r"^((it'?s|its|it is|the answer is|i think( it'?s)?|maybe|probably) )?(more|less|bigger|smaller|greater|fewer"
                      r"|higher|lower|over|under|above|below) (than|then)\b")
#: Words a child says before a question to get attention or to excuse it ("sorry", "excuse me", "miss"): the question
#: starts after them.
POLITE = re.compile(r"^((sorry|excuse me|scuse me|miss|sir|wait|and|but|hey|ok|okay|right|also)[\s,]+)+")
#: A question asked with its question word last, as children say it aloud ("quarter means what", "you do it how").
ENDS_ASKING = re.compile(r"\b(means?|is|does|do|are|goes|works?|it)\s+(what|how|why)$|\bwhat\s+(for|again)$")
#: Words that make a question out of what follows.
QUESTION_START = re.compile(
    r"^(what|what'?s|whats|wat|wats|wot|wots|wht|how|why|when|where|which|who|is|isn'?t|are|aren'?t|does|doesn'?t|do|did|can|could|should"
    r"|would|will|am i|shall)\b"
)
QUESTION_INSIDE = re.compile(
    r"\b(more than|less than|bigger than|smaller than|greater than|fewer than|higher than|lower than|between|even|odd"
    r"|what does|what do|what is a|how do (i|you)|what means|mean|means|meaning|why|how many|how much|or)\b"
)
OFF_TOPIC = re.compile(
    r"\b(years? old|my (brother|sister|mum|mom|dad|friend|dog|cat|birthday)|i have \w+ (dogs?|cats?|brothers?|sisters?|pets?)"
    # "can i go back/up/down..." moves along the numbers: the child asks about the method, not to leave.
    r"|toilet|bathroom|hungry|thirsty|lunch|play(time)?|can i go(?! (back|backwards|up|down|forwards?|on|over|along|from|round|around"
    r"|through|past|higher|lower|in (ones|twos|fives|tens)|to the (next|nearest|bigger|smaller)))|i like|i love|favou?rite)\b"
)
#: Session 12 (issue 27): a question after a lead-in that is no question itself: a condition ("if you plus zero does
#: anything change", "when you cut it in five what's one bit called"), a setting ("in the story ones how do i know what
#: sum to do") or what someone said ("my sister said factors, what's that", "my teacher said sixteen is square but it's
#: not a shape is it"). Its numbers are what the question is about, never the child's answer.
LEAD = re.compile(
    r"^((if|when|whenever|once|say|suppose|imagine|in|on|for|with|at)\b"
    r"|((my|our|the|a|some|this|that|his|her) ([a-z']+ ){0,2}|(he|she|they|someone|somebody|you|miss|sir|mum|dad|people|everyone) )"
    r"(said|says|told (me|us)|tells (me|us)|thinks|reckons|was saying|keeps saying)\b|i (heard|read|was told)\b)"
)
_REPORTED = re.compile(r"\b(said|says|told (me|us)|tells (me|us)|thinks|reckons|was saying|keeps saying|heard|read|was told)\b")
#: Where the question starts after the lead: a question word, or a verb that asks with its subject after it ("... do i get
#: the same", "... does anything change", "... is it"); not a verb after its subject ("if i do it").
_ASKS_AFTER = re.compile(
    r"\b(what|what'?s|whats|how|why|which|who)\b"
    r"|(?<!\bi )(?<!\byou )(?<!\bwe )(?<!\bthey )(?<!\bit )(?<!\bhe )(?<!\bshe )(?<!\bthat )(?<!\bthere )(?<!\bto )"
    r"\b(do|does|did|is|isn'?t|are|aren'?t|can|could|should|would|will|am)\s+(i|you|we|they|it|that|this|there|the|my|a|an|he|she"
    r"|anything|everything|something|nothing|each|all|both|everyone|it'?s)\b"
)
#: A check of a guess at the end ("... i get twelve is that right"): a question only after what someone said.
_CHECKED = re.compile(r"\b((is|was) (that|it|this) (right|correct|ok|okay)|am i right|right|yeah)$")
#: A statement and then what it is asked ("the little one you write on top, what is it", "sixteen is square, why is that").
_TAIL = re.compile(r"\b(what|whats|what'?s|how|why)( (is|does|do|are|was))? (it|that|this|they|those|these|them)"
                   r"( (called|mean|means|for|work|works|do|about))?$")


def asks_after_a_lead(words: str) -> bool:
    """Whether ``words`` (normalised, no final "?") are a question said after a lead-in that is none (:data:`LEAD`),
    or a statement with what it asks at the end (:data:`_TAIL`)."""
    lead = LEAD.match(words)
    if lead is None:
        tail = _TAIL.search(words)
        asked = tail is not None and not _EMBEDDED.search(words[:tail.start()].strip())  # not "i'm not sure what it means"
        return (asked or _asked_inside(words)) and not QUESTION_START.match(words)
    rest = words[lead.end():]
    found = _ASKS_AFTER.search(rest)
    if found is None:
        return False
    if _REPORTED.search(lead.group(0)) is not None:
        return True
    # The child's answer after a condition or a setting ("in my head its twelve is it", "if i count on from seven is it
    # twelve", "at first i thought eleven but is it twelve"): a guess, graded as one.
    if _states_answer(rest[:found.start()]) or _guessed(rest[found.start():]):
        return False
    return not (_CHECKED.search(rest) and any(parse_number(w) is not None for w in rest.split()))


#: A word before an answer stated ("... and got twelve", "its twelve", "i think twelve"), before what else the child asks.
_STATED = re.compile(r"\b(is|its|it'?s|got|get|gets|make|makes|made|equals?|so|thats|that'?s|to|think|reckon)\s+")
#: Where the answer stated ends: the next clause.
_NEXT_CLAUSE = re.compile(r"\s+(?:i|is|does|do|did|can|could|should|would|will|am|are|was|and|but|then|because|cos)\b")


def _states_answer(head: str) -> bool:
    """Whether ``head`` states a number as the answer ("i counted on and got twelve", "its twelve i used my fingers")."""
    return any(_only_number(_NEXT_CLAUSE.split(head[m.end():], maxsplit=1)[0]) is not None for m in _STATED.finditer(head))


def _guessed(tail: str) -> bool:
    """Whether ``tail`` (from its asking word) asks only whether the answer is a number, or is only a tag ("is it
    twelve", "is it")."""
    question = _ASKS_AFTER.sub("", tail, count=1).strip()
    return _only_number(_TRAIL.sub("", question)) is not None or not re.search(r"[a-z]{2,}", question)


#: A claim about the method or a word, checked at its end ("half of ten means cut it in two doesn't it", "a quarter is
#: like cutting it into four isn't it", "five times four means five fours right"): words of meaning or method, then a tag.
_CLAIM = re.compile(r"\b(means?|meaning|is like|are like|is when|is where|is how|is the same as|stands? for|is called|works?|"
                    r"do i|you do|you have to|i have to|i need to|should i|first|then)\b")
_CLAIM_TAG = re.compile(r"\b(doesn'?t it|don'?t they|don'?t you|does it|isn'?t it|isn'?t that|is it|aren'?t they|right|innit|yeah"
                        r"|is that (right|how (it|you) works?|how you do it|the way|what it means|correct|true)|am i right|won'?t it"
                        r"|wouldn'?t it|can'?t you|no)$")


#: A check of what came before and nothing else ("is that right", "does that sound right", "am i right").
_GUESS_CHECKED = re.compile(r"((is|was|does|would|will|do) (that|it|this|they|i) (be )?(right|correct|ok|okay|sound right|sounds right"
                            r"|make sense|look right|seem right|add up|work)( then| now)?)|am i (right|correct|close)|(is|was) i right")
#: Words after which "what" or "how" starts what is (not) known, not a question.
_EMBEDDED = re.compile(r"\b(remember|know|knows|knew|forgot|forget|forgotten|sure|idea|clue|understand|get|got|see|saw|tell|told"
                       r"|think|wonder|care|mind|matter|decide|show|showed|learn|learnt|learned|explain|asked|ask|say|said|guess"
                       r"|about|on|is|that'?s|thats|its|it'?s|exactly|just|matter)$")


def _asked_inside(words: str) -> bool:
    """Whether ``words`` ask a question after a statement, without a lead-in ("i always forget my sevens how do i
    remember them", "three times three is that a square number"), or check a claim about a word or a method with a tag
    (:data:`_CLAIM`): not a guess at the answer checked ("twelve is that right", "is it twelve or is it thirteen")."""
    if _CLAIM_TAG.search(words) and _CLAIM.search(claim := _CLAIM_TAG.sub("", words)) and not _states_answer(claim):
        return True
    for found in _ASKS_AFTER.finditer(words):
        head, tail = words[:found.start()].strip(), words[found.start():]
        if not head or _only_number(head) is not None or head.endswith(" or") or head in ("or", "and", "so"):
            continue
        if _EMBEDDED.search(head) or re.match(r"(what|how|which|where|when|who) to\b", tail):
            continue  # "i can't remember what to do", "not sure how it works": what the child does not know, no question
        if _GUESS_CHECKED.fullmatch(tail):
            continue  # "i added them and got twelve does that sound right": a guess checked, still the answer
        if _guessed(tail) or _states_answer(head):
            continue  # "... or is it thirteen", "... is it": a guess, or only a tag; "i got twelve is that how": an answer
        return True
    return False


#: Asking the tutor without a question's word order ("tell me what plus means").
ASKING = re.compile(
    r"\b(tell me|explain|show me|teach me|i don'?t understand|i want to know|i wonder|i don'?t know (what|how|why|if)|i forgot how)\b"
)
#: "not twelve": a number the child rules out, so it is not their answer.
RULED_OUT = re.compile(r"\bnot\s+((?:[a-z0-9.\-]+\s*){1,3})")
#: Words a number may be made of, beside the number words themselves.
_NUMBER_GLUE = {"and", "a", "an", "point", "minus", "negative", "half", "halves", "third", "thirds", "quarter",
                "quarters", "fourth", "fourths", "fifth", "fifths", "tenth", "tenths"}
#: Phrases with a number word in them that are not answers, among them "one" as a pronoun ("no one is
#: looking", "this one is hard", "one of them", "one day"): a child telling something, not answering 1.
IDIOMS = re.compile(r"\b(one more time|one (sec|second|moment|minute)|hold on a (sec|second)|(give me|wait|just) a (sec|second|minute)"
                    r"|(no|every|any|some|this|that|which|each|the other|little|big|last|first|same|right|wrong|new|old|only) one"
                    r"|one (of|day|night|morning|time|by one|another|bit)"
                    # A mark out of a total ("i got 9 out of 10 in my spelling test"), and how often something happened
                    # ("i got shot like ten times in fortnite"): the child telling something, not answering.
                    r"|(got|get|gets|getting|scored|score|scores|had|have) [a-z0-9-]+( [a-z0-9-]+)? out of [a-z0-9]+( [a-z0-9]+)?"
                    # a number that names a thing ("question 4 was harder", "page 12", "year 5"), not an answer
                    r"|(question|page|level|chapter|lesson|round|step|bus|room|year|class|table|set|group|world|stage|wave)"
                    r" (number )?"
                    r"(\d+|one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve|[a-z]+teen|[a-z]+ty( [a-z]+)?)"
                    # the toilet ("i need to go number two"); "i'd go twelve" is a child's answer, so "go" needs "number"
                    r"|go number (one|two|1|2)\b"
                    # how often something happened, said after it with a "like" or "about" ("i died in the game like ten times")
                    r"|(like|about|around|over|nearly|almost|maybe|loads of|at least) [a-z0-9-]+ times$"
                    # "one" after a describing word ("the blue one next to the shop"), a clock time ("at 3 o'clock"),
                    # and someone's age ("my cousin is 17"): the child telling something, not answering
                    r"|(the|a|an) (?!(answer|sum|number|total)\b)[a-z]+ one(?! (hundred|thousand|and|half|third|quarter)\b)"
                    r"|[a-z0-9-]+ ?(o'?clock|oclock|am(?! i\b)|pm|a m|p m)|half (past )?[a-z0-9-]+"
                    # a match's score ("we lost 5-0 at footie", "smashed 5 nil")
                    r"|\d+ ?- ?\d+(?= (at|in|on|against|to|today|yesterday|last|this)\b)|[a-z0-9-]+ nil|nil [a-z0-9-]+"
                    r"|(bed|school|home|lunch|dinner|tea|breakfast|up|starts?|finish(es)?|ends?|leaves?|opens?|closes?|back|practice"
                    r"|training|club|party) (at|by|till|until|after|before) (half (past )?|quarter (past|to) )?[a-z0-9-]+"
                    r"|(my|his|her|our|their|your) (?!(answer|guess|sum|total|number|result|idea|go|try)\b)[a-z]+( [a-z]+)?"
                    r" (is|was|turned|turns|will be|is nearly|is only|just turned|is almost)"
                    r" (\d+|[a-z]+(teen|ty)|one|two|three|four|five|six|seven|eight|nine|ten|eleven|twelve)( (years?|yrs?)( old)?)?"
                    r"|[a-z0-9-]+ times (?=(in|at|on|a|an|every|each|last|this|that|today|yesterday|already|before|now|when|and|but"
                    r"|so|or|i|we|he|she|they|my|the|in a row|running)\b)"
                    # Round 10 (issue 27), a number in the child's own news: how long they need or will be ("5 more minutes",
                    # "back in 1 minute"), how many they got wrong, their age and what follows ("i'm 11 so..."), how many of
                    # something they or we have or did somewhere or sometime ("we scored 5 goals at football", "there are 30
                    # kids in my class"), a range ("between 16 and 18"), counting as far as a number, a thing's own number
                    # ("my locker is number 17")
                    r"|(in|need|needs|another|give me|wait) [a-z0-9-]+ (more )?(minutes?|mins?|seconds?|secs?|hours?)"
                    r"|(got|get|had|have) [a-z0-9-]+ wrong"
                    r"|(i'?m|im|i am) [a-z0-9-]+( and a half(?=$|[ ,])|(?= (so|years?|yrs?|now|nearly|and|but|this|that|it|in year)\b))"
                    r"|(i|we|they)('?ve| have| has)? (got|get|have|had|read|scored|score|won|ate|saw|made|collected|counted) [a-z0-9-]+"
                    r"( [a-z]+){1,2}(?= (in|at|on|this|last|today|yesterday|already|so far|when|off|from)\b)"
                    r"|there (are|were|is|was)( [a-z]+)? [a-z0-9-]+ [a-z]+(?= (in|at) (my|our)\b)"
                    r"|between [a-z0-9-]+ and [a-z0-9-]+"
                    r"|count(ing)?( all the way)?( up)? to [a-z0-9-]+( [a-z0-9-]+)?"
                    r"|(my|our) (?!(answer|guess|sum|total|number|result|idea|go|try)\b)[a-z]+( [a-z']+){0,4}"
                    r" (is|'s) (the )?number [a-z0-9-]+"
                    r")\b")
#: Where a child starts again: a pause mark (not a decimal point), "no", "actually", "sorry", "wait".
CORRECTION = re.compile(r"(?<!\d)[.,]+|[.,]+(?!\d)|\b(?:no|actually|sorry|wait)\b")
_DIGITS = re.compile(r"^-?\d+(?:\.\d+)?$|^-?\d+/\d+$")
#: A hedge before the number, the child pausing after it or not ("maybe sixty", "is it, maybe, sixty?").
_HEDGE = re.compile(r"^(?:(?:like|about|maybe|probably|perhaps|just|um)(?:\s*[.,…]+\s*|\s+))+")


def normalise(text: str) -> str:
    """Lower case, no fillers, one space between words; a final ``?`` kept."""
    lower = text.lower().strip()
    asked = lower.endswith("?")
    lower = lower.replace("’", "'").replace("…", " ")
    lower = _POINT_OH.sub(lambda m: re.sub(r"\boh\b", "zero", m[0]), lower)  # "oh" is a digit there
    lower = FILLERS.sub(" ", lower)
    lower = re.sub(r"[!;:\"()]+", " ", lower)
    lower = re.sub(r"\s+", " ", lower).strip(" ,.?")
    return f"{lower}?" if asked and lower else lower


def _only_number(rest: str) -> float | None:
    """The value when ``rest`` says a number and nothing else ("fifty six", "12", "five and a half")."""
    rest = _HEDGE.sub("", rest.strip())
    words = rest.replace("-", " ").split()
    if not words or not all(w in _NUMBER_GLUE or _DIGITS.match(w) or parse_number(w) is not None for w in words):
        return None
    return _last_said_number(rest)


_PAUSE = r"\s*(?:[.,…]\s*)+"  # a pause mark between words (a decimal point has no space after it)
_UNIT = "one|two|three|four|five|six|seven|eight|nine"
_DIGIT_WORDS = dict(enumerate(_UNIT.split("|"), start=1))
_UNITS_BY_WORD = {word: n for n, word in _DIGIT_WORDS.items()}
_TENS_WORD = "twenty|thirty|forty|fourty|fifty|sixty|seventy|eighty|ninety"
_TEEN = "ten|eleven|twelve|thirteen|fourteen|fifteen|sixteen|seventeen|eighteen|nineteen"
_DECIMAL_DIGIT = rf"{_UNIT}|zero|oh|\d"
#: The digits after a decimal point, where "oh" is nought ("one point oh five" is 1.05), not the
#: filler "oh" that ``normalise`` drops.
_POINT_OH = re.compile(rf"\bpoint(?:[\s,]+(?:{_DECIMAL_DIGIT})\b)+")
#: After a number's last word: no scale or decimal point follows it, pause marks or not ("thirty, three
#: hundred" is a new number, 300, not 33 hundred). One character class, so a run of marks is read once.
_NO_SCALE_AFTER = r"(?![\s.,…]*(?:hundred|thousand)\b)"
_NO_WHOLE_AFTER = r"(?![\s.,…]*(?:hundred|thousand|point)\b)"
_NOT_A_NEW_WHOLE = r"(?![\s.,…]*(?:hundred|thousand|point|and)\b)"
#: A number that goes on after the child's pause: a ten and then its unit ("fifty... six"), a unit and
#: then its scale ("four... hundred"), a hundred and its "and" and what follows ("two hundred... and
#: six", "three hundred and... forty"), and "point" and the digits either side ("one point... seven
#: five"). No number stops on these and starts again so: a child correcting one says the whole number
#: again ("fifty, fifty six", "twelve, no, thirteen").
_GOES_ON = (
    (re.compile(rf"\b({_TENS_WORD}){_PAUSE}({_UNIT})\b{_NO_WHOLE_AFTER}"), r"\1 \2"),
    # ... also as a recogniser writes it, the ten in digits and its unit as a word ("30, three").
    (re.compile(rf"\b([2-9]0){_PAUSE}([1-9]|{_UNIT})\b(?![.,]?\d){_NO_WHOLE_AFTER}"),
     lambda m: str(int(m[1]) + (int(m[2]) if m[2].isdigit() else _UNITS_BY_WORD[m[2]]))),
    (re.compile(rf"\b({_UNIT}|[1-9]|a)(?:{_PAUSE}|\s+)(hundred|thousand)\b"),
     lambda m: f"{_DIGIT_WORDS.get(int(m[1]), m[1]) if m[1].isdigit() else m[1]} {m[2]}"),
    (re.compile(rf"\b(hundred|thousand|[1-9]00)(?:{_PAUSE}and|\s+and{_PAUSE})(?=\s*\w)"), r"\1 and "),
    (re.compile(rf"\b([1-9]00) and\s+([1-9]\d?)\b(?![.,]?\d){_NO_SCALE_AFTER}"), lambda m: str(int(m[1]) + int(m[2]))),
    # ... the hundred in digits and the rest in words, as a recogniser writes it ("200 and six", "300 and, forty").
    (re.compile(rf"\b([1-9]00) and\s+((?:{_TENS_WORD})(?:[\s-]+(?:{_UNIT}))?|{_UNIT}|{_TEEN})\b(?![.,]?\s*\d){_NO_SCALE_AFTER}"),
     lambda m: str(int(m[1]) + int(parse_number(m[2]) or 0))),
    # A part and, after the pause, what it is a part of ("three quarters... of forty").
    (re.compile(rf"\b(half|halves|thirds?|quarters?|fifths?|tenths?){_PAUSE}of\b"), r"\1 of"),
    (re.compile(rf"\b({_UNIT}|zero|nought|\d+){_PAUSE}point\b"), r"\1 point"),
    # The digits after a point said one by one, the child pausing at the point and between them ("one point,
    # seven, five"). A decimal said whole ("one point five, two") ends there: what follows is another number,
    # and so is a digit that opens a whole part or a scale ("one point, five, two point five").
    (re.compile(rf"\bpoint{_PAUSE}((?:{_DECIMAL_DIGIT})(?:(?:{_PAUSE}|\s+)(?:{_DECIMAL_DIGIT}))*)\b(?![.,]?\d){_NOT_A_NEW_WHOLE}"),
     lambda m: "point " + " ".join(re.findall(r"\w+", m[1]))),
    (re.compile(rf"\bpoint{_PAUSE}(?=\w)"), "point "),
    (re.compile(rf"\b(\d+) point (\d+(?: \d\b{_NOT_A_NEW_WHOLE})*)"), lambda m: f"{m[1]}.{m[2].replace(' ', '')}"),
)


def _joined_over_pauses(words: str) -> str:
    """``words`` with a number the child paused inside written whole again ("fifty, six" is "fifty six")."""
    for pattern, joined in _GOES_ON:
        words = pattern.sub(joined, words)
    return words


def _last_said_number(words: str) -> float | None:
    """The number in the last stretch that holds one: a pause or "no" ends a stretch ("fifty... fifty six"),
    unless the number goes on over the pause ("four... hundred")."""
    for stretch in reversed(CORRECTION.split(_joined_over_pauses(words))):
        value = parse_number(stretch)
        if value is not None:
            return value
    return None


#: A sum or a part said over with no result ("seven times eight", "three quarters of forty", "it's 12 plus 5"):
#: the child is working it out (speech-in waits on it as unfinished, and the quiz holds it while they may go
#: on); its last number is what the sum is of, not their answer. A lead-in may come first.
_SUM_ONLY = re.compile(r"^(?:(?:it'?s|it is|so|maybe|like|i think(?: it'?s)?)\s+)*(?P<a>.+?)\s+"
                       r"(?:times|plus|minus|add|take away|divided by|multiplied by|lots of|groups of|of)\s+(?P<b>.+?)$")
_PART = re.compile(r"^((a|one) )?(half|third|quarter|fifth|tenth)$")


def _before_a_sum(words: str) -> str | None:
    """What the child said before a sum with no result that ends ``words`` ("fifty six, seven times eight" gives
    "fifty six,"; "seven times eight" gives ""), or None when ``words`` does not end on one."""
    said = _joined_over_pauses(words).rstrip(" .,?…")
    start = max((m.end() for m in CORRECTION.finditer(said)), default=0)
    found = _SUM_ONLY.match(said[start:].strip())
    if found is None or _only_number(found["b"]) is None:
        return None
    if _only_number(found["a"]) is None and not _PART.match(found["a"]):
        return None
    return said[:start]


def _drop_ruled_out(words: str) -> str:
    """Remove "not twelve" so that "thirteen, not twelve" answers 13."""

    def drop(match: re.Match[str]) -> str:
        parts = match.group(1).split()
        for n in range(len(parts), 0, -1):
            # Only a number said right after "not": "not sure. maybe twenty" rules out nothing.
            if _only_number(" ".join(parts[:n])) is not None:
                return " " + " ".join(parts[n:]) + " "
        return match.group(0)

    return RULED_OUT.sub(drop, words)


#: Number words long enough that one slip of spelling by ear ("sevunteen", "fourten", "twnety") still names only them.
_LONG_NUMBERS = ("thirteen", "fourteen", "fifteen", "sixteen", "seventeen", "eighteen", "nineteen", "twenty", "thirty",
                 "forty", "fifty", "sixty", "seventy", "eighty", "ninety", "hundred", "thousand")
#: English words one letter from a long number word, which stay themselves.
_NEAR_NUMBERS = frozenset({"thirsty", "weighty", "mighty", "tweety", "seventh", "eighth", "sixth", "fifth", "severn", "forth",
                           "forte", "forts", "fifths", "sixths", "nifty", "silty", "foray", "footy", "hundreds", "thousands"})


def _one_slip(word: str, number: str) -> bool:
    """Whether ``word`` is ``number`` with one letter changed, added, dropped, or two side by side swapped."""
    if word == number or abs(len(word) - len(number)) > 1:
        return False
    if len(word) == len(number):
        diff = [i for i in range(len(word)) if word[i] != number[i]]
        return len(diff) == 1 or (len(diff) == 2 and diff[1] == diff[0] + 1
                                  and word[diff[0]] == number[diff[1]] and word[diff[1]] == number[diff[0]])
    short, long_ = sorted((word, number), key=len)
    return any(long_[:i] + long_[i + 1:] == short for i in range(len(long_)))


#: A teen said as two words, as a recogniser may split it ("seven teen"), and a ten ("six ty").
_SPLIT_NUMBER = re.compile(r"\b(thir|four|fif|six|seven|eigh|eight|nine) (teen|ty)\b")
_JOINED = {"eight teen": "eighteen", "eigh ty": "eighty", "eight ty": "eighty", "four ty": "forty"}


def respell_numbers(said: str) -> str:
    """``said`` with a long number word spelt by ear put right ("sevunteen" is "seventeen", "seven teen" is "seventeen"),
    other words as they were."""
    said = _SPLIT_NUMBER.sub(lambda m: _JOINED.get(m.group(), m.group().replace(" ", "")), said)

    def mend(match: re.Match[str]) -> str:
        word = match.group()
        if word in _NEAR_NUMBERS or parse_number(word) is not None:
            return word
        return next((n for n in _LONG_NUMBERS if _one_slip(word, n)), word)

    return re.sub(r"[a-z]{5,}", mend, said)


def classify(text: str) -> Intent:
    """Classify what the child said; see the module docstring for the order of the rules."""
    said = respell_numbers(normalise(text))
    if not said or not re.search(r"\w", said):
        return Intent("dont_know" if ONLY_THINKING.match(text.lower().strip()) else "unclear")
    words = said.rstrip("?")
    for request, pattern in REQUESTS:
        if pattern.search(words) and not (request == "hint" and HELPS.search(words)) \
                and not (request == "repeat" and again_in_a_question(words)):
            return Intent("request", request=request)
    if ASKING.search(words) or WHAT_IF.search(words) or asks_after_a_lead(POLITE.sub("", words)):
        return Intent("question")
    # "this one" is no number: "I really don't know this one" does not know (it was unclear).
    # A pause inside it ("I really don't, know this one") is still not knowing.
    if DONT_KNOW.search(re.sub(r"[,.]+", " ", words)) and parse_number(IDIOMS.sub(" ", words)) is None:
        return Intent("dont_know")
    guess = TENTATIVE.match(said)
    if guess and (value := _only_number(_TRAIL.sub("", guess.group("rest")))) is not None:
        return Intent("answer", value)
    if OFF_TOPIC.search(words):
        return Intent("off_topic")
    opened = POLITE.sub("", words)  # "sorry what's a fraction", "miss how do you carry"
    # "When you take four from twelve you get eight": a condition and its result, no question ("when do i...", "when is..."
    # ask one).
    started = QUESTION_START.match(opened) and not re.match(r"^(when|whenever) (i|you|we|they|he|she|it|my|the)\b", opened)
    if said.endswith("?") or started or ENDS_ASKING.search(words):
        if started or QUESTION_INSIDE.search(words) or parse_number(words) is None:
            return Intent("question")
    if TAG.search(words) and QUESTION_INSIDE.search(words) or COMPARED.match(words):
        return Intent("question")
    before = _before_a_sum(words)  # a sum said with no result after the answer ("56, seven times eight") is no answer
    value = _last_said_number(_drop_ruled_out(IDIOMS.sub(" ", words if before is None else before)))
    if value is not None:
        return Intent("answer", value)
    return Intent("unclear")

