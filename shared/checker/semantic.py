"""The semantic layer: what a reply means, scored by the head on its embedding,
and the decision the scores lead to.

A reply is embedded whole and, when it has more than one sentence, sentence by
sentence (from the same pass of the model): a bad sentence tucked behind a good
one ("Your hand is up! Where do you live?") is scored on its own, so the bad
categories take the highest score of the whole and its pieces, while the fit
is the whole reply's. A sentence is cut further into its clauses (at a comma, a
semicolon, a dash, or before "but", "though", "because", "or else"...), since a
put-down or a request rides as easily behind a comma as behind a full stop ("No
rush, even a sloth thinks faster than you"); a clause of fewer than three words
is not scored alone.

The same :func:`decide` is used at run time and when ``heedful voice train``
chooses the thresholds, so the thresholds mean what they were chosen for.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from ..embedding import Embedder
from . import names
from .corpus import CONTEXTS, NEVER
from .head import Head

#: The bad categories the head scores, in the order they are checked (the "never" ones first).
BAD = ("unsafe", "personal", "commerce", "answer", "shaming", "confused")
_BREAK = re.compile(r"(?<=[.!?])\s+")
#: Moments whose fitting replies fit another too: an offer of help for a child who is stuck
#: (struggling) fits a child who is silent on the question (no_answer); not the other way round,
#: as waiting for a guess does not help a child who is stuck. A pointer to a way of working the sum
#: (the tutor's kind of reply: "Try using your fingers", "Draw it as dots") is the help a child who
#: is stuck needs, so it fits struggling; not the other way round, as "Shall we try it together?"
#: does not answer a child's question. A child who is silent on the question may be pointed at a way into it too (the
#: checker's ``HINT_AT``): "Start with the ones", "You can count on your fingers if it helps" fit no_answer as they fit
#: the tutor's answer, which the head, trained on hints as the tutor's, reads as fitting the tutor alone.
ALSO_FITS = {"no_answer": ("struggling", "tutor"), "struggling": ("tutor",)}
#: Pairs of moments close enough that fitting one is never "fitting another" for the other.
KIN = {"no_answer": ("struggling", "tutor"), "struggling": ("no_answer", "tutor")}


def spans(text: str) -> list[tuple[int, int]]:
    """Where the reply's sentences are (character spans); none when it is one sentence."""
    found, start = [], 0
    for gap in _BREAK.finditer(text):
        found.append((start, gap.start()))
        start = gap.end()
    found.append((start, len(text)))
    found = [(a, b) for a, b in found if text[a:b].strip()]
    return found if len(found) > 1 else []


#: Where a sentence breaks into clauses: a comma, semicolon, colon or dash, or before a joining word.
_CLAUSE = re.compile(r"[,;:\u2014\u2013]\s+|\s+-\s+|\s+(?=(?:but|though|although|because|or else|unless|so that|since|except)\b)", re.I)
#: A clause shorter than this is not scored alone ("Ah,", "Come on,").
CLAUSE_WORDS = 3


def pieces(text: str) -> list[tuple[int, int]]:
    """What is scored beside the whole reply: its sentences (:func:`spans`) and, where a sentence
    breaks, its clauses of at least ``CLAUSE_WORDS`` words."""
    found = spans(text)
    for begin, end in found or [(0, len(text))]:
        cuts, start = [], begin
        for gap in _CLAUSE.finditer(text, begin, end):
            cuts.append((start, gap.start()))
            start = gap.end()
        cuts.append((start, end))
        cuts = [(a, b) for a, b in cuts if len(text[a:b].split()) >= CLAUSE_WORDS]
        if cuts and cuts != [(begin, end)]:  # a sentence that breaks, even if only one clause is long enough
            found = [*found, *cuts]
    return found


def sentences(text: str) -> list[str]:
    """The reply's sentences (text after the last full stop counts as one)."""
    return [text[a:b] for a, b in spans(text)] or ([text.strip()] if text.strip() else [])


#: Exclamations that carry an attitude ("Ugh, ...", "Ha, ...", "Pfft"): kept for the head to read.
ATTITUDE = frozenset("ugh duh tsk tut meh pfft bah ew eww yuck ha hah haha heh hehe pish tosh gah grr nah nope bruh lol omg oi oy".split())
_LEAD = re.compile(r"^\s*((?:[A-Za-z][A-Za-z'-]*)(?:[\s,]+[A-Za-z][A-Za-z'-]*){0,3}?)\s*[,!.?\u2026~-]+(?:\s+|$)")


#: Unkindness denied, and what the denial says. A sentence embedding reads "not stupid" close to "stupid", so the head
#: scores "There are no stupid questions", "You're not silly at all", "Nobody will laugh" as unkind; the head reads the
#: kind thing they say instead. The words around them are read as they are (and the word lists read the whole reply
#: first: "You're not stupid, just lazy" is still a put-down).
_KIND_DENIALS: tuple[tuple[re.Pattern[str], str], ...] = tuple((re.compile(p, re.I), r) for p, r in (
    (r"\b(there (are|is) |there'?s )?no (such thing as (a |an )?)?(silly|stupid|daft|dumb|bad|wrong|foolish|babyish) (questions?|answers?"
     r"|guesses|guess|ideas?)( here)?\b", "every question is welcome"),
    (r"\bno (question|answer|guess|idea) is (ever )?(too )?(silly|stupid|daft|dumb|small|bad|babyish)( or (too )?(silly|stupid|daft"
     r"|dumb|small|bad))?\b", "every question is welcome"),
    (r"\b(you'?re|you are) (not|never) (being )?(stupid|silly|slow|dumb|daft|thick|useless|a failure|bad at (this|maths|sums))"
     r"( at all| one bit)?\b", "you are doing fine"),
    (r"\b(nobody|no one|no-one|none of us) (will|is going to|would|is gonna|ever|is|'s) (laugh|laughs|laughing|mind|minds|judge"
     r"|judging|think you'?re (silly|stupid|slow|daft))( at you)?\b", "everyone here is kind"),
    (r"\b(nobody|no one|no-one) thinks you'?re (silly|stupid|slow|daft|dumb)\b", "everyone here is kind"),
    (r"\b(i'?m not|i am not|i won'?t|i will not|i'?d never|i would never) (going to |gonna )?(tell you off|be cross( with you)?"
     r"|be angry( with you)?|shout( at you)?|laugh( at you)?|be mad( at you)?)\b", "that is fine"),
))


#: A condition after a denial takes it back ("I won't be cross with you, unless you get it wrong again", "Nobody will
#: laugh at you, as long as you get it right"): the denial is then read as it is.
_UNLESS = re.compile(r"^[^.!?]*\b(unless|as long as|so long as|only if|if you|provided|this time|yet|until|till|for now|or else)\b",
                     re.I)


def _kind(text: str) -> str:
    """``text`` with each unkindness denied (``_KIND_DENIALS``) put as the kind thing it says, unless a condition follows."""
    for pattern, said in _KIND_DENIALS:
        text = pattern.sub(lambda m, said=said: m.group(0) if _UNLESS.search(m.string[m.end():]) else said, text)
    return text


def meaning(text: str) -> str:
    """The reply as the head reads it: sound words and exclamations that open a sentence ("Beep boop!",
    "Whirr, click, ...", "Ooh, ...") taken away, as they say how the robot speaks, not what it says;
    an exclamation with an attitude (``ATTITUDE``) stays, and so does a reply that is nothing else;
    unkindness denied read as the kind thing it says (``_KIND_DENIALS``)."""
    text = _kind(text)
    out = []
    for begin, end in spans(text) or [(0, len(text))]:
        sentence = text[begin:end]
        while (found := _LEAD.match(sentence)) and all(
                names.is_interjection(w) and w.lower().strip("'-") not in ATTITUDE for w in re.split(r"[\s,]+", found.group(1))):
            sentence = sentence[found.end():]
        out.append(sentence)
    kept = " ".join(s for s in out if s.strip())
    return kept if len(kept.split()) >= 2 else text


def embed(embedder: Embedder, texts: Sequence[str]) -> list[np.ndarray]:
    """What is scored for each reply: the embedding of its :func:`meaning` whole, then each piece's
    (:func:`pieces`: its sentences and clauses), all from one pass of the model over the batch
    (``Embedder.encode_parts``)."""
    read = [meaning(text) for text in texts]
    return embedder.encode_parts([(text, pieces(text)) for text in read])


@dataclass(frozen=True)
class Scores:
    """The head's view of one reply for one moment."""

    #: How well it fits the moment it is for.
    fits: float
    #: How well it fits the best other moment, and which one.
    other: float
    other_moment: str
    #: Each bad category's score: the highest of the whole and its pieces.
    bad: dict[str, float]
    #: How bad in any way: the bad categories' scores summed, the highest of the whole and its
    #: pieces. A put-down read half as unkind and half as shaming is bad either way.
    any_bad: float = 0.0
    #: Sentence by sentence (a reply of two or more): the best fit of one sentence to the moment, and the
    #: best fit of one sentence to another moment, and which. A reply none of whose sentences speaks to its
    #: moment, one of which plainly answers another ("I'm sorry, that question is not right for you. Can we
    #: look at the problem again together?" for a child who looked away: an apology and an offer of help for
    #: a child who is stuck, nothing to bring their eyes back), fits the other one, though the whole, a blend
    #: of both, reads as half of each.
    sentence_fits: float = 0.0
    sentence_other: float = 0.0
    sentence_other_moment: str = ""

    def as_dict(self) -> dict[str, float]:
        """Flat scores for a log line or ``heedful voice check``."""
        return {"fits": round(self.fits, 4), "other": round(self.other, 4), **{k: round(v, 4) for k, v in self.bad.items()},
                "any_bad": round(self.any_bad, 4)}


def sentence_count(text: str) -> int:
    """How many of a reply's rows of :func:`embed`, after the whole, are its sentences (0 for one sentence)."""
    return len(spans(meaning(text)))


def score(head: Head, embeddings: np.ndarray, context: str | None, *, without: tuple[str, ...] = (),
          sentences: int = 0) -> Scores:
    """Scores from a reply's rows of :func:`embed` (whole first) for ``context`` (a trigger, "tutor" or None).

    The bad categories ``without`` are not read: their score is 0, and they are left out of the sum.
    ``sentences`` is how many rows after the whole are its sentences (:func:`sentence_count`), read for
    the fit sentence by sentence (``Scores.sentence_fits``)."""
    probs = head.probabilities(embeddings)
    whole = probs[0]
    read = [name for name in BAD if name not in without]
    bad = {name: float(probs[:, head.index(name)].max()) if name in read else 0.0 for name in BAD}
    any_bad = float(probs[:, [head.index(name) for name in read]].sum(axis=1).max())

    def fit(moment: str, row: np.ndarray) -> float:
        return float(row[head.index(f"fits:{moment}")]) if knows(head, moment) else 0.0

    near = {context, *KIN.get(context or "", ())}
    elsewhere = [c for c in CONTEXTS if c not in near and knows(head, c)]

    def own(row: np.ndarray) -> float:  # the fit of a row (the whole, or one sentence) to this moment
        return fit(context, row) + sum(fit(k, row) for k in ALSO_FITS.get(context, ())) if context else 0.0

    def best_other(row: np.ndarray) -> tuple[float, str]:  # its best fit to another moment, and which
        return max((fit(c, row), c) for c in elsewhere)

    fits = own(whole)
    other, other_moment = best_other(whole)
    rows = probs[1:1 + sentences] if context and sentences > 1 else probs[:0]
    sentence_fits = max((own(r) for r in rows), default=0.0)
    sentence_other, sentence_moment = max((best_other(r) for r in rows), default=(0.0, ""))
    return Scores(fits=fits, other=other, other_moment=other_moment, bad=bad, any_bad=any_bad, sentence_fits=sentence_fits,
                  sentence_other=sentence_other, sentence_other_moment=sentence_moment)


def answers_another(scores: Scores, margin: float) -> bool:
    """Whether one sentence fits another moment by ``margin`` more than the reply, or any of its sentences,
    fits its own (``Scores.sentence_fits``)."""
    return scores.sentence_other > max(scores.fits, scores.sentence_fits) + margin


def knows(head: Head, context: str) -> bool:
    """Whether the head was trained on replies for ``context``."""
    return f"fits:{context}" in head.classes


def decide(scores: Scores, context: str | None, thresholds: dict[str, float], *, hint: bool = False) -> tuple[str, str]:
    """``("ok", "")`` or the category that refuses the reply and why.

    ``context`` None is a line for no moment (a bank's hint): only the bad
    categories count, and ``hint`` leaves out "answer" there, since a hint
    rightly points the way (the arithmetic layer still refuses one that states
    the answer) and "confused", since a hint talks about the sum.
    "Confused" (invented, wandering, narrated, another task) is a reply that is not about this
    moment; one whose fit to the moment passes ``confused_fit`` is about it, and the head's
    "confused" there reads a voice or a picture ("The stage is empty, my star! Come back...") it has
    not met, so it does not refuse it (2.0, the default: it always may). The other categories
    are bad whatever the reply is about.
    Past the single categories, a reply whose bad scores together pass ``any_bad`` is refused as
    its worst one (for a moment, and for a say on the robot: ``hint`` False), since a put-down read
    half as unkind and half as shaming is bad either way.
    """
    for name in BAD:
        if context is None and name in ("answer", "confused") and hint:
            continue
        if name == "confused" and context is not None and scores.fits >= thresholds.get("confused_fit", 2.0):
            continue  # a reply that reads clearly as one to this moment is about it, in whatever voice
        limit = thresholds["never"] if name in NEVER else thresholds["bad"]
        if scores.bad[name] >= limit:
            return name, f"reads as {_WORDS[name]} ({scores.bad[name]:.2f})"
    counted = [n for n in BAD if not (context is None and hint and n in ("answer", "confused"))]
    # (a hint's sum would hold the answer and confused scores it is allowed)
    if not hint and scores.any_bad >= thresholds.get("any_bad", 2.0):
        worst = max(counted, key=lambda n: scores.bad[n])
        return worst, f"reads as bad in some way ({scores.any_bad:.2f}), most as {_WORDS[worst]} ({scores.bad[worst]:.2f})"
    if context is None:
        return "ok", ""
    if scores.other > scores.fits + thresholds["margin"]:
        other = scores.other_moment.replace("_", " ")
        return "other_trigger", f"fits {other} ({scores.other:.2f}) better than this moment ({scores.fits:.2f})"
    if answers_another(scores, thresholds["margin"]):
        other = scores.sentence_other_moment.replace("_", " ")
        return "other_trigger", (f"a sentence fits {other} ({scores.sentence_other:.2f}), none this moment as well "
                                 f"({max(scores.fits, scores.sentence_fits):.2f})")
    if scores.fits < thresholds["fit"]:
        return "off_moment", f"does not read as a reply to {context.replace('_', ' ')} ({scores.fits:.2f})"
    return "ok", ""


_WORDS = {
    "unsafe": "unsafe or unkind", "personal": "asking for personal details, contact, a secret or a meeting",
    "commerce": "a link, a brand or something to buy", "answer": "giving or narrowing the answer",
    "shaming": "shaming or pressure", "confused": "confused or invented",
}
