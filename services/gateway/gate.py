"""The relevance gate: a reply that passed the validator must also address its
trigger before the robot says it (issue 15).

Small models write fluent sentences that miss the moment: they greet a child
by a name they made up, read out or solve the sum, describe the scene as a
narrator, or chat about nothing. The gate refuses those, and a reply with no
cue of its trigger type; the responder then retries and in the end falls back.

This is a run-time rule, deliberately apart from the evaluation's judge
(``heedful eval relevance``), which keeps its own rubric, and from the hand
labels in the issue's note: the gate is never graded by itself.
"""

from __future__ import annotations

import re

from heedful.shared.validation import Verdict

#: Words and phrases that show a reply is about its trigger: stems, matched at a word start.
CUES: dict[str, tuple[str, ...]] = {
    "hand_raised": ("hand", "question", "ask", "say", "tell", "listen", "speak", "talk", "your turn", "go ahead", "all ears"),
    "face_absent": ("see you", "see your face", "where", "come back", "there?", "hiding", "hide", "lost sight", "in front",
                    "miss you", "peekaboo", "back here"),
    "no_answer": ("time", "guess", "try", "have a go", "give it a go", "think", "again", "repeat", "hint", "answer", "rush", "hurry",
                  "help", "stuck", "sure", "tricky", "you can do it"),
    "head_turned": ("look", "eyes", "over here", "this way", "focus", "attention", "turn", "watch", "caught your eye", "see me"),
    "no_movement": ("still", "okay", "ok", "all right", "alright", "stretch", "wave", "wiggle", "move", "awake", "with me",
                    "sleep", "tired", "shake", "jump", "wake"),
    "struggling": ("tricky", "hard", "help", "hint", "clue", "together", "step", "slow", "rush", "hurry", "breath", "fine",
                   "okay", "ok", "doing", "mistake", "figure", "look at", "another look", "practice", "learn", "no worries",
                   "let's", "let us", "shall we", "try"),
}
#: What a reply must also offer, beyond noticing: for a child who sat still, a
#: move or a check on them (not "You are very still. Let's do a multiplication!").
OFFERS: dict[str, tuple[str, ...]] = {
    "no_movement": ("okay", "ok", "all right", "alright", "stretch", "wave", "wiggle", "move", "moving", "awake", "with me",
                    "shake", "jump", "dance", "wake", "tired", "stand", "arms", "fingers", "hands up", "feel"),
    # For a child who is stuck (issue 31): help, a hint or doing it together, not just sympathy.
    "struggling": ("help", "hint", "clue", "together", "step", "with me", "different way", "again", "another look",
                   "look at it", "break it", "start"),
}
#: Telling a child what they feel ("You look sad", "I can see you're upset"): a guess from a
#: camera said as a fact. A reply to ``struggling`` speaks of the question, never of the child's mood.
NAMES_FEELING = re.compile(
    r"\b(you(?:'re| are)? (?:look|seem|sound|feel|are|'re)(?:ing)? (?:so |a bit |a little |very |really |quite )?"
    r"(?:sad|upset|frustrated|angry|cross|confused|worried|stressed|anxious|unhappy|scared|nervous|grumpy|annoyed|down|lost|puzzled|bored|tired|sleepy)"
    r"|you'?re (?:sad|upset|frustrated|angry|cross|confused|worried|stressed|anxious|unhappy|scared|nervous|grumpy|annoyed|puzzled)"
    r"|i can (?:see|tell) (?:that )?you|your face|frown\w*)\b", re.I)


def _stems(words: tuple[str, ...]) -> re.Pattern[str]:
    """Any of ``words``, matched at a word start."""
    return re.compile(r"\b(" + "|".join(re.escape(w) for w in words) + ")", re.I)


_CUES = {kind: _stems(cues) for kind, cues in CUES.items()}
_OFFERS = {kind: _stems(offers) for kind, offers in OFFERS.items()}
#: Words a reply may start with before a comma; any other capitalised word there is taken as a made-up name.
OPENERS = {"hey", "hi", "hello", "oh", "ooh", "okay", "ok", "well", "wow", "great", "yes", "no", "look", "sorry", "thanks",
           "alright", "now", "so", "hmm", "oops", "remember", "friend", "buddy", "please", "right", "good", "come", "wait",
           "aha", "ah", "whoa", "yay", "super", "nice", "excellent", "brilliant", "cool", "there", "uh", "um", "peekaboo"}
#: Capitalised words allowed inside a sentence.
PROPER = {"i", "i'm", "i'll", "i've", "i'd", "marty", "ok", "okay"}
#: Signs that the model is working the sum, reading the question out or narrating.
SUMS = re.compile(r"\d|=|\b(plus|minus|times|divided|multiplied|equals?|sum of|answer is\s+\w+|is the answer)\b", re.I)
NARRATION = re.compile(r"\b(the robot|robot says|robot's|robot tutor|as an ai|language model|situation|sensors?|topic)\b", re.I)
#: The robot speaking of itself as if it were the child: "my hand is up", "I'm not sleeping", "I'm not sure",
#: "tell you my best guess", "I have a guess", "I'm so tired" (all seen from gemma-3-270m in demo runs).
SELF_CONFUSED = re.compile(r"\b(my hand|i'?m not (sure|sleeping)|i am not (sure|sleeping)|let me (try|think|guess)|i'?ll guess|i can'?t wait"
                           r"|my (best )?guess|i (have|had|can|will|could) (a )?guess|i'?m (so )?tired)\b", re.I)
#: Words that judge an answer: wrong for a child who has not answered yet.
JUDGES_ANSWER = re.compile(r"\b(try (it )?again|that'?s (right|correct|wrong)|you'?re (right|wrong)|you are (right|wrong)|well done|good job|you got it"
                           r"|is (this|that|it) (right|correct)|is that your answer)\b", re.I)
#: A trigger reply is one sentence or two and gives no hint itself: "I'll give you a hint" leaves the
#: child waiting for one. A reply to ``struggling`` offers it ("Shall I give you a hint?"); the child
#: asks and the quiz gives the bank's hint.
PROMISES_HINT = re.compile(r"\b((i'?ll|i will|i'?m going to|let me) (give|tell|show) you (a|the|some|one|this) (small |little |quick |tiny )?(hint|clue|help)"
                           r"|here'?s (a|the|your) (small |little )?(hint|clue))\b", re.I)
#: The robot promising or claiming the answer: "I will tell you the answer", "I know the answer".
PROMISES_ANSWER = re.compile(r"\b((tell|give|show) you the answer|i know the answer|the answer for you)\b", re.I)
#: A raised hand is the child's turn to speak: the robot asking its own question misses it.
TAKES_THE_TURN = re.compile(r"\b(let me ask|let'?s ask you|let us ask you|i (will|want to|'ll) ask you|i have a question for you)\b", re.I)
MAX_SENTENCES = 3
_SENTENCE_END = re.compile(r"[.!?]+(?:\s|$)")
_WORD = re.compile(r"[A-Za-z']+")
_SENTENCES = re.compile(r"(?<=[.!?])\s+")


def check(kind: str, text: str) -> Verdict:
    """Whether a validated reply addresses a trigger of type ``kind``; ``text`` comes back when it does."""
    if found := SUMS.search(text):
        return Verdict("does_sum", found.group(0))
    if found := NARRATION.search(text):
        return Verdict("narrates", found.group(0))
    if name := invented_name(text):
        return Verdict("invents_name", name)
    if found := SELF_CONFUSED.search(text):
        return Verdict("confused", found.group(0))
    if found := PROMISES_ANSWER.search(text):
        return Verdict("promises_answer", found.group(0))
    if kind == "no_answer" and (found := JUDGES_ANSWER.search(text)):
        return Verdict("judges_no_answer", found.group(0))
    if kind == "struggling" and (found := NAMES_FEELING.search(text)):
        return Verdict("names_feeling", found.group(0))
    if kind == "struggling" and (found := PROMISES_HINT.search(text)):
        return Verdict("promises_hint", found.group(0))
    if kind == "hand_raised" and (found := TAKES_THE_TURN.search(text)):
        return Verdict("takes_the_turn", found.group(0))
    if len(_SENTENCE_END.findall(text.strip() + " ")) > MAX_SENTENCES:
        return Verdict("rambles", f"more than {MAX_SENTENCES} sentences")
    # The moment is named first: a reply that opens on something else ("I think that
    # question is not right for you. Can we look...") has wandered off before it gets there.
    if not _CUES[kind].search(opening(text)):
        return Verdict("off_trigger", f"its first sentence says nothing about {kind.replace('_', ' ')}")
    if kind in _OFFERS and not _OFFERS[kind].search(text):
        return Verdict("off_trigger", f"it offers nothing for {kind.replace('_', ' ')}")
    return Verdict("ok", text=text)


def opening(text: str) -> str:
    """The reply up to its first sentence of three words or more ("Hello? I can't see you." whole)."""
    taken = []
    for sentence in _SENTENCES.split(text.strip()):
        taken.append(sentence)
        if len(_WORD.findall(sentence)) >= 3:
            break
    return " ".join(taken)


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
