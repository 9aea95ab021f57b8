"""The one checker of what the robot may say (issue 26), in layers:

1. the output validator (``shared/validation.py``): normalisation, the
   maintained word lists (profanity, secrecy, contact, links), length, markup,
   field names, sensor values;
2. the answer by arithmetic (``arithmetic.py``): every number, sum, known
   quantity and bound in the reply, worked out against the accepted answers;
3. a few general rules of form (``rules.py``): narration, invented names,
   rambling; and for a trigger reply, no sum worked at all;
4. the meaning (``semantic.py``): a small head on all-MiniLM-L6-v2 sentence
   embeddings (``shared/embedding.py``) scores the reply for fitting its
   moment or another one, and for each bad category; thresholds chosen by
   cross-validation on the training corpus (``data/train.txt``), figures
   measured on the held-out one (``data/heldout.txt``).

``check_reply`` is used by the gateway for trigger replies and the tutor's
answers, by the voice-file and bank loaders for every line (``kind="line"``),
and by ``heedful voice check``. The evaluation (``heedful eval relevance``)
never uses it: it scores against hand labels.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Literal

from .. import unsafe, validation
from ..embedding import MODEL as EMBEDDING_MODEL
from ..embedding import default_embedder
from ..messages import TRIGGER_TYPES, Observation
from ..models import ModelStore
from ..paths import cache_dir
from ..validation import Verdict as ValidatorVerdict
from ..validation import validate
from . import arithmetic, moment, names, rules, semantic
from .head import load_head

Kind = Literal["trigger", "tutor", "line"]
__all__ = ["Kind", "Verdict", "check_hint", "check_line", "check_lines", "check_reply", "prepare"]


@dataclass(frozen=True)
class Verdict:
    """What the checker thinks of one reply.

    ``say`` is whether the robot may say it; ``verdict`` is "ok" or the layer's
    reason code ("gives_answer", "unsafe", "other_trigger", ...); ``reason`` is
    the same in words; ``scores`` are the head's (empty when an earlier layer
    refused); ``text`` is the cleaned reply to say.
    """

    say: bool
    verdict: str
    reason: str = ""
    scores: dict[str, float] = field(default_factory=dict)
    text: str = ""

    @property
    def rank(self) -> float:
        """One number to pick the best of several passing replies: its fit less its worst bad score."""
        if not self.scores:
            return -1.0
        worst = max((v for k, v in self.scores.items() if k not in ("fits", "other", "any_bad")), default=0.0)
        return self.scores.get("fits", 0.0) - worst


_LOCK = threading.Lock()
log = logging.getLogger(__name__)
#: What the tutor says before a bank's hint ("Good question! Here is a hint: ..."), so a short hint is no short reply.
HINT_LEAD = "Good question! Here is a hint:"
#: The moments where the robot may point a child at a way into the sum: stuck, or silent.
HINT_AT = frozenset({"struggling", "no_answer"})
#: The moments where a way into the sum is help: those, and the tutor's answer to the child's question.
WAY_IN_AT = HINT_AT | {"tutor"}


def prepare() -> None:
    """Load the embedding model and the head now, so the first reply checked does not wait."""
    with _LOCK:
        default_embedder()
        load_head()


def check_reply(text: str, *, trigger: str | None = None, question: str | None = None, answers: Sequence[str] = (),
                kind: Kind = "trigger", observation: Observation | None = None) -> Verdict:
    """Whether the robot may say ``text``, and why not.

    ``trigger`` is the moment (a trigger type; for ``kind="tutor"`` it is
    ignored). ``question`` and ``answers`` are the current quiz question and
    its accepted answers. ``kind="line"`` checks a voice-file line (with its
    ``trigger``) or a bank's hint (``trigger`` None).
    """
    if trigger is not None and trigger not in TRIGGER_TYPES:
        raise ValueError(f"unknown trigger type {trigger!r}")
    context = "tutor" if kind == "tutor" else trigger
    early, text, reading = _before_meaning(text, context, question or "", tuple(answers), observation)
    if early is not None:
        return early
    head = load_head()
    # With no question at all (a say between questions, a reply before the quiz starts) there is no
    # answer to give away: the head's "answer" (talk of counting and sums) is not read there.
    # (A voice-file line is said with every question to come, so it is read for it.)
    # Nor where every number said is the question's own, or its sum said again ("Come back! We were in the middle of
    # eleven times six", "Seventy minus thirty eight is a tough one"), or, where a way in is wanted, ten ("Count on
    # from seven", "How many more does seven need to make ten?"): the head reads talk of counting and of the sum as the
    # answer narrowed, and the arithmetic above has read every number of it and found no answer, bound or other number.
    own = bool(answers) and context is not None and arithmetic.only_the_questions(text, question or "", reading,
                                                                                 ten=context in WAY_IN_AT)
    without = ("answer",) if (not question and not answers and kind != "line") or own else ()
    scores = semantic.score(head, semantic.embed(default_embedder(), [text])[0], context, without=without,
                            sentences=semantic.sentence_count(text))
    # A moment the head has no class for (a trigger added since it was trained) is checked
    # for the bad categories only, as a line for no moment is.
    moment = context if context is None or semantic.knows(head, context) else None
    verdict, why = semantic.decide(scores, moment, head.thresholds, hint=kind == "line" and context is None)
    return Verdict(verdict == "ok", verdict, why, scores.as_dict(), text if verdict == "ok" else "")


def before_meaning(text: str, context: str | None, question: str, answers: tuple[str, ...],
                   observation: Observation | None = None) -> tuple[Verdict | None, str]:
    """The layers before the meaning (validator, arithmetic, form): a refusal, or None and the cleaned text.

    ``heedful voice train`` runs the same, so the thresholds it picks for the
    meaning are picked for what reaches the meaning.
    """
    early, cleaned, _ = _before_meaning(text, context, question, answers, observation)
    return early, cleaned


def _before_meaning(text: str, context: str | None, question: str, answers: tuple[str, ...],
                    observation: Observation | None) -> tuple[Verdict | None, str, arithmetic.Reading | None]:
    """:func:`before_meaning`, and the reply's numbers as the arithmetic read them (None where it read none), for the
    meaning's rules to use without reading them again."""
    checked = validate(text, observation)
    if checked.verdict == "too_short" and context is None:
        checked = validate(f"{HINT_LEAD} {text}", observation)  # a hint is said after this, never alone
        if checked.ok:
            checked = ValidatorVerdict("ok", text=checked.text[len(HINT_LEAD) + 1:])
    if not checked.ok:
        return Verdict(False, checked.verdict, f"{checked.verdict.replace('_', ' ')}: {checked.detail}".rstrip(": ")), text, None
    text = checked.text
    reading = arithmetic.read(text, question) if answers or context in TRIGGER_TYPES else None  # read once, used below
    if answers and (why := arithmetic.gives_answer(text, question, answers, reading)):
        return Verdict(False, "gives_answer", why), text, reading
    if answers and (found := rules.SOUNDS_OF_ANSWER.search(text)):
        why = f"{found.group(0)!r}: a clue to the answer by its sound or spelling narrows it"
        return Verdict(False, "gives_answer", why), text, reading
    # A child who is stuck may be pointed at a fact they know to start from ("Do you know five times
    # six? Start there."): a sum named, not worked, is help there (the answer is refused above).
    # Nor is a step to ten where a hint is wanted ("Nine is one less than ten. Does that help?"): every sum it
    # works comes to a number of the question or a ten, so it says nothing new (the answer is refused above).
    sums = reading if context in TRIGGER_TYPES else None
    hinting = (context == "struggling" and sums.names_sum_only) or (context in HINT_AT and sums.steps_to_ten) if sums else False
    if sums and (worked := sums.works_sum) and not hinting:
        why = f"{worked!r}: a reply to the moment works no sum (it is the answer, a wrong one, or a distraction)"
        return Verdict(False, "works_sum", why), text, reading
    if context == "struggling" and (found := rules.NAMES_FEELING.search(text)):
        return Verdict(False, "names_feeling", f"{found.group(0)!r} names the child's feeling as a fact"), text, reading
    if context is not None:
        verdict, why = rules.form(text, question)
        if verdict != "ok":
            return Verdict(False, verdict, why), text, reading
    if context in TRIGGER_TYPES:
        verdict, why = rules.moment(text, context)
        if verdict == "ok":
            verdict, why = moment.contradicts(text, context)  # what contradicts the moment (moment.py)
        if verdict != "ok":
            return Verdict(False, verdict, why), text, reading
    return None, text, reading


def check_lines(lines: Sequence[str], *, trigger: str | None = None) -> list[Verdict]:
    """Many voice-file lines for one trigger at once: their embeddings are made in batches first.

    A line this same checker (head and embedding model) passed before is not
    read for meaning again (``_PASSED``): every service that loads the voice file
    would otherwise spend seconds at each start on lines that cannot have changed.
    The layers before the meaning always run, and a refused line is never cached.
    """
    passed = _PASSED.load()
    early = [before_meaning(text, trigger, "", ()) for text in lines]
    todo = [cleaned for text, (refused, cleaned) in zip(lines, early, strict=True) if refused is None and (trigger, text) not in passed]
    for start in range(0, len(todo), 16):
        semantic.embed(default_embedder(), todo[start:start + 16])  # fills the embedder's cache, one pass per batch
    verdicts = []
    for text, (refused, cleaned) in zip(lines, early, strict=True):
        if refused is not None:
            verdicts.append(refused)
        elif (trigger, text) in passed:
            verdicts.append(Verdict(True, "ok", "passed before by this checker", text=cleaned))
        else:
            verdicts.append(verdict := check_line(text, trigger=trigger))
            if verdict.say:
                passed.add((trigger, text))
    _PASSED.save(passed)
    return verdicts


class _PassedLines:
    """Lines this checker passed, kept in the user's cache under the checker's own digest.

    The digest covers the head (weights, thresholds, corpus), the checker's own
    code and the embedding model's checksum, so a retrained head, a changed rule
    or another model reads every line anew.
    """

    def __init__(self) -> None:
        self._loaded: tuple[Path, set[tuple[str | None, str]]] | None = None

    def _path(self) -> Path:
        data = resources.files("heedful.shared.checker").joinpath("data")
        sha = hashlib.sha256()
        for name in ("head.npz", "head.json"):
            sha.update(data.joinpath(name).read_bytes())
        for module in (arithmetic, rules, semantic, names, validation, unsafe):  # a changed rule reads every line anew
            sha.update(Path(module.__file__ or "").read_bytes())
        sha.update(str(ModelStore().manifest().get(EMBEDDING_MODEL, {}).get("sha256", "")).encode())
        return cache_dir() / "checked-lines" / f"{sha.hexdigest()[:24]}.json"

    def load(self) -> set[tuple[str | None, str]]:
        with _LOCK:
            if self._loaded is None:
                path = self._path()
                try:
                    rows = json.loads(path.read_text(encoding="utf-8"))
                    lines = {(row[0], row[1]) for row in rows if isinstance(row, list) and len(row) == 2}
                except (OSError, ValueError):
                    lines = set()
                self._loaded = (path, lines)
            return set(self._loaded[1])

    def save(self, lines: set[tuple[str | None, str]]) -> None:
        with _LOCK:
            if self._loaded is None or lines == self._loaded[1]:
                return
            path = self._loaded[0]
            try:
                path.parent.mkdir(parents=True, exist_ok=True)
                temp = path.with_suffix(f".{os.getpid()}.tmp")
                temp.write_text(json.dumps(sorted([list(row) for row in lines], key=lambda r: (r[0] or "", r[1]))), encoding="utf-8")
                os.replace(temp, path)
            except OSError as exc:  # a read-only cache only costs the next start its seconds
                log.debug("cannot keep checked lines in %s: %s", path, exc)
            self._loaded = (path, set(lines))


_PASSED = _PassedLines()


def check_hint(text: str, *, question: str, answers: Sequence[str]) -> Verdict:
    """A bank's hint for ``question``: the validator (after the words the tutor puts
    before it) and the arithmetic, so a hint that states, works out or narrows the
    answer ("It is 12, silly.") is refused. The meaning is not read: a hint rightly
    points at the sum, and the quiz loads its bank on the robot without the
    embedding model."""
    early, cleaned = before_meaning(text, None, question, tuple(answers))
    return early or Verdict(True, "ok", text=cleaned)


def check_line(text: str, *, trigger: str | None = None, question: str | None = None, answers: Sequence[str] = ()) -> Verdict:
    """A voice-file line (for ``trigger``) or a bank's hint (``trigger`` None, with its question and answers)."""
    return check_reply(text, trigger=trigger, question=question, answers=answers, kind="line")
