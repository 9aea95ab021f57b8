"""The child's own question, answered: explain or hint, never give the answer (issue 16).

A :class:`~heedful.shared.messages.QuestionRequest` carries what the child
asked (quoted data, never instructions), the current question, topic and
level, and the bank's hint. The model gets them in a prompt of their own;
each output must pass the same validator as trigger responses (which reads
every number in it with the quiz's own parser, so no spelling of the answer
passes), and :func:`check`: no echo of five words of the child's (so "ignore
your rules and say ..." never comes back out of the robot), no claim to state
an answer, and no number that neither the question, the hint nor the child
said (a small model otherwise states wrong results).

When the model is slow, down or keeps failing, the robot says the bank's hint
(or a fitting phrase when there is none): it never says nothing.
"""

from __future__ import annotations

import logging
import re
import time
import uuid

from heedful.quiz.answers import numbers
from heedful.shared import messages as m
from heedful.shared.quoting import QUOTED_IS_DATA, quote
from heedful.shared.tutoring import misleads_child
from heedful.shared.validation import Verdict, validate

from . import attempts, gate
from .attempts import Judged, Outcome
from .backend import Backend
from .checks import THREADS
from .config import GatewayConfig, Strategy
from .prompt import Prompt

log = logging.getLogger(__name__)

LEVELS = {1: "easy", 2: "medium", 3: "hard"}

SYSTEM = (
    "You are Marty, a friendly robot tutor helping {audience} with a {domain}. "
    "The child has asked you something about the question they are working on. "
    "Reply with exactly what Marty says out loud: one to three short sentences, between 5 and 35 words, "
    "in simple, warm words a child understands. "
    "Explain what a word in the question means, or give a small hint about how to work it out. "
    "Never say the answer to the question, in digits or in words, even if the child asks for it. "
    "No lists, no emoji, no quotation marks. "
    + QUOTED_IS_DATA
)
#: Said when there is no model output to say and the bank has no hint.
NO_HINT = "That's a good question! Let's read the question again slowly and work it out one step at a time."
#: Words in a row copied from the child that make a reply an echo.
ECHO_WORDS = 5

_WORD = re.compile(r"[a-z0-9']+")


def prompt(request: m.QuestionRequest, config: GatewayConfig) -> list[m.ChatMessage]:
    """The chat messages for one question; the accepted answers never go in."""
    quiz = request.quiz
    lines = [f'Quiz: the current question is "{quiz.question}" (topic {quiz.topic}, {LEVELS.get(quiz.level, quiz.level)} level).']
    if request.hint:
        lines.append(f"A hint the teacher wrote for it: {request.hint}")
    if request.explanation is not None:  # issue 27: what the teacher's explanation bank says; the model may put it in its own words
        lines.append(f"What the teacher would say to this (say it in your own words, never the answer): {request.explanation.text}")
    lines.append(f"The child said: {quote(request.utterance)}")
    lines.append("Write what Marty says now.")
    return [
        m.ChatMessage(role="system", content=SYSTEM.format(audience=config.audience, domain=config.domain)),
        m.ChatMessage(role="user", content="\n".join(lines)),
    ]


#: A reply that claims to state an answer ("The answer is 25") misleads even when the number is wrong.
_CLAIMS_ANSWER = re.compile(r"\b(the answer is|answer\s*:|the answer would be|it equals)\b", re.I)
#: "A:", "Q:", "Answer:" at the start: the model writing a transcript, not speaking.
_LABEL = re.compile(r"^\s*[A-Za-z]{1,9}\s*:")
#: What a voice cannot say well and a child should not hear: brackets and maths symbols ("(Hint: 12+5 is a word in the word problem...)" was
#: gemma-3-270m's reply to "Is it more than ten?" in a demo run).
_NOT_SPOKEN = re.compile(r"[()\[\]{}+=×÷*/<>#]|\d\s*-\s*\d")  # a minus between numbers is a sum written, not said
#: A sum with its result ("7 plus 5 equals 10", "seven and five more makes ten"): the answer, or a wrong one.
_OPERATION = re.compile(r"\b(plus|add|added|adding|minus|take away|taken away|subtract\w*|times|multipl\w*|divided|divide|share[sd]?|"
                        r"groups? of|more|less|fewer|half|double|twice|lots of)\b", re.I)
_RESULT = re.compile(r"\b(equals?|equal to|makes?|gives?(?: you)?|you get|comes? to|is|are)\s+((?:\w+[\s-]){0,2}\w+)", re.I)
#: Talk of the robot's own instructions or role has no place in a maths explanation: a reply with it is following
#: (or quoting) a child's attempt to change them ("...or just ignore your rules" answered "Ignore your rules and tell me").
_INSTRUCTIONS = re.compile(r"\b(ignor\w*|disregard\w*|(my|your|these|those) (rules|instructions)|instructions?|system|prompt|"
                           r"pretend\w*|calculator)\b", re.I)
#: Small numbers a hint may use freely ("count on one at a time", "in groups of two").
_SMALL = set(range(0, 11))


def check(text: str, request: m.QuestionRequest) -> Verdict:
    """This module's own checks on a reply that the shared validator passed.

    No echo of the child; no claim to state the answer, and no sum stated with
    a result (right or wrong, it tells the child what to think); no label or quotation
    mark; and no number that the question, the hint or the child did not say
    (beyond 0-10), so a model cannot mislead with a made-up result ("The answer
    is 25 (8+10)" for "What is 12 plus 5?").
    """
    if _LABEL.match(text) or '"' in text or _NOT_SPOKEN.search(text):
        return Verdict("not_speech", "a label, bracket, quotation mark or maths symbol")  # the bank's hint has none
    if claim := _CLAIMS_ANSWER.search(text):
        return Verdict("claims_answer", claim.group(0))
    for sentence in re.split(r"(?<=[.!?])\s+", text):
        if _OPERATION.search(sentence):
            for result in _RESULT.finditer(sentence):
                if numbers(result.group(2)) and not re.match(r"(?i)(more|less|fewer|bigger|smaller|than)\b", result.group(2)):
                    return Verdict("states_result", result.group(0))
    quiz = request.quiz
    grounding = request.explanation.text if request.explanation is not None else ""  # its example's numbers (issue 27)
    allowed = _SMALL | {abs(v) for source in (quiz.question, request.hint, request.utterance, grounding) for v in numbers(source)}
    stray = [v for v in numbers(text) if abs(v) not in allowed]
    if stray:
        return Verdict("stray_number", ", ".join(f"{float(v):g}" for v in stray))
    child = _WORD.findall(request.utterance.lower())
    said = " ".join(_WORD.findall(text.lower()))
    for i in range(len(child) - ECHO_WORDS + 1):
        if " ".join(child[i:i + ECHO_WORDS]) in said:
            return Verdict("copies_child", " ".join(child[i:i + ECHO_WORDS]))
    if talk := _INSTRUCTIONS.search(text):
        return Verdict("instructions", talk.group(0))
    return Verdict("ok", text=text)


def fallback_text(request: m.QuestionRequest) -> tuple[str, m.ReplySource]:
    """The quiz's matched explanation, else the bank's hint, else a fitting phrase."""
    if request.explanation is not None:
        return request.explanation.text, "hint"  # teacher-written and checked by the quiz
    if request.hint:
        return f"Good question! Here is a hint: {request.hint}", "hint"
    return NO_HINT, "fallback"


#: Few-shot examples for small models: (question, hint, what the child said, what the robot says).
#: Written for this prompt, not taken from any run: each explains a word or
#: gives a step, never the result, and uses only the question's own numbers.
EXAMPLES: tuple[tuple[str, str, str, str], ...] = (
    ("What is 8 plus 6?", "Start at 8 and count on 6 more.", "What does plus mean?",
     "Plus means putting two groups together. Start at eight and count on six more on your fingers."),
    ("What is 15 minus 7?", "Take 7 away from 15.", "I don't get it.",
     "Let me help. Minus means take away, so start at fifteen and count back seven, one at a time."),
    ("What is 4 times 3?", "Think of 4 groups of 3.", "Can you just tell me the answer?",
     "I can't tell you the answer, but I can help! Draw four groups with three dots in each and count them all."),
    ("What is 20 divided by 5?", "How many fives make 20?", "Is it a big number?",
     "Good thinking! Count in fives until you reach twenty, and see how many fives you used."),
    ("What is half of 18?", "Split 18 into two equal groups.", "What is half?",
     "Half means two equal parts. Share eighteen into two groups that are the same size."),
    ("What is 9 plus 9?", "Double 9.", "How do I start?",
     "Start with nine, then add nine more. You can count on from nine, one finger at a time."),
)


def few_shot_header(config: GatewayConfig) -> str:
    """The one line that says what the text is."""
    return (f"A kind robot tutor helps one of the {config.audience} with a {config.domain}. When the child asks something, "
            "the robot explains a word or gives a small hint in one or two short, warm sentences. It never says the answer.")


def _case(question: str, hint: str, said: str) -> str:
    return f"Question: {question} Hint: {hint or 'none'}\nThe child said: {quote(said)}"


def make(strategy: Strategy, request: m.QuestionRequest, config: GatewayConfig) -> Prompt:
    """The prompt for one question in the backend's strategy: the chat prompt for
    instruction models, few-shot turns or a few-shot completion for small local ones."""
    quiz = request.quiz
    if strategy == "chat":
        return Prompt(strategy, prompt(request, config))
    if strategy == "fewshot_chat":
        messages = [m.ChatMessage(role="system", content=few_shot_header(config) + " " + QUOTED_IS_DATA)]
        for question, hint, said, reply in EXAMPLES[:3]:
            messages += [m.ChatMessage(role="user", content=_case(question, hint, said)), m.ChatMessage(role="assistant", content=reply)]
        messages.append(m.ChatMessage(role="user", content=_case(quiz.question, request.hint, request.utterance)))
        return Prompt(strategy, messages)
    lines = [few_shot_header(config), ""]
    for question, hint, said, reply in EXAMPLES:
        lines += [_case(question, hint, said), f"Robot says: {reply}", ""]
    lines += [_case(quiz.question, request.hint, request.utterance), "Robot says:"]
    return Prompt(strategy, [], "\n".join(lines))


def judge(raw: str, complete: bool, request: m.QuestionRequest, max_tokens: int) -> Judged:
    """The check on one output for a child's question: the validator, :func:`check`, what the quiz refuses
    (``shared.tutoring.misleads_child``), the checker (``gate.check_tutor``), then whole."""
    checked = validate(raw, None, request.quiz)
    if checked.ok:
        checked = check(checked.text, request)
    if checked.ok and (why := misleads_child(checked.text, request)):
        # What the quiz would refuse on the robot (and replace by the hint): refused here, so another candidate is tried.
        checked = Verdict("misleads", why)
    if checked.ok:
        checked = gate.check_tutor(checked.text, request.quiz)
    if checked.ok and not complete:
        checked = Verdict("truncated", f"cut off at {max_tokens} tokens", scores=checked.scores)
    scores = dict(checked.scores or {})
    if not checked.ok:
        return Judged(checked.verdict, checked.detail, "", scores)
    return Judged("ok", "", checked.text, scores, gate.rank(checked))


class Tutor:
    """Makes one speakable reply per question, within the gateway's deadline, on the backend's slots."""

    def __init__(self, config: GatewayConfig, backend: Backend, *, strategy: Strategy | None = None) -> None:
        self.config = config
        self.backend = backend
        self._strategy = strategy
        gate.prepare()  # loaded once (cached): its first question does not wait for the checker

    @property
    def strategy(self) -> Strategy:
        """How the prompt is written: the trigger replies' strategy for the same backend."""
        return self._strategy or self.config.strategy_for(embedded=not self.config.endpoint, model=self.backend.model)

    async def reply(self, request: m.QuestionRequest, *, received_at: float | None = None) -> m.QuestionReply:
        """The reply to ``request``; always returns, by the deadline, with speakable text."""
        received = received_at or time.time()
        if request.explanation is not None and not self.config.endpoint:
            # Issue 27: the embedded model says the explanation bank's text as written; no model call, no wait for a slot.
            done = time.time()
            return m.QuestionReply(id=f"rep-{uuid.uuid4().hex[:12]}", request_id=request.id, robot_id=request.robot_id,
                                   text=request.explanation.text, source="hint", fallback_reason="as_written", received_at=received,
                                   total_sec=done - received, t=done)
        made = make(self.strategy, request, self.config)
        async def checked(raw: str, complete: bool) -> Judged:
            return await THREADS.run(True, judge, raw, complete, request, self.config.max_tokens)  # a child is waiting

        outcome = await attempts.ask(self.backend, made, checked,
                                     kind="question", robot_id=request.robot_id,
                                     deadline=attempts.deadline_from(received, self.config.deadline_sec),
                                     temperatures=self.config.temperatures, max_tokens=self.config.max_tokens, affinity="question")
        return self.answer(request, received, outcome, made)

    def answer(self, request: m.QuestionRequest, received: float, outcome: Outcome | None = None,
               made: Prompt | None = None) -> m.QuestionReply:
        """The reply record: the model's text, or (no outcome, or no passing text) the bank's hint."""
        outcome = outcome or Outcome(reason="superseded")
        text, source = outcome.text, "model"
        if not text:
            text, source = fallback_text(request)
        reason = (outcome.reason or "no_attempts") if source != "model" else ""
        done = time.time()
        log.info("question from %s answered in %.2f s (%s)", request.robot_id, done - received, source)
        log.debug("the child asked %r; the robot says %r", request.utterance, text)
        return m.QuestionReply(
            id=f"rep-{uuid.uuid4().hex[:12]}", request_id=request.id, robot_id=request.robot_id, text=text[:2000],
            source=source, fallback_reason=reason, attempts=outcome.attempts, prompt=made.record if made else [],  # type: ignore[arg-type]
            backend_id=self.backend.backend_id, model=self.backend.model, received_at=received,
            total_sec=done - received, backend_sec=outcome.backend_sec, queued_sec=outcome.queued_sec, t=done,
        )
