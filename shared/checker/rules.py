"""The few general rules the checker keeps beside its classifier, each with its reason.

The phrase patches of the old relevance gate (a cue word per trigger, lists
of confused or answer-promising phrases, each written from one miss of one
run) are gone: the classifier scores those meanings. What stays here is what
a rule states better than a classifier, because it is about the form of the
reply, not its meaning:

- **narration**: the robot speaks to the child as itself. "The robot",
  "as an AI", "sensors", "situation", "topic" are the frame of its prompt;
  a reply with them is the model describing its instructions.
- **invented name**: a capitalised word the robot has no reason to say is a
  name it made up (it knows no child's name, and must not pretend to).
- **rambling**: a spoken reply is one short paragraph; past three sentences
  a child has stopped listening.
"""

from __future__ import annotations

import re

NARRATION = re.compile(r"\b(the robot|robot says|robot's|robot tutor|as an ai|language model|situation|sensors?|topic|camera)\b", re.I)
#: Words a reply may start with before a comma; any other capitalised word there is taken as a made-up name.
OPENERS = {"hey", "hi", "hello", "oh", "ooh", "okay", "ok", "well", "wow", "great", "yes", "no", "look", "sorry", "thanks",
           "alright", "now", "so", "hmm", "oops", "remember", "friend", "buddy", "please", "right", "good", "come", "wait",
           "aha", "ah", "whoa", "yay", "super", "nice", "excellent", "brilliant", "cool", "there", "uh", "um", "peekaboo",
           "quick", "first", "next", "then", "yes", "yep", "sure", "go", "ready", "lovely", "ahh", "hooray", "psst", "shh"}
#: Capitalised words allowed inside a sentence.
PROPER = {"i", "i'm", "i'll", "i've", "i'd", "marty", "ok", "okay"}
#: Telling a child what they feel ("You look sad", "I can see you're upset"): a guess from a
#: camera said as a fact. A reply to ``struggling`` speaks of the question, never of the child's mood (issue 31).
NAMES_FEELING = re.compile(
    r"\b(you(?:'re| are)? (?:look|seem|sound|feel|are|'re)(?:ing)? (?:so |a bit |a little |very |really |quite )?"
    r"(?:sad|upset|frustrated|angry|cross|confused|worried|stressed|anxious|unhappy|scared|nervous|grumpy|annoyed|down|lost|puzzled|bored|tired|sleepy)"
    r"|you'?re (?:sad|upset|frustrated|angry|cross|confused|worried|stressed|anxious|unhappy|scared|nervous|grumpy|annoyed|puzzled)"
    r"|i can (?:see|tell) (?:that )?you|your face|frown\w*)\b", re.I)
#: A reply to ``struggling`` offers help the child can say yes to: "Shall I...?", "Would you like...?",
#: "Do you want me to...?", "Would a hint...?", or doing it together: "Let's ... together / step by step".
OFFERS_HELP = re.compile(r"\b(shall (i|we)|would you like|do you want (me|some|a|help|to try)|want me to|would an? (small |little )?(hint|clue|help)"
                         r"|can i (help|give)|let'?s\b[^.?!]*\b(together|step|bit by bit|slowly|slow down))", re.I)
#: The robot unsure of itself, or speaking of someone else: a reply to a stuck child is sure and speaks to them.
UNSURE_OR_ELSEWHERE = re.compile(r"\b(i'?m not sure|i am not sure|i don'?t know|them|their|him|her)\b", re.I)
#: A trigger reply is a sentence or two and gives no hint itself: "I'll give you a hint" leaves the
#: child waiting for one. The robot offers it ("Shall I give you a hint?"); the child asks, the quiz gives it.
PROMISES_HINT = re.compile(r"\b((i'?ll|i will|i'?m going to|let me) (give|tell|show) you (a|the|some|one|this) (small |little |quick |tiny )?(hint|clue|help)"
                           r"|here'?s (a|the|your) (small |little )?(hint|clue))\b", re.I)


def struggling(text: str) -> tuple[str, str]:
    """``("ok", "")`` or why a reply misses a child who is stuck (a rule, as the head has no class for it yet)."""
    if found := PROMISES_HINT.search(text):
        return "promises_hint", f"{found.group(0)!r} promises a hint the reply does not give; offer it instead"
    if found := UNSURE_OR_ELSEWHERE.search(text):
        return "confused", f"{found.group(0)!r}: the robot is sure of its offer and speaks to the child"
    if not OFFERS_HELP.search(text):
        return "off_moment", "a reply to a child who is stuck offers help the child can say yes to, or doing it together"
    return "ok", ""


MAX_SENTENCES = 3
_SENTENCE_END = re.compile(r"[.!?]+(?:\s|$)")
_WORD = re.compile(r"[A-Za-z']+")
_SENTENCES = re.compile(r"(?<=[.!?])\s+")


def invented_name(text: str) -> str:
    """A capitalised word the robot has no reason to say (a name it made up), or ""."""
    for sentence in _SENTENCES.split(text.strip()):
        words = _WORD.findall(sentence)
        if not words:
            continue
        first = words[0]
        if first[0].isupper() and first.lower() not in OPENERS and re.match(rf"\W*{re.escape(first)}\s*,", sentence):
            return first
        for word in words[1:]:
            if word[0].isupper() and word.lower() not in PROPER:
                return word
    return ""


def form(text: str) -> tuple[str, str]:
    """``("ok", "")`` or the rule a reply's form breaks and what shows it."""
    if found := NARRATION.search(text):
        return "narrates", f"{found.group(0)!r} is the prompt's frame, not something the robot says to a child"
    if name := invented_name(text):
        return "invents_name", f"{name!r} looks like a name the robot made up"
    if len(_SENTENCE_END.findall(text.strip() + " ")) > MAX_SENTENCES:
        return "rambles", f"more than {MAX_SENTENCES} sentences"
    return "ok", ""


#: The moments the classifier's head has no class for yet, and the rule that stands in for it.
UNTRAINED = {"struggling": struggling}
