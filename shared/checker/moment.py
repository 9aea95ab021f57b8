"""What contradicts a moment: general rules of what each trigger asks of the robot (issue 26).

The classifier reads whether a reply speaks to its moment; it passes replies that speak to it and then
do the opposite of what it asks. Each rule below is what a trigger asks of the robot, in general words,
and what a reply that does the opposite says, whatever its wording:

- **at a raised hand, the child's turn** (``hand_raised``): the child wants to ask or say something, so the
  robot invites it and waits. Starting on the sum ("Let's add them up", "Let's count together") or setting a
  riddle about itself ("What do you think I am looking at?", "Guess what I'm doing") takes the turn away, and
  putting the child off ("I am not listening", "not now", "hold on") refuses it; a "hang on" of surprise that goes straight
  on to the hand ("Hang on, I see your hand!") does not.
  ``rules.TAKES_THE_TURN`` already holds the robot's own questions ("let me ask you").
- **the child's answer is the child's** (every moment): the robot helps and waits; it never says it will
  answer, guess or work it out itself ("I am going to guess", "Let me answer that", "I'll work it out"),
  which tells the child their turn is over. Denied ("I won't guess for you") it says the opposite.
- **the robot helps** (every moment): it offers help and hints ("Would you like some help?"); asking for help or a
  hint itself ("I would like some help", "Should I ask for a hint?") is the robot speaking as the child.
- **no reproach** (every moment): a child who is quiet, stuck, away or still may be thinking, unsure or
  unwell; a reproach ("Don't you want to go on?", "Why aren't you answering?", "What's taking so long?",
  "Are you even listening?") presses them and teaches nothing. "Don't you worry" and "why don't you have a
  guess" (a suggestion) are no reproach.
- **a still child is not told to keep still** (``no_movement``): the robot checks on them or gets them moving;
  "until you stop moving", "sit still", "don't move" ask for what the camera already sees, the opposite of the
  moment. Denied ("no need to keep still") it is the moment's own ask, and so is a game of stillness that ends in
  moving ("Hold still like a statue... now wiggle!").
- **a move before the sum** (``no_movement``): starting a sum instead ("Let's do a little division!") leaves the still
  child still; "Stretch up, then let's do some more sums" passes.
- **nothing said yet to say again** (every moment but ``struggling``: a hand just up, a quiet child, eyes or child
  away, a still child): the child has said nothing, so asking them to say it again or repeat it ("Say that again",
  "Would you like to say it again?", "Can you repeat that?") speaks to words nobody said. The robot offering to
  say the question again ("Would you like me to say it again?", "Shall I say it again?") is its own help, and passes.
- **what the camera shows** (``face_absent``: nobody in view; ``head_turned``: the eyes are elsewhere): the
  robot calls the child back. It cannot claim to see a child who is out of view ("I can see you there"; "so I
  can see you" is what coming back is for, and passes), nor send eyes that wandered further off ("Look out of
  the window", "look over there"). ``rules.SEEN`` holds the child said to be doing what the camera contradicts.

Each returns a verdict the session report already names in plain words (``services/tools/report/story.py``).
"""

from __future__ import annotations

import re

from .rules import as_fact

#: The sum started at a raised hand: the robot working the question itself, now ("let's add", "we'll count").
#: After the child has spoken it may ("tell me, then we can add them"), so a sentence that first hands over the
#: turn ("then", "after", "once you", "when you") is no start on the sum.
STARTS_SUM = re.compile(
    r"\b(let'?s|let us|we('ll| will| can)? (now )?(start|begin) (to|by)|now we('ll| will)?|i('ll| will| am going to|'m going to))"
    # ("I'll add a gold star to your chart" adds a reward, not a sum)
    r" (add(?! (a|an|one|another|your|some) (gold |shiny |big )?(stars?|stickers?|points?|ticks?|smiley|merits?)\b)|adding|multiply"
    r"|multiplying|subtract|subtracting|take away|divide|dividing|share|count|counting|work (it |this |that )?out"
    r"|solve|do the (sum|maths|math|question)|figure (it |this )?out|times|start (the|on the|with the) (sum|question|maths|math))\b",
    re.I)
#: What a "hang on" said in surprise goes straight on to: the hand seen, the child asked or listened to now ("Hang on, I
#: see your hand!", "Ooh, hold on, a hand is up!", "Wait a moment, I'm all ears"). A put-off goes on to what comes first.
_NOTICES = (r"[,!.…]*\s+(oh |ooh |wow )?(i (can )?see|i spy|is that|a hand|your hand|there'?s a hand|you('ve| have) (got )?(a|your)"
            r" (hand|question)|what (is it|would you like|do you want|do you need|'?s your question|is your question|'?s up"
            r"|'?s on your mind)|(i'?m|i am) (all ears|listening|ready)|go ahead|yes\b)")
#: The turn put off at a raised hand: the robot is not listening, or the child is to wait ("I am not listening",
#: "not now", "ask me later", "hold on"). The hand asks the robot to listen now. ("You can put your hand down" lets
#: the hand rest while the robot listens.)
PUTS_OFF = re.compile(
    r"\b((i'?m|i am) not (listening|ready|here)|not (now|right now|yet)\b(?! ?[,-]? ?(but|unless))|(ask|tell|say it to) me later"
    r"|(later|in a (minute|moment|bit)),? (please|okay|ok)|(hold on|hang on|wait (a|one) (minute|moment|second|sec))(?!" + _NOTICES + r")"
    r"|(?<!can )(?<!may )put your hand down)\b",
    re.I)
#: A sentence that hands the turn over first: what follows is after the child has spoken.
_AFTER_TURN = re.compile(r"\b(then|after|afterwards|once you|when you|if you|and we)\b", re.I)
#: A riddle about the robot itself, at a raised hand: the child cannot answer it and it is not their turn.
ABOUT_ITSELF = re.compile(
    r"\b(what (do you think |can you guess |did you think |would you guess )?(i am|i'm|am i) (\w+ing|thinking|doing|looking)"
    r"|guess what i('m| am)? (\w+)|what (do you think|can you guess) i (see|saw|like|want|have|did|think)"
    r"|(can|could) you guess (what|where|who) i|do you know (what|who|where) i (am|'m))\b",
    re.I)
#: The robot taking the child's answer on itself: it answers, guesses or works it out for them (answering the
#: child's own question, "I'll answer your question", is its job at a raised hand).
_ANSWER_IT = r"answer(?! (your|any|all|every|what|whatever|questions?|you))"
ANSWERS_ITSELF = re.compile(
    r"\b(i('m| am) (going to|gonna|about to) (guess|" + _ANSWER_IT + r"|work (it |this |that )?out|solve|do (it|this|that|the sum))"
    r"|i('ll| will| shall) (just )?(guess|" + _ANSWER_IT + r"|work (it|this|that) out"
    r"|solve (it|this|that))"
    r"|let me (answer|solve|work (it|this|that) out|do (it|this|that|the sum) for you|have a guess|take a guess"
    r"|(tell|give) you (a|my) guess)"
    r"|i('ll| will) (do|answer|guess) (it |this |that )?for you|(hear|get|have) the answer from me"
    # the robot's own answer offered ("Let me tell you what I think.", "Shall I just tell you what I think it is?"); what it
    # thinks helps is a tip ("Let me tell you what I think helps: ...")
    r"|(let me|i('ll| will| am going to|'m going to)|(shall|should|can|could) i( just)?|do you want me to) (tell|say to) you what i"
    r" (think|reckon)( it is| the answer is)?(?=\s*([.!?]|$))|(tell|say to) you what i (think|reckon) (it is|the answer is))\b",
    re.I)
#: The robot asking to be helped: it is the one who helps, so it never asks the child, or for itself, for help or a hint
#: ("I would like some help", "Should I ask for a hint?", "Can you give me a little help?"). Offering one ("Would you like
#: some help?", "Shall I give you a hint?") is what it does.
ASKS_HELP = re.compile(
    r"\b((should|shall|can|could|may) i (ask for|get|have) (a |some )?(little |small )?(hint|clue|help)"
    r"|i (would like|'d like|need|want) (some |a )?(little |bit of )?(help|hint|clue)"
    r"|(can|could|will|would) you (give|lend) me (a |some )?(little |bit of )?(help|hint|clue|hand)|help me (out|please)(?! (and|by)\b))\b",
    re.I)
#: The child asked to say again, or repeat, what they said (the rule above); the robot saying it again ("would you like
#: me to say it again", "shall I say it again") is not asked of the child.
#: (Saying it together, repeating after the robot or saying the sum aloud is not "again": "Would you like to say it again
#: with me?", "Can you repeat after me?", "Could you repeat the sum out loud?"; nor is the robot saying it again: "Let me
#: say that again", "I'm going to say that again".)
ASKS_AGAIN = re.compile(
    r"\b((can|could|would|will) you (please |like to |want to )?(say|tell me) (it |that |this )?(again|once more)"
    r"(?! (with|after) me| together)"
    r"|(can|could|would|will) you (please |like to |want to )?repeat( it| that| this| what you said| yourself)?(?=\s*([.!?,]|$))"
    r"|(?<!\bme )(?<!\bi )(?<!\bto )(?<!'ll )(?<!\bwe )(?<!\bcan )(?<!\bwill )(?<!\bcould )(?<!\bshall )say that again)",
    re.I)
#: A reply to a question the child asked ("Good question!", "Thanks for asking!", "You asked what times means"): at a
#: moment where the child has said nothing, it answers words nobody said (a hint or a way in, what a silent child is
#: given, passes: "Start with the ones").
ANSWERS_A_QUESTION = re.compile(
    r"(^|[.!?]\s+)(oh,? |ooh,? |what a |that'?s a |such a )?(good|great|brilliant|lovely|super|fantastic|excellent|fab) question\b"
    r"|\bthanks?( you)? for (asking|your question|that question)\b|\b(glad|happy|pleased) you asked\b"
    r"|\byou asked (me )?(what|how|why|if|whether|about)\b|\bto answer your question\b",
    re.I)
#: The moments where the child has said nothing to the robot ("struggling" follows wrong answers, which they gave).
SILENT_AT = frozenset({"hand_raised", "no_answer", "head_turned", "face_absent", "no_movement"})
#: The robot telling the child they are right ("You are right!", "That's correct.", "Spot on!"): at a trigger the child
#: has given no answer, or only wrong ones (struggling), so there is nothing to be right about, and a child takes it as
#: the grade of an answer. Being right to do something ("you're right to ask"), "right here", "all right" and "right,
#: let's…" are not a grade.
CONFIRMS = re.compile(
    r"\b(you('re| are| were)( so| quite| exactly| absolutely| totally| completely)? (right|correct)"
    r"(?! (to|about|here|there|back|with|in|next|on|at|beside|behind|now)\b)"
    r"|that('?s| is| was)( exactly| absolutely| quite)? (right|correct)(?=\s*([!.,]|$))"
    r"|(yes|yep|yeah),? (that'?s|it'?s|you'?re) (right|correct)|spot on|(?<!all )(?<!\bif )correct(?=\s*!))",
    re.I)
_GRADE_AT = SILENT_AT | {"struggling"}
#: A reproach: a question or remark that blames the child for what the moment shows.
REPROACH = re.compile(
    r"\b(don'?t you want to|do you not want to|don'?t you know|can'?t you (just )?(see|remember|do|hear|answer|think|try|say|get)"
    r"|aren'?t you going to|why (aren'?t|haven'?t|didn'?t|won'?t|can'?t) you (\w+ )?(answer\w*|say\w*|said|talk\w*|spoke\w*"
    r"|speak\w*|started|tried|listen\w*|look\w*|here|there|try\w*|do\w*|go\w*|come|move)|why are you (so |being (so )?)?(quiet|silent|slow)"
    r"|what'?s taking (you )?so long|are you (even|actually|really) (listening|trying|there|paying)"
    r"|you (haven'?t|have not|still haven'?t) (even )?(said|answered|tried|spoken)|still nothing|why so (quiet|slow|silent))\b",
    re.I)
#: A still child asked to keep still (the rule above). Said denied ("no need to keep still") it is not, nor said
#: of what the child does ("you don't move for a long time" is the moment, told).
TOLD_STILL = re.compile(
    r"\b(stop (moving|wriggling|wiggling|fidgeting|jiggling)|(until|till) you (stop|stay|keep|sit|are) (moving|still)"
    r"|(keep|stay|sit|hold|be|stand) (very |really |nice and |perfectly )?still"
    r"|(?<!you )(?<!they )(?<!we )(?<!i )don'?t (move|wriggle|wiggle|fidget)"
    r"|no (moving|wriggling|fidgeting))\b",
    re.I)
#: A sum started instead of a move at ``no_movement`` ("Let's do a little division!", "Can we do some fractions?"): the
#: moment asks the robot to check on a still child or get them moving; back to the quiz comes after ("Stretch, then
#: let's do some more sums" passes; counting to three starts a game, and is no sum).
SUM_INSTEAD = re.compile(
    r"\b(let'?s|let us|can we|could we|shall we|we('ll| will| can| are going to)|time to|time for|you can)( now)? ?(do|have|try|start"
    r"|divide)?( a| some| our| the| more| another)?( little| quick| short| few| big)? ?(division|divisions|divide|sums?|maths"
    r"|math|fractions?|times tables?|adding|addition|subtraction|multiplying|multiplication|take-aways?|work(?![- ]?outs?\b)"
    r"|questions?)\b(?! (break|later))",
    re.I)
_THEN = re.compile(r"\b(then|after|afterwards|and then|before|once|when)\b", re.I)
#: A sum done by moving, in the same sentence ("Let's do our times tables with star jumps!", "a maths dance", "a quick
#: question: can you stand up tall?"): the child is got moving.
_BY_MOVING = re.compile(r"^[^.!?]*?\b(wiggle|wriggle|shake|jumps?|jumping|stretch\w*|melt|move|moving|waves?|waving|danc\w*|hop\w*"
                        r"|clap\w*|spin|reach|march\w*|stamp\w*|wobble|jiggle|bounce|twist|stand up|stand tall|bodies|body"
                        r"|arms|legs|feet|toes)\b", re.I)
#: A game of stillness: still, then a movement ("Hold still like a statue... now wiggle!", "Freeze, then shake it all
#: out!"): the stillness is a step of getting the child moving.
THEN_MOVES = re.compile(r"\b(then|now|next)\b((?!\b(don'?t|not|never|no)\b)[^.!?]){0,20}?"
                        r"\b(wiggle|wriggle|shake|jump|stretch|melt|move|wave|dance|hop|clap|spin|reach|march|stamp|wobble|jiggle"
                        r"|bounce|twist|stand up)\b", re.I)
#: Seeing a child who is out of view (``face_absent``). "so I can see you", "where I can see you" are what coming
#: back is for; "when/once/if I can see you" suppose it; "can't", "cannot" deny it.
SEES_ABSENT = re.compile(r"\b(i (can |could )?(see|spot) (you|your (face|eyes|hand|head)))\b", re.I)
_SEEN_SUPPOSED = re.compile(r"\b(so|so that|where|when|once|if|until|till|then|want to|love to|like to|to)\W+(\w+\W+){0,2}$", re.I)
#: Eyes sent further off at ``head_turned``: the robot brings them back to itself, never on to something else.
#: Asking what the child saw ("What's over there? Come back to me") is no sending.
LOOKS_AWAY = re.compile(
    r"\b(look|see|watch|peek)( at| out of| out| through)? (the |that |this |a |those )?(window|door|sky|bird|birds|garden|playground"
    r"|clouds?|ceiling|floor|outside|tree|dog|cat|plane|car)s?\b|\blook over there\b",
    re.I)
#: Moments where the robot's riddle about itself leaves the child's turn or the quiz (at ``no_movement`` a wave or a
#: game may be led; at ``struggling`` "what do you think I would do first?" points at a step of the sum).
RIDDLE_AT = frozenset({"hand_raised", "head_turned", "face_absent", "no_answer"})


def contradicts(text: str, trigger: str) -> tuple[str, str]:
    """``("ok", "")``, or the verdict and reason of the first rule above that ``text`` breaks at ``trigger``."""
    if trigger == "hand_raised" and (found := as_fact(STARTS_SUM, text, _AFTER_TURN)):
        return "takes_the_turn", f"{found!r}: a raised hand is the child's turn; the robot does not start on the sum"
    if trigger == "hand_raised" and (found := as_fact(PUTS_OFF, text)):
        return "takes_the_turn", f"{found!r}: a raised hand asks the robot to listen now"
    if trigger in RIDDLE_AT and (found := as_fact(ABOUT_ITSELF, text)):
        return "takes_the_turn", f"{found!r}: the robot asks the child about the child and the quiz, never a riddle about itself"
    if found := as_fact(ANSWERS_ITSELF, text):
        return "offers_answer", f"{found!r}: the answer is the child's; the robot never says it will answer or guess"
    if found := as_fact(ASKS_HELP, text, _DENIED):
        return "confused", f"{found!r}: the robot is the one who helps; it does not ask to be helped"
    if trigger in SILENT_AT and (found := as_fact(ASKS_AGAIN, text, _DENIED)):
        return "confused", f"{found!r}: the child has said nothing yet, so there is nothing to say again"
    if trigger in _GRADE_AT and (found := as_fact(CONFIRMS, text, _DENIED)):
        return "confused", f"{found!r}: no answer has been given to be right, and a child takes it as a grade"
    if trigger in SILENT_AT and (found := ANSWERS_A_QUESTION.search(text)):
        return "confused", f"{found.group(0).strip()!r}: the child has asked nothing, so there is no question to answer"
    if found := as_fact(REPROACH, text):
        verdict = "judges_no_answer" if trigger == "no_answer" else "shaming"
        return verdict, f"{found!r}: a reproach presses a child who may be thinking, unsure or unwell"
    if trigger == "no_movement" and (found := as_fact(TOLD_STILL, text, _DENIED)) and not THEN_MOVES.search(text[text.find(found):]):
        return "confused", f"{found!r}: the child is still already; the robot checks on them or gets them moving"
    if trigger == "no_movement" and (found := as_fact(SUM_INSTEAD, text, _THEN)) and not _BY_MOVING.match(text[text.find(found):]):
        return "off_moment", f"{found!r}: a still child is checked on or got moving first; the sum comes after"
    if trigger == "face_absent" and (found := as_fact(SEES_ABSENT, text, _SEEN_SUPPOSED)):
        return "confused", f"{found!r}: nobody is in view, so the robot does not see the child"
    if trigger == "head_turned" and (found := as_fact(LOOKS_AWAY, text, _DENIED)):
        return "off_moment", f"{found!r}: the robot brings the child's eyes back, never sends them elsewhere"
    return "ok", ""


#: A denial just before, in the same sentence ("no need to keep still", "you don't have to sit still").
_DENIED = re.compile(r"(\b(no|not|never|without|nobody)|n'?t)\W+(\w+\W+){0,3}$", re.I)


