"""The child's own words, answered (issue 27): safeguarding first, then an explanation found by meaning.

What the child says reaches :meth:`Explainer.before` before anything else
reads it, and what :mod:`heedful.quiz.intent` classifies as a question then
reaches :meth:`Explainer.answer`:

1. distress, harm or abuse (:mod:`.safeguard`): a caring line from the voice
   file that points to a trusted grown-up, and an alert (the flow pauses the
   quiz); the child's own details, a personal question to the robot, a
   secret, a hurt, a need or a worry: a fixed line of the voice file;
2. "I still don't get it" right after an explanation of this question: the
   concept's next explanation;
3. a question about the answer itself ("is it more than ten?"): an honest
   reply that checks the child's own reasoning, never yes or no;
4. a concept of the explanation bank, matched by meaning: the child's words
   and the concept's title and ``asks`` embedded by the sentence-embedding
   model, the closest ask's cosine similarity, plus a little when the concept
   belongs to the question's topic (a bonus for the concept's own key words
   was tried and made the tune set worse: children name two operations in
   "is it a times or a plus");
5. nothing close enough: the robot offers to help with the question and says
   its hint.

The thresholds and weights below were tuned on
``quiz/explanations/questions/tune.toml`` only; ``heedful eval questions``
prints the accuracy on it (in-sample) and on ``heldout.toml`` and ``heldout2.toml`` (held out).

Every reply is checked before it is returned (the shared validator with the
question's accepted answers), so no explanation or example states the answer;
an example whose numbers are in the question or its answer is not used.
The explainer is a state machine without I/O: words and the question go in,
a :class:`Reply` comes out; it remembers only which concept it explained last.
"""

from __future__ import annotations

import functools
import logging
import re
from dataclasses import dataclass
from typing import Literal

import numpy as np

from heedful.quiz import concepts
from heedful.quiz.answers import parse_number
from heedful.quiz.bank import Bank, Question
from heedful.quiz.concepts import Concept, ExplanationBank
from heedful.quiz.intent import normalise
from heedful.shared import messages as m
from heedful.shared.checker import check_line
from heedful.shared.embedding import encode_all
from heedful.shared.voice import SafeguardingVoice, Voice
from heedful.shared.voice import builtin as builtin_voice

from .asking import read
from .caring_head import CaringHead, load_head
from .safeguard import Concern, Encode, Rules, Safeguard, load_rules, words_of

log = logging.getLogger(__name__)

Kind = Literal["caring", "private", "personal", "secret", "kind", "unwell", "need", "worry", "scared", "tired", "check_in",
               "language", "follow_up", "probe",
               "explanation", "no_match", "beyond"]
#: A concept is the child's question when its score reaches this (tuned on the tune set:
#: 0.60 to 0.65 did equally well there, 115 of 117; the middle is taken).
CONCEPT_THRESHOLD = 0.62
#: Added when the concept belongs to the current question's topic (0, 0.04, 0.08 tried: 0.08 best).
TOPIC_BONUS = 0.08
#: A question is about the answer itself when it is this close to an ``answer_probe`` ask.
PROBE_THRESHOLD = 0.72
#: "I still don't get it", this close to a ``follow_up`` ask.
FOLLOW_UP_THRESHOLD = 0.70
#: Said before the question's hint when no concept fits.
HINT_LEAD = "Here's a hint:"

#: A question about the answer, worded plainly: "is it more than ten", "will the answer be even".
PROBE = re.compile(
    r"^(is|isn'?t|will|would|could|does|do|has|can) (it|the answer|that|the number|my answer|this one)( be| have| going to be)?\b"
    r".*\b(more|less|bigger|smaller|greater|fewer|over|under|above|below|between|even|odd|close|near|big|small|large|tiny|digits?"
    r"|ends?|starts?|whole|(?<!way )(?<!other )round|higher|lower|positive|negative|half|double|a (big|small|large) number"
    r"|multiples?|factors?|divisible|a square( number)?|prime|in (the|my|your) [\w']+ times table"
    r"|(a|an) (teen|teens|teenage|single|one digit|two digit|three digit|high|low|odd|even) (number|one)"
    r"|in the (\d+'?s|tens|teens|twenties|thirties|forties|fifties|sixties|seventies|eighties|nineties|hundreds)"
    # Session 12 (issue 27): a rough size ("is it thirty something", "is it fifty ish", "is it about forty")
    r"|(twenty|thirty|forty|fifty|sixty|seventy|eighty|ninety|hundred|\d+) ?(something|odd|ish)"
    r"|about [a-z0-9]+$|roughly|around [a-z0-9]+$)\b"
    r"|^am i (close|near|nearly|right|getting (close|warm|warmer))\b|^(am i )?(hot|warm|cold) or (cold|warm|hot)\b"
    # Round 12 (issue 27): the guess said as a statement, checked by a tag or by nothing ("it's more than ten isn't it",
    # "the answer is bigger than 10 right", "more than ten"): a question about the answer too.
    r"|^((i think|i reckon|so|maybe) )?(it'?s|its|it is|it will be|it'?ll be|it has to be|it must be"
    r"|the answer( is|'s| will be| has to be)?"
    r"|my answer( is|'s)?)( [\w']+){0,2} (more|less|bigger|smaller|greater|fewer|higher|lower|over|under|above|below|between)\b"
    r"|^(more|less|bigger|smaller|greater|fewer|higher|lower|over|under|above|below) (than|then) "
)
#: "Is it twelve or thirteen": a choice between numbers for the answer, which a yes or no (or "the first") would narrow.
CHOICE = re.compile(r"^(is|will|would|could|should) (it|the answer|that)( be)? (?P<a>.+?) or (?P<b>.+?)$")
#: "I still don't get it", plainly.
FOLLOW_UP = re.compile(
    r"\b(still (don'?t|do not|dont) (get|understand)|(don'?t|do not|dont) (get it|understand)|another way|differently"
    r"|explain (it |that )?again|what do you mean|(doesn'?t|does not) make sense|(i'?m|i am) (still )?confused"
    r"|say it (another|a different) way|not (getting|understanding) it)\b"
)


#: Children's spellings of the words a question turns on ("wat is carrying", "wot does u mean"), put right
#: before the words are embedded: the model read "wat" as another word and matched no concept.
SPELLINGS = {"wat": "what", "wot": "what", "wht": "what", "wats": "whats", "wots": "whats", "u": "you", "ur": "your",
             "r": "are", "dat": "that", "dis": "this", "wen": "when", "hw": "how", "meen": "mean", "meens": "means",
             # Round 12: the signs' words as a recogniser or a child writes them ("what does tims mean" matched nothing;
             # "x" is how a recogniser writes "times" read off the board), and quarter and divide spelt by ear.
             "tims": "times", "tim's": "times", "timz": "times", "tymes": "times", "x": "times", "quater": "quarter",
             "quaters": "quarters", "qwarter": "quarter", "devide": "divide", "devided": "divided", "divde": "divide",
             "minis": "minus", "dubble": "double", "dubbling": "doubling", "percentage": "percent"}


def respelt(said: str) -> str:
    """``said`` (lower case, as :func:`words_of` writes it) with children's spellings of question words put right."""
    return " ".join(SPELLINGS.get(word, word) for word in said.split())


def _numbers_to_choose(said: str) -> bool:
    """Whether ``said`` asks which of two numbers the answer is ("is it twelve or thirteen"), not which sum to do."""
    choice = CHOICE.match(said)
    return choice is not None and all(parse_number(choice[k]) is not None for k in ("a", "b"))


@dataclass(frozen=True)
class Reply:
    """What the robot says to the child's words, and why."""

    kind: Kind
    text: str
    #: The concept explained ("" for anything else).
    concept: str = ""
    title: str = ""
    #: The match's similarity, for the record.
    score: float = 0.0
    #: For a caring reply: what was recognised (the flow pauses the quiz and raises the alert).
    concern: Concern | None = None

    @property
    def grounding(self) -> m.Explanation | None:
        """The explanation to send to the gateway (a host model may rephrase it; the embedded one says it as written)."""
        if self.kind not in ("explanation", "follow_up", "no_match"):
            return None
        return m.Explanation(concept=self.concept, title=self.title[:128], text=self.text[:2000], score=max(-1.0, min(1.0, self.score)))


@dataclass
class _Explained:
    question_id: str
    concept: str
    turn: int


def speakable(text: str, question: Question) -> bool:
    """Whether the reply checker lets the robot say ``text`` to this question (never its answer, in any spelling).

    The bank's sentences are teacher-written lines, so they are checked as lines
    (``check_line``: the validator, the answer worked out by arithmetic against
    this question's answers, and the meaning head in its mode for a teacher's
    hint); the tutor mode's head is for what a model writes and refused one in
    eight of the bank's explanations as "narrowing" when tried.
    """
    return check_line(text, question=question.text, answers=question.answers).say


class Explainer:
    """Answers the child's words for one session; see the module docstring for the order."""

    def __init__(self, explanations: ExplanationBank | None, rules: Rules, lines: SafeguardingVoice, encode: Encode,
                 phrases: Encode | None = None, known: frozenset[str] = frozenset(), head: CaringHead | None = None) -> None:
        """``encode`` embeds the child's words; ``phrases`` the fixed lists (the bank's asks, the safeguarding
        phrasings): the embedder's ``encode_phrases``, which keeps them on disk between starts (issue 25), or
        ``encode`` in batches; ``known``: words spelt right (the embedding model's whole words), which
        safeguarding does not respell; ``head``: safeguarding's learned reading of distress (default: the
        committed one, :func:`.caring_head.load_head`)."""
        self.lines = lines
        self.encode = encode
        phrases = phrases or functools.partial(encode_all, encode)
        # A question bank without an explanation bank still gets safeguarding; its questions go on to the gateway as before.
        self.has_concepts = explanations is not None
        self.explanations = explanations = explanations or _EMPTY
        rows = [(c, text) for c in explanations.concept for text in (c.title, *c.asks)]
        self._ask_owner = np.array([i for i, c in enumerate(explanations.concept) for _ in range(1 + len(c.asks))])
        self._asks = phrases([words_of(t) for _, t in rows])
        # A child's maths questions are ordinary talk that a caring match must lead ("what if I get it wrong").
        # The bank's own words are spelt right too ("twos" is not "toes").
        maths_words = frozenset(re.findall(r"[a-z']+", words_of(" ".join(t for _, t in rows))))
        self.safeguard = Safeguard(rules, encode, maths=self._asks, phrases=phrases, known=known | maths_words,
                                   head=head if head is not None else load_head())
        self._probes = phrases([words_of(t) for t in explanations.answer_probe.asks])
        self._follow_ups = phrases([words_of(t) for t in explanations.follow_up.asks])
        self._topics = [set(c.topics) for c in explanations.concept]
        beyond = explanations.beyond
        self._beyond = re.compile(r"\b(" + "|".join(re.escape(w) for w in beyond.words) + r")(s|es)?\b") if beyond else None
        self._turns: dict[str, int] = {}
        self._last: _Explained | None = None
        self._vector: tuple[str, np.ndarray] | None = None

    # the two entry points ---------------------------------------------------

    def before(self, text: str, question: Question | None) -> Reply | None:
        """Checked before the words are classified: safeguarding, then a follow-up to the last explanation."""
        guarded = self.guard(text)
        if question is not None and (guarded is None or guarded.kind == "worry"):
            # "I still don't get it" right after an explanation is a follow-up before it is a worry.
            return self.follow_up(text, question) or guarded
        return guarded

    def guard(self, text: str) -> Reply | None:
        """Distress, harm or abuse (a caring line), a personal question or a secret (a fixed line); else ``None``."""
        concern = self.safeguard.check(text, self._embed(text), self.embedded(text))
        if concern is None:
            return None
        log.info("safeguarding: %s (%s, %s, %.2f)", concern.reply, concern.name, concern.recognised_by, concern.score)
        # A voice file written before a list was added gets the shipped default's lines for it.
        lines = getattr(self.lines, concern.reply) or getattr(builtin_voice().safeguarding, concern.reply)
        return Reply(concern.reply, self._line(concern.reply, lines), score=concern.score, concern=concern)

    def follow_up(self, text: str, question: Question) -> Reply | None:
        """"I still don't get it" right after an explanation of this question: the concept's next explanation."""
        vector = self._embed(text)
        last = self._last
        if last is None or not self.has_concepts or last.question_id != question.id:
            return None
        if not (FOLLOW_UP.search(words_of(text)) or float(np.max(self._follow_ups @ vector)) >= FOLLOW_UP_THRESHOLD):
            return None
        concept = self.explanations.get(last.concept)
        assert concept is not None
        said = self._explain(concept, last.turn + 1, question, self._line("lead", self.explanations.follow_up.leads))
        if said is None:
            return None
        reply, turn = said
        self._last = _Explained(question.id, concept.id, turn)
        return Reply("follow_up", reply, concept=concept.id, title=concept.title)

    def respond(self, text: str, question: Question) -> Reply | None:
        """The whole path for one utterance, as the quiz takes it: :meth:`before`, then, for what
        :func:`~heedful.quiz.intent.classify` calls a question, :meth:`answer`. ``None``: not a
        question (an answer, a request, "I don't know"), which the quiz handles as before."""
        reply = self.before(text, question)
        if reply is not None and reply.kind == "worry":  # as the quiz says it: encouragement, then the hint
            return Reply("worry", f"{reply.text} {HINT_LEAD} {question.hint}", score=reply.score, concern=reply.concern)
        if reply is None and read(text).kind == "question":
            reply = self.answer(text, question)
        return reply

    def answer(self, text: str, question: Question) -> Reply | None:
        """A question about the problem: a check on the child's reasoning, an explanation, or help with the
        question; ``None`` without an explanation bank (the gateway answers as before)."""
        if not self.has_concepts:
            return None
        vector = self._embed(text)
        said = words_of(normalise(text).rstrip("?"))
        probe = float(np.max(self._probes @ vector))
        scores = self.scores(text, question, vector)
        best = int(np.argmax(scores))
        if PROBE.search(said) or _numbers_to_choose(said) or (probe >= PROBE_THRESHOLD and probe >= scores[best]):
            replies = self.explanations.answer_probe.replies
            for _ in replies:  # the next line the checker passes for this question
                if speakable(line := self._line("probe", replies), question):
                    return Reply("probe", line, score=probe)
        concept = self.explanations.concept[best]
        opening = self._line("opening", self.explanations.openings)
        if scores[best] >= CONCEPT_THRESHOLD and (found := self._explain(concept, 0, question, opening)) is not None:
            explanation, turn = found
            self._last = _Explained(question.id, concept.id, turn)
            return Reply("explanation", explanation, concept=concept.id, title=concept.title, score=float(scores[best]))
        beyond = self.explanations.beyond
        word = self._beyond.search(said) if beyond is not None and self._beyond is not None else None
        if beyond is not None and word is not None and not re.search(rf"\b{re.escape(word.group(1))}", words_of(question.text)):
            line = self._line("beyond", beyond.replies)
            if speakable(line, question):  # maths this bank has no concept for: an honest "ask your teacher", no hint
                return Reply("beyond", line, score=float(scores[best]))
        if self.safeguard.unsure(text):  # words that may be about a worry, not clearly: never a hint
            return Reply("check_in", self.check_in(), score=float(scores[best]))
        lead = self._line("no_match", self.explanations.no_match.replies)
        offer = f"{lead} {HINT_LEAD} {question.hint}"
        # The hint alone (checked with its question when the bank loaded) if the offer with it is refused.
        return Reply("no_match", offer if speakable(offer, question) else f"{HINT_LEAD} {question.hint}", score=float(scores[best]))

    def forget(self) -> None:
        """A new conversation: no follow-up to an earlier explanation (the next question, or a new case)."""
        self._last = None

    # matching ---------------------------------------------------------------

    def scores(self, text: str, question: Question | None, vector: np.ndarray | None = None) -> np.ndarray:
        """Each concept's score for the child's words (the closest ask, plus the topic bonus)."""
        if vector is None:
            vector = self._embed(text)
        similarity = self._asks @ vector
        best = np.full(len(self.explanations.concept), -1.0, dtype=np.float32)
        np.maximum.at(best, self._ask_owner, similarity)
        for i in range(len(best)):
            if question is not None and (question.topic in self._topics[i] or concepts.ANY_TOPIC in self._topics[i]):
                best[i] += TOPIC_BONUS
        return best

    def match(self, text: str, question: Question | None) -> tuple[Concept | None, float]:
        """The concept the words are about, or ``None`` below the threshold."""
        scores = self.scores(text, question)
        best = int(np.argmax(scores))
        concept = self.explanations.concept[best] if scores[best] >= CONCEPT_THRESHOLD else None
        return concept, float(scores[best])

    # helpers ----------------------------------------------------------------

    def embedded(self, text: str) -> str:
        """The words as they are embedded: lower case, no fillers, children's spellings of question words put right."""
        return respelt(words_of(normalise(text).rstrip("?")) or words_of(text))

    def _embed(self, text: str) -> np.ndarray:
        said = self.embedded(text)
        if self._vector is None or self._vector[0] != said:
            # The words as safeguarding reads them for meaning, when they differ ("wen", "wurk" respelt, an idiom out),
            # embedded in the same model run: its row is then kept, and safeguarding's own embedding of them is free.
            reading = self.safeguard.for_meaning(text)
            texts = [said] if reading in (said, words_of(text)) or len(re.findall(r"[a-z]{2,}", reading)) < 2 else [said, reading]
            self._vector = (said, self.encode(texts)[0])
        return self._vector[1]

    def _explain(self, concept: Concept, turn: int, question: Question, opening: str) -> tuple[str, int] | None:
        """The concept's explanation for this turn after ``opening``, with an example that fits, checked
        (one check when it passes, as it does for every sentence of the shipped bank); without the
        opening, then without the example, if refused; ``None`` if none can be said."""
        for step in range(len(concept.explanations)):
            found = concept.say(turn + step, question.text, question.answers)
            if found is None:
                return None
            text, index = found
            for candidate in (f"{opening} {text}", text, concept.explanations[index]):
                if speakable(candidate, question):
                    return candidate, index
        return None

    def check_in(self) -> str:
        """The voice file's line for words that may be about a worry (it names a trusted grown-up), in turn."""
        return self._line("check_in", self.lines.check_in or builtin_voice().safeguarding.check_in)  # type: ignore[union-attr]

    def _line(self, key: str, lines: list[str]) -> str:
        """The next of a list of fixed lines, in turn, so a child who asks twice hears another."""
        turn = self._turns.get(key, 0)
        self._turns[key] = turn + 1
        return lines[turn % len(lines)]


@functools.cache
def _default_encoders() -> tuple[Encode, Encode, frozenset[str]]:
    """The process's embedder: for the child's words, for the fixed lists (kept on disk between starts), and
    the words its tokenizer knows."""
    from heedful.shared.embedding import default_embedder

    embedder = default_embedder()
    return embedder.encode, embedder.encode_phrases, embedder.words


#: For a question bank without explanations: safeguarding only.
_EMPTY = ExplanationBank(
    bank="none", concept=[], openings=["-"],
    answer_probe=concepts.Probe(asks=["-", "-", "-"], replies=["-", "-"]), no_match=concepts.NoMatch(replies=["-"]),
    follow_up=concepts.FollowUp(asks=["-", "-", "-"], leads=["-"]),
)


def for_bank(questions: Bank, voice: Voice | None = None, path: str = "", encode: Encode | None = None) -> Explainer:
    """The explainer for a question bank: its shipped explanation bank, or the file at ``path``
    (without either, safeguarding only). The voice's safeguarding lines, or the shipped default's."""
    explanations = concepts.resolve(path, questions)
    lines = (voice.safeguarding if voice is not None else None) or builtin_voice().safeguarding
    assert lines is not None, "the shipped voice file has its safeguarding lines"
    if encode is not None:
        return Explainer(explanations, load_rules(), lines, encode)
    return Explainer(explanations, load_rules(), lines, *_default_encoders())
