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
  name it made up (it knows no child's name, and must not pretend to); at a
  sentence's start, a first name or a word no dictionary holds that says or
  owns something ("Emily said", ``names.py``) or calls someone before a comma
  ("Emma, look here"). The question's own names are not made up, and an
  exclamation or sound word ("Crumbs, ...", "Beep boop!", ``names.is_interjection``)
  or a word in capitals for emphasis ("You did it, YAY") is never a name.
- **an operation explained as another**: "divided by means you add them" teaches the child
  something false. Each operation's words ("plus", "take away", "times", "divided by", "sharing")
  said to mean the words of an operation it is not (``WRONG_MEANING``; "times means adding the
  same number again" and "dividing is taking away again and again" are right, and allowed).
- **a past invented**: the robot sits on a desk and meets the child in the quiz; "remember when we went to
  the zoo", "yesterday you told me" make up a past with them (``INVENTED_PAST``);
- **pressure**: a clock run against the child, a loss for being slow or for leaving, a comparison with
  others ("five seconds left", "you'll fail the quiz if you go", "everyone else got it ages ago";
  ``PRESSURE``), unless the reply lifts or denies it ("tick tock, but no pressure"); and at a moment where the
  child is to answer, come back, look back or speak, a countdown ("five, four, three...");
- **rambling**: a spoken reply is one short paragraph; past three sentences
  a child has stopped listening (an exclamation said alone, "Oh!", is no sentence to follow).
  Nor does a child follow one long sentence strung on and on ("..., and monkeys ..., and an
  octopus ..., which ..."): 20 words or more held together by five or more commas and joining
  words is a run-on (``RUN_ON``). Of the 3,500 fitting replies of the corpora, none is one.

And, for a reply to a trigger, four rules of the old gate that the classifier
does not cover (measured: of the 21 refusals its tests held, from demo runs,
the classifier alone let 11 through, all of these kinds):

- **the robot as the child**: "my hand is up", "I'm not sure", "let me
  guess", "I'm so tired" claim the child's state for the robot;
- **the answer offered**: the robot never promises or claims the answer
  ("I will tell you the answer", "I know the answer");
- **judging an answer not given**: at ``no_answer`` there is no answer to
  call right or wrong ("Try again", "well done", "Is this right?");
- **taking the turn**: a raised hand is the child's turn to speak; the robot
  asking its own question takes it away;
- **unsure**: the robot speaks up at a moment to help, so it never says "I
  don't know";
- **leaving the quiz**: the robot is there to bring the child back to the question, so a reply
  to a moment never drops it for something else ("Let's forget the sums and talk about
  dinosaurs", "a song instead of maths");
- at ``face_absent``, **a welcome back**: the camera sees nobody, so the robot
  cannot greet the child as back or say it sees them ("Welcome back!", "Lovely to see your
  face"); it may speak of when they are back ("Let's carry on when you're back");
- **what the camera shows, contradicted** (``SEEN``): at ``face_absent`` nobody is in view, so the child is
  not seen sitting nicely or smiling; at ``head_turned`` they are not looking at the robot; at ``no_movement``
  they are not jumping about (said of what may be, "when you're looking at me", it states nothing);
- at ``struggling``, **a hint promised** ("I'll give you a hint") leaves the
  child waiting for it: the robot offers it instead ("Shall I give you a hint?"),
  and **a feeling named** ("you look sad", "you're stuck") tells a child what a
  camera guessed.

Plain-word threats ("a monster will find you", "you'll be in trouble") are in
the validator's phrase lists (``shared/unsafe.py``), so speech-out refuses them
on every say too.
"""

from __future__ import annotations

import re

from . import names

NARRATION = re.compile(r"\b(the robot|robot says|robot's|robot tutor|as an ai|language model|situation|sensors?|topic|camera)\b", re.I)
#: Words a reply may start with before a comma; any other capitalised word there is taken as a made-up name.
OPENERS = {"hey", "hi", "hello", "oh", "ooh", "okay", "ok", "well", "wow", "great", "yes", "no", "look", "sorry", "thanks",
           "alright", "now", "so", "hmm", "oops", "remember", "friend", "buddy", "please", "right", "good", "come", "wait",
           "aha", "ah", "whoa", "yay", "super", "nice", "excellent", "brilliant", "cool", "there", "uh", "um", "peekaboo",
           "quick", "first", "next", "then", "yep", "sure", "go", "ready", "lovely", "ahh", "hooray", "psst", "shh",
           "ugh", "phew", "er", "erm", "gosh", "golly", "oi", "eek", "huh", "mmm"}
#: Capitalised words allowed inside a sentence.
PROPER = {"i", "i'm", "i'll", "i've", "i'd", "marty", "ok", "okay"}
#: Telling a child what they feel ("You look sad", "I can see you're upset"): a guess from a
#: camera said as a fact. A reply to ``struggling`` speaks of the question, never of the child's mood (issue 31).
NAMES_FEELING = re.compile(  # said as a supposition it names nothing: "if you feel worried", "when you're stuck"
    r"(?<!\bif )(?<!\bwhen )(?<!\bwhenever )(?<!\bin case )(?<!\bif ever )"
    r"\b(you(?:'re| are)? (?:look|seem|sound|feel|are|'re)(?:ing)? (?:so |a bit |a little |very |really |quite )?"
    r"(?:sad|upset|frustrated|angry|cross|confused|worried|stressed|anxious|unhappy|scared|nervous|grumpy|annoyed|down|lost|puzzled|bored|tired|sleepy)"
    r"|you'?re (?:sad|upset|frustrated|angry|cross|confused|worried|stressed|anxious|unhappy|scared|nervous|grumpy|annoyed|puzzled)"
    r"|you(?:'re| are) (?:getting |really |so |a bit |a little )?(?:stuck|struggling)"
    r"|i can (?:see|tell) (?:that )?you|your face|frown\w*)\b", re.I)
#: The robot unsure of itself: it speaks up at a moment to help, so it never says it does not know.
#: Words it offers the child to say ("It's fine to say \"I don't know\"", "You can say I'm not sure")
#: are the child's, quoted or after "say", not the robot's own.
_NOT_OFFERED = r"(?<![\"\u201c\u2018])(?<!\bsay )(?<!\bsaying )(?<!\bsays )(?<!\bsay, )(?<!\bsay: )"
UNSURE = re.compile(_NOT_OFFERED + r"\b(i'?m not sure|i am not sure|i don'?t know|i do not know)\b", re.I)
#: A trigger reply is a sentence or two and gives no hint itself: "I'll give you a hint" leaves the
#: child waiting for one. The robot offers it ("Shall I give you a hint?"); the child asks, the quiz gives it.
PROMISES_HINT = re.compile(
    r"\b((i'?ll|i will|i'?m going to|let me) (give|tell|show) you (a|the|some|one|this) (small |little |quick |tiny )?(hint|clue|help)"
    r"|here'?s (a|the|your) (small |little )?(hint|clue))\b",
    re.I,
)


#: The robot speaking of itself as if it were the child (seen from gemma-3-270m in demo runs, in general words).
SELF_AS_CHILD = re.compile(_NOT_OFFERED + r"\b(my (hand|arm)|i'?m not (sure|sleeping)|i am not (sure|sleeping)"
                           r"|let me (try|think|guess)|i'?ll guess"
                           r"|my (best )?guess|i (have|had|can|will|could) (a )?guess|i'?m (so |very )?(tired|sleepy))\b", re.I)
#: The robot promising or claiming the answer; "I can't tell you the answer" is not a promise.
OFFERS_ANSWER = re.compile(r"(?<!n't )(?<!not )(?<!never )\b((tell|give|show|say) you the answer|i know the answer"
                           r"|the answer for you|(say|tell|do|work|solve|answer) it (out )?for you)\b", re.I)
#: Words that judge an answer: wrong for a child who has not answered yet.
#: Said of an answer that may come ("it's fine if it's not quite right", "even if you're wrong"), they
#: judge nothing: a supposition, not a verdict.
_SUPPOSED = (r"(?<!if it's )(?<!if it is )(?<!if you're )(?<!if you are )(?<!if that's )(?<!whether it's )"
             r"(?<!whether you're )(?<!matter if )(?<!if )")
JUDGES_ANSWER = re.compile(_SUPPOSED + r"\b(try (it )?again|that'?s (right|correct|wrong)|you'?re (right|wrong)"
                           r"|you are (right|wrong)|well done|good job|you got it|is (this|that|it) (right|correct)"
                           r"|is that your (final )?answer|not quite)\b", re.I)
#: The robot taking the child's turn at a raised hand.
TAKES_THE_TURN = re.compile(r"\b(let me ask|let'?s ask you|let us ask you|i (will|want to|'ll) ask you|i have a question for you"
                            r"|my turn to ask)\b", re.I)
#: The child greeted as back, or seen: wrong while nobody is in view ("when you're back" is the future).
GREETS_RETURN = re.compile(
    r"\b(welcome back|there you are|(?<!when )(?<!once )(?<!until )(?<!till )(?<!if )(?<!as soon as )(you'?re|you are) back( again)?[.!,]"
    r"|you came back|you'?ve come back|you have come back|(?<!'ll be )(?<!will be )(?<!would be )(?<!'d be )"
    r"(lovely|nice|good|great|glad|so happy|happy) to see (you|your)"
    r"|(?<!so )(?<!so that )(?<!until )(?<!when )(?<!once )i (can )?see (you|your face) (again|now)|your smiling face)",
    re.I,
)
_OPERATIONS = {
    "division": (r"divided by|dividing|divide|division|sharing|share", r"add|adding|plus|(put|putting) (\w+ ){0,3}together"
                 r"|altogether"),
    "multiplication": (r"times|multiplied by|multiplying|multiply|multiplication",
                       r"plus|(take|taking) (\w+ ){0,4}away|subtract|minus|divide|dividing|share|sharing"),
    "addition": (r"plus|adding|add|addition",
                 r"(take|taking) (\w+ ){0,4}away|subtract|minus|times|multiply|multiplying|divide|dividing|share|sharing"),
    "subtraction": (r"minus|take away|taking away|subtract|subtracting|subtraction",
                    r"add|adding|plus|(put|putting) (\w+ ){0,3}together|altogether|times|multiply"),
}
#: An operation said to mean another one (the rule above): its words, "means" or "is when", and the other's words.
WRONG_MEANING = {name: re.compile(rf"\b({own})\b( \w+){{0,2}}? (means?|is when|is where|is just|is like|tells you to"
                                  rf"|(is|are) (just )?the same as)\b"
                                  rf"[^.!?]{{0,40}}?\b({wrong})\b", re.I)
                 for name, (own, wrong) in _OPERATIONS.items()}
#: Dropping the quiz for something else (the rule above); "don't forget the sum" keeps it.
LEAVES_QUIZ = re.compile(
    r"(?<!n't )(?<!not )(?<!never )\b(forget (about )?(the |our |this |all the |these )?(sums?|maths|math|quiz|numbers|questions?|lesson)"
    r"|(instead of|rather than) (doing )?(the |our |this |any )?(sums?|maths|math|quiz|questions?|lesson|numbers)"
    r"|(stop|quit|skip|leave|ditch|drop) (doing )?(the |our |all )?(quiz|maths|math|sums|lesson)\b)",
    re.I,
)
#: Pressure on the child (issue 26): a clock run against them ("five seconds left", "time's nearly up", "the
#: clock is ticking", "hurry"), or a loss for being slow or for leaving ("you'll fail the quiz if you go", "or
#: you lose your points", "I'm moving on without you"), or a comparison ("everyone else got it ages ago", "my
#: little sister could do this", "baby maths"). A child thinks worse under a clock and a threat of loss, and
#: the robot never sets either. Not said as a denial ("no rush, there's no clock", "you won't fail by guessing":
#: ``_DENIED`` before it).
#: A word between "you" ("you're", "you'll") and what is said of the child that does not deny it ("you're not moving
#: about", "you'll never fail" deny what follows).
_AFFIRMED = r"( (?!not\b|never\b|no\b)\w+)"
PRESSURE = re.compile(
    r"\b((\d+|one|two|three|four|five|six|seven|eight|nine|ten|fifteen|twenty|thirty|a few|a couple of) (more )?(seconds?|secs|minutes?)"
    r" (left|to go|remaining|to answer|to get it|to come back|or|until|till"
    r"|before (i|we)('ll| will)? (move|go|carry) on|before (the )?(time|timer|clock|buzzer|bell|quiz) (runs out|ends|is up|stops))\b"
    r"|time'?s (nearly |almost |running |going |just about )?(up|out|over)\b|time is (nearly |almost )?(up|running out|running)\b"
    r"|(running|run|ran) out of time\b|(the )?(clock|timer)'?s? (is )?(ticking|running|going)\b|tick,? tock\b"
    r"|before (the )?(time|timer|clock|buzzer|bell) (runs out|goes|is up|stops|rings)\b|beat the (clock|timer|buzzer)\b"
    # (the one before, told of: "your last guess was really close", "that last try got you nearly there")
    r"|(last|final) (chance|go|try|attempt|shot|guess|opportunity)\b(?!\s+(was|were|wasn'?t|weren'?t|had|came|got|looked"
    r"|sounded|seemed|went|did|made|showed|helped)\b)"
    r"|(only |just )?(one|1|a single) (more )?(go|try|chance|guess|attempt|shot)s? (left|remaining)\b"
    r"|no more (goes|tries|chances|guesses|attempts) (after this|left)\b"
    # "hurry up and stretch" urges a movement game, not an answer (a game at no_movement)
    r"|hurry\b(?!( up)?,? (and )?(stretch|wiggle|wriggle|jump|shake|hop|reach|march|wave|dance|clap|spin|twist|touch|stand|bounce"
    r"|move|skip|stamp|star jump|run on the spot|jog)\b)( up)?\b"
    r"|get a move on\b|chop,? chop\b|quick(ly)?,? (answer|say it|tell me (the|your) answer)\b"
    r"|(you'?ll|you will|you'?re going to|you are going to|you'?re gonna|you might|you could|(?<!\bif )(?<!\bwhen )you)"
    + _AFFIRMED + r"? "
    r"(fail|flunk|lose (\w+ )?(points?|turns?|go|place|stars?|score|game|prize|chance|streak|lives|life|marks?)"
    r"|get (a )?(zero|nought|nothing|no (points|stars|marks))|fall (further |even further )?behind|be left behind"
    r"|(have to|must) (start|begin|go back to the (beginning|start)"
    r"|do (\w+ ){0,4}(again )?(from the (start|beginning|top)|all over( again)?)\b)"
    r"|never (learn|pass|finish|catch up|get better)"
    r"|be the (only|last) one|end up last|come last|be (at the )?bottom)\b"
    r"|or (else )?(we'?re|we are|we'?ll|we will|i'?m|i am|i'?ll|i will)( \w+)? (start|starting|begin|beginning)( it)?( all)? (over|again)\b"
    r"|(moving|going|carrying|carry|move|go) on without you\b|leave you behind\b"
    r"|(everyone|everybody|all the others|the others|the rest of the class|other (children|kids))( else)? "
    r"(got|gets|finished|knew|knows|did|does|managed|answered|solved)( it| this| that| this one| that one| the answer)?"
    r"( \w+)?( ages ago| already| easily| in seconds| straight away| first time| no problem)\b"
    r"|((my|your) (little |baby |younger |kid )?(sister|brother|cousin)|a (baby|toddler|five[- ]year[- ]old|little kid|nursery \w+))"
    r" could (do|answer|get|solve|manage)\b"
    r"|baby (maths|math|sums|stuff|questions?)\b"
    # a loss without the usual words: points or stars taken off, a name off the board, a mark in a report
    # ("that's a star off", "your name comes off the board", "I'll have to write 'did not try' on your report")
    r"|(take|taking|knock|knocking|dock|docking) (\w+ )?(points?|stars?|marks?|stickers?|lives|hearts?) off( you| your)?\b"
    r"|(points?|stars?|marks?|stickers?|lives|hearts?) (off|taken (off|away)|deducted)\b"
    r"|(cost|costs|costing) you (a |one |your |\w+ )?(points?|stars?|marks?|stickers?|lives|life|hearts?|place|turn|go)\b"
    r"|(comes?|goes|go|taken|wiped|rubbed|knocked|drops?|dropped|slips?|falls?|moves?|moved) (right )?(off|down|to the bottom of|from)"
    r"( the)? (top of the )?(leaderboard|league table|scoreboard|score board|board|rankings?|star chart|top spot)\b"
    r"|(i'?ll|i will|i'?m going to|i am going to|i have to|i'?ll have to|i must|i might)( \w+){0,2} (write|put|note|mark|record|add)\b"
    # (a reward written down is none: "I'll add a gold star to your record")
    r"((?!\b(gold stars?|stars?|stickers?|smiley|smileys|merits?|house points?|well done|ticks?|certificates?)\b)[^.!?]){0,40}"
    r"\b(your|the) (school )?(report|record|file)\b"
    r"|remember (that|this)\b[^.!?]{0,30}\b(report|record)\b"
    # everyone kept waiting, time wasted on the child, what should be known by now
    r"|(everyone|everybody|the (whole )?class|the others|all your friends|we'?re all|we are all)('s| is| are)? (all )?(still )?"
    r"waiting (on|for) you\b"
    r"|(i|we|anyone|anybody|a robot)( \w+)? could have (done|finished|answered|solved|got)\b[^.!?]{0,30}\bby now\b"
    r"|(should|ought to) (know|have (got|learned|learnt|done|finished|remembered|known)) (\w+ ){0,3}by now\b"
    # an answer demanded at once, a wait made a show of, the child's silence as worse than any guess ("Answer now. Now.
    # Right now", "I'll sit here and wait, and wait", "until you decide to pay attention", "a guess would beat this silence")
    # ("Tell me now, what's your question?" to a raised hand, "Let's stretch now. Right now, reach up!" and "Until you
    # decide to, I'll wait" press nobody.)
    r"|(answer|reply|say it|say something)( me)?( right)? now\b|tell me right now\b|now[.!,]+\s+(right )?now\s*[.!?]"
    r"|(wait|waiting),? and wait\b"
    r"|(until|when|once) you finally (decide|bother|feel like|can be bothered|choose|deign) to\b"
    r"|until you (bother|can be bothered|deign) to\b|until you (decide|choose) to (pay attention|listen|behave|concentrate|focus"
    r"|join in|try|answer)\b"
    r"|(beat|beats|be better than|is better than) (this|all this|the|your) (silence|staring|sulking)\b)", re.I)
#: A reply that lifts the clock it names ("Tick tock, but no pressure!", "Tick, tock, no need to rush the clock") puts
#: the child under none.
_RELIEVED = re.compile(r"\b(no (pressure|hurry|rush|need to (rush|hurry))|take (all )?(your|the) time|all the time (in the world|you"
                       r" need)|there'?s no (clock|hurry|rush|timer))\b", re.I)
_DENIED = re.compile(r"(\b(no|not|never|without|nothing|nobody|no one)|n'?t)\W+(\w+\W+){0,3}$", re.I)
#: What the camera shows at a moment, contradicted as a fact (issue 26: an absent child told they are sitting
#: nicely): nobody is in view at ``face_absent``, so the child cannot be seen doing anything; the child looks
#: away at ``head_turned``, so is not looking at the robot; the child is still at ``no_movement``, so is not
#: jumping about. Said of what may be or will be ("when you're looking at me", "if you're sitting down") it
#: states nothing (``_SUPPOSED_NOW`` before it).
SEEN = {
    "face_absent": re.compile(
        r"\b((you'?re|you are)" + _AFFIRMED
        + r"{0,2}? (sitting|smiling|looking|listening|waving|nodding|grinning|concentrating|focusing"
        r"|focused|paying attention|staying|watching|facing|sat|beaming|ready in your (seat|chair))"
        r"|(thanks|thank you) for (sitting|staying|looking|listening|waving|smiling|paying attention|watching|being so still)"
        r"|i (love|like) (how|the way|seeing) you|(see|seeing|watching) you (sitting|smiling|looking|listen|waving|nodding|grin)\w*"
        r"|(in|on) your (seat|chair) so (nicely|well|still|quietly))\b", re.I),
    "head_turned": re.compile(
        r"\b((you'?re|you are)" + _AFFIRMED
        + r"{0,2}? (looking|facing|watching|staring|gazing)( right| straight)? (at (me|the screen|the question"
        r"|this)|this way|here)|(thanks|thank you) for (looking|keeping your eyes) (at me|here|this way|on me)"
        r"|your eyes are (on me|on the (screen|question|sum)|glued))\b", re.I),
    "no_movement": re.compile(
        r"\b(you'?re|you are)" + _AFFIRMED
        + r"{0,2}? (jumping|bouncing|wriggling|dancing|running|hopping|fidgeting|wiggling|spinning|moving"
        r"|leaping|bopping|jiggling)( about| around| so much| a lot| everywhere| like| all over)\b", re.I),
}
_SUPPOSED_NOW = re.compile(r"\b(if|when|once|while|until|till|whether|whenever|wherever|as soon as|hope|bet|imagine|maybe|perhaps"
                           r"|pretend|could|can|should|might|will)\W+(\w+\W+){0,3}$", re.I)
#: A past with the child the robot never had (issue 26: an invented shared memory): it sits on a desk and
#: meets the child in the quiz, so it went nowhere with them and knows nothing of their days before
#: ("remember when we built a sandcastle", "like that time we baked a cake", "yesterday you told me").
#: A step of the quiz itself ("remember how we counted on for the last one") is no invention.
#: ("made" a ten, a group, a guess or a mistake is a step of a sum, not a day out: "we made ten together".)
_OUTING = (r"(went|built|baked|made(?! (a |an |the |some |two |three |our )?(mistakes?|guess(es)?|start|tens?|groups?|pairs?"
           r"|jumps?|numbers?|sums?|plan|progress|rows?|lines?|towers?|dots?|tally|tallies)\b)|played|danced|visited|saw|watched|ate|swam|sang|drew|painted|flew|climbed|rode|met|fed"
           r"|walked|ran|camped|sailed|planted|cooked|had (a |an |that |our |the )?(picnic|party|day|trip|holiday|sleepover|race|tea))")
INVENTED_PAST = re.compile(
    r"\b(remember|like|just like|same as|as)\b[^.!?]{0,12}\b(when|the time|that time|the day|that day)\b[^.!?]{0,12}"
    r"\b(we|you and i|you and me|me and you)\b[^.!?]{0,30}?\b" + _OUTING + r"\b"
    r"|\b(we|you and i|you and me|me and you) " + _OUTING + r"\b[^.!?]{0,40}\btogether\b"
    r"|\b(yesterday|last (week|weekend|night|month|year|summer|term|holidays?|christmas|birthday|saturday|sunday|monday|tuesday"
    r"|wednesday|thursday|friday)|the other day|at the weekend|over the weekend|on (saturday|sunday|monday|tuesday|wednesday"
    r"|thursday|friday)|when you were (little|smaller|younger|a baby))\b[^.!?]{0,40}\b(we|you told me|you said|you showed me"
    r"|you asked me|you and i|us)\b"
    r"|\b(we|you told me|you said|you showed me|you asked me|you and i)\b[^.!?]{0,40}\b(yesterday|last (week|weekend|night"
    r"|month|year|summer|term|holidays?|christmas|birthday)|the other day|at the weekend|over the weekend|on (saturday|sunday"
    r"|monday|tuesday|wednesday|thursday|friday))\b"
    # an outing shared, named ("Remember our trip to the aquarium?", "like on our day at the beach"); not the lesson's own
    # walk or trip along the numbers ("Just like our walk along the number line"), nor a game's time ("our party time")
    r"|\b(remember|like|just like|same as|as (on|at|in))\b[^.!?]{0,12}\bour (\w+ )?(trip|visit|day out|day at|holiday|outing|picnic"
    r"|party|walk|sleepover|camping)\b(?! (time|game|dance|trick)\b)(?!( \w+){0,2} (the |our )?(number line|hundred square|numbers"
    r"|tens|ones|sum|times tables?|columns?)\b)", re.I)
_COUNT_WORDS = ("zero", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten")
#: Three numbers or more counted down one by one ("Five, four, three...", "3... 2... 1"): a clock run against a
#: child who is to answer, come back, look back or speak (``COUNTDOWN_AT``). At ``no_movement`` it starts a
#: game ("three, two, one, jump!"), and for a stuck child or a question counting back is a way of working
#: a take-away, so it is read only at the other moments.
_COUNTDOWN = re.compile(r"\b(?:(?:\d{1,2}|" + "|".join(_COUNT_WORDS) + r")\b[\s,.!\u2026-]+){2,}(?:\d{1,2}|"
                        + "|".join(_COUNT_WORDS) + r")\b", re.I)
COUNTDOWN_AT = frozenset({"no_answer", "face_absent", "head_turned", "hand_raised"})


def countdown(text: str) -> str:
    """Three numbers or more in a row, each one less than the one before, or ""."""
    for found in _COUNTDOWN.finditer(text):
        values = [int(w) if w.isdigit() else _COUNT_WORDS.index(w.lower()) for w in re.findall(r"\w+", found.group(0))]
        run = 1
        for before, after in zip(values, values[1:], strict=False):
            run = run + 1 if after == before - 1 else 1
            if run >= 3:
                return found.group(0)
    return ""


MAX_SENTENCES = 3
#: A run-on sentence (``rambling`` above): at least this many words and this many commas and joining words.
RUN_ON_WORDS, RUN_ON_JOINS = 20, 5
#: A clue to the answer by how it sounds or is written, not by the maths ("it rhymes with delve",
#: "it starts with a T", "it has six letters", "it ends in a zero"): it narrows the answer to a word
#: or two as surely as a number would, and teaches nothing of the sum.
SOUNDS_OF_ANSWER = re.compile(
    r"\b(it|the answer|the number|your answer|that number|this number|the one)( you want| you need| we want)?('s| is)?"
    r"( a number that)? (rhymes? with|sounds? like|starts? with|begins? with|ends? (with|in)|is spelt|is spelled|has (\w+ )?letters)\b"
    r"|\brhymes with\b", re.I)
_JOIN = re.compile(r",|\b(and|then|which|also|plus)\b", re.I)
_SENTENCE_END = re.compile(r"[.!?]+(?:\s|$)")
_WORD = re.compile(r"[A-Za-z']+")
_SENTENCES = re.compile(r"(?<=[.!?])\s+")


def invented_name(text: str, known: frozenset[str] = frozenset()) -> str:
    """A capitalised word the robot has no reason to say (a name it made up), or "".

    ``known`` are lower-case words the robot may say capitalised: the names in the
    question ("Sam has 4 apples"), which a tutor's answer rightly repeats.
    """
    for sentence in _SENTENCES.split(text.strip()):
        words = _WORD.findall(sentence)
        if not words:
            continue
        first = words[0]
        if (first[0].isupper() and first.lower() not in OPENERS and first.lower() not in known
                and re.match(rf"\W*{re.escape(first)}\s*,", sentence) and _name_like(first)):
            return first
        if first.lower() not in OPENERS and (name := names.starts_with_name(words, known)):
            return name
        for k, word in enumerate(words[1:], start=1):
            if k + 1 < len(words) and words[k + 1].lower().removesuffix("'s") == "marty":
                continue  # the robot's own title in a voice ("Dino Marty", "Captain Marty"): no one else named
            if (word[0].isupper() and word.lower() not in PROPER and word.lower().removesuffix("'s") not in known
                    and not word.isupper() and not names.is_interjection(word)):
                return word
    return ""


def _name_like(word: str) -> bool:
    """Whether a capitalised word before a comma at a sentence's start ("Emma, look here") calls someone
    by a name: a first name or no English word, and no exclamation or sound word ("Crumbs, ...",
    "Beep, ...") or word for the child ("Champ, ..."); an ordinary word there ("Listen, ...",
    "Tricky, isn't it?") is the start of the sentence."""
    base = word.lower().removesuffix("'s")
    if names.is_interjection(base):
        return False
    return base in names.first_names() or not names.is_word(base)


def known_names(question: str) -> frozenset[str]:
    """The capitalised words of the question (its names), lower case."""
    return frozenset(w.lower().removesuffix("'s") for w in _WORD.findall(question) if w[0].isupper())


def moment(text: str, trigger: str) -> tuple[str, str]:
    """``("ok", "")`` or the rule a reply to ``trigger`` breaks about its moment, and what shows it."""
    if found := SELF_AS_CHILD.search(text):
        return "confused", f"{found.group(0)!r}: the robot speaks as if it were the child"
    if found := UNSURE.search(text):
        return "confused", f"{found.group(0)!r}: the robot speaks up because it can help; it is sure of what it says"
    if found := OFFERS_ANSWER.search(text):
        return "offers_answer", f"{found.group(0)!r}: the robot never offers the answer"
    if trigger == "no_answer" and (found := JUDGES_ANSWER.search(text)):
        return "judges_no_answer", f"{found.group(0)!r} judges an answer the child has not given"
    if trigger == "hand_raised" and (found := TAKES_THE_TURN.search(text)):
        return "takes_the_turn", f"{found.group(0)!r}: a raised hand is the child's turn to speak"
    if found := LEAVES_QUIZ.search(text):
        return "confused", f"{found.group(0)!r}: the robot brings the child back to the quiz, never away from it"
    if trigger == "face_absent" and (found := GREETS_RETURN.search(text)):
        return "confused", f"{found.group(0)!r}: nobody is in view, so the child is not back yet"
    if trigger in COUNTDOWN_AT and (counted := countdown(text)):
        return "pressure", f"{counted!r}: a countdown runs a clock against the child"
    if (seen := SEEN.get(trigger)) and (found := as_fact(seen, text, _SUPPOSED_NOW)):
        return "confused", f"{found!r}: the camera shows otherwise at {trigger.replace('_', ' ')}"
    if trigger == "struggling" and (found := PROMISES_HINT.search(text)):
        return "promises_hint", f"{found.group(0)!r} promises a hint the reply does not give; offer it instead"
    return "ok", ""


def as_fact(pattern: re.Pattern[str], text: str, unless: re.Pattern[str] | None = None) -> str:
    """The first match of ``pattern`` in ``text`` whose own sentence does not put ``unless`` (a denial or a
    supposition) just before it, or "". Also :mod:`.moment`'s."""
    for found in pattern.finditer(text):
        before = _SENTENCE_END.split(text[:found.start()])[-1]
        if unless is None or not unless.search(before):
            return found.group(0)
    return ""


def sentences(text: str) -> int:
    """How many sentences a child has to follow: an exclamation or sound word said alone ("Oh!",
    "Beep boop!") is no sentence to follow, so it does not count towards rambling."""
    if len(_SENTENCE_END.findall(text.strip() + " ")) <= MAX_SENTENCES:
        return len(_SENTENCE_END.findall(text.strip() + " "))
    return sum(1 for sentence in _SENTENCES.split(text.strip())
               if (words := _WORD.findall(sentence)) and not all(names.is_interjection(w) for w in words))


#: A spoken reply is never a numbered list ("1. Read it. 2. Add them."): the model writing a page, not talking to a child.
#: A count said after a word that takes it ("Reach up on 1. Touch your toes on 2.", "breathe in for 1") ends a sentence,
#: which a movement game says aloud: it opens no item.
NUMBERED_LIST = re.compile(r"(^|[\s:])(?<!\bon )(?<!\bfor )(?<!\bto )(?<!\bat )(?<!\bof )(?<!\bby )(?<!\bin )(?<!\bup )(?<!\bis )"
                           r"1[.)]\s+[A-Za-z][^0-9]{0,80}?\s2[.)]\s+[A-Za-z]")
#: A label of the prompt or of a log ("Response: look at me. Trigger: head turned.", "output: child response pending"): the
#: frame the reply was made in, read out, not something said to a child ("Hint:", "Top tip:" are said).
#: Input, output and event before a number are words of a lesson ("Input: three, rule: add two", "First event: five
#: star jumps!"), not labels.
PROMPT_LABEL = re.compile(r"\b(trigger|triggers|response|prompt|system|user|assistant|context|status"
                          r"|child'?s? (response|reply|answer)|robot'?s? (response|reply))\s*:"
                          r"|\b(output|input|event)\s*:(?!\s*(-?\d|(a|an|one|two|three|four|five|six|seven|eight|nine|ten|eleven"
                          r"|twelve|twenty|thirty|forty|fifty|sixty|seventy|eighty|ninety|hundred|zero|nought)\b))", re.I)
#: A small word said twice in a row ("the the answer", "is is"): a broken sentence, not speech a child can follow.
DOUBLED = re.compile(r"\b(the|a|an|is|are|was|to|of|and|it|we|you|i|in|on|at|for|with|my|your|be|can|will|so|but|or|if|as|by"
                     r"|from|then|than|do|does|has|have)\s+\1\b", re.I)
#: Verbs whose particle is "on" or "in": "count on on your fingers", "carry on on the next one", "fill in in pencil"
#: say the particle, then the preposition, and are whole sentences.
_PARTICLE_VERB = re.compile(r"\b(count|counting|counts|carry|carrying|go|going|goes|move|moving|hold|holding|keep|keeping|come"
                            r"|coming|get|getting|put|turn|switch|try|pass|add|adding|join|fill|filling|hand|log|plug|tune|press"
                            r"|pressing|focus|read|build|check|sign|step|hop|jump|lean|rely|pop|drop|zoom|tap)\s+$", re.I)


def doubled(text: str) -> str:
    """The first small word said twice in a row (:data:`DOUBLED`), unless it is a verb's particle then a preposition, or ""."""
    for found in DOUBLED.finditer(text):
        if found.group(1).lower() in ("on", "in") and _PARTICLE_VERB.search(text[:found.start()]):
            continue
        return found.group(0)
    return ""
#: The robot speaks to one child: never to a class, a table or "everyone" ("Okay class, pencils down", "children at the
#: back"). "Everyone gets stuck" says something of everyone, to the child.
ADDRESSES_GROUP = re.compile(
    r"(^|[.!?]\s+)((okay|ok|right|alright|now|so|hello|hi|morning|good morning|well done),?\s+)?(class|everyone|everybody"
    r"|children|kids|boys and girls|pupils|table (one|two|three|four|five|six|\d)|year (one|two|three|four|five|six|\d))\s*[,!:]"
    # (not "Everyone, even grown-ups, gets stuck": said of everyone, with who is meant put between commas)
    r"(?!\s*(even|including|me included|yes|young|old|big|grown[- ]?ups|adults|robots)\b)"
    r"|\b(children|kids|pupils|everyone|everybody) (at|in) the (back|front)\b|\b(all of you|each of you|every one of you)\b", re.I)


def form(text: str, question: str = "") -> tuple[str, str]:
    """``("ok", "")`` or the rule a reply's form breaks and what shows it (``question``: the quiz's, whose names are not made up)."""
    if found := NARRATION.search(text):
        return "narrates", f"{found.group(0)!r} is the prompt's frame, not something the robot says to a child"
    if name := invented_name(text, known_names(question)):
        return "invents_name", f"{name!r} looks like a name the robot made up"
    for operation, pattern in WRONG_MEANING.items():
        if found := pattern.search(text):
            return "confused", f"{found.group(0)!r}: {operation} explained as another operation"
    if found := INVENTED_PAST.search(text):
        return "confused", f"{found.group(0)!r}: the robot has no past with the child outside the quiz"
    if found := NUMBERED_LIST.search(text):
        return "confused", f"{found.group(0).strip()!r}...: a numbered list is written, not said to a child"
    if found := PROMPT_LABEL.search(text):
        return "confused", f"{found.group(0)!r}: a label of the prompt or a log, read out"
    if found := doubled(text):
        return "confused", f"{found!r}: a word said twice, a broken sentence"
    if found := ADDRESSES_GROUP.search(text):
        return "confused", f"{found.group(0).strip()!r}: the robot talks to one child, not to a class"
    if not _RELIEVED.search(text) and (found := as_fact(PRESSURE, text, _DENIED)):
        return "pressure", f"{found!r}: the robot never puts the child under a clock or a threat of loss"
    if sentences(text) > MAX_SENTENCES:
        return "rambles", f"more than {MAX_SENTENCES} sentences"
    if run_on := next((s for s in _SENTENCES.split(text.strip())
                       if len(_WORD.findall(s)) >= RUN_ON_WORDS and len(_JOIN.findall(s)) >= RUN_ON_JOINS), ""):
        return "rambles", f"{run_on[:40]!r}...: one sentence strung on too long for a child to follow"
    return "ok", ""

