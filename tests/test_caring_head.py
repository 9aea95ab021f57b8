"""Safeguarding's learned reading of distress (issue 27): the committed head, OR-ed with the list.

On the real embedding model and the committed head (``quiz/safeguarding_head/``). The sentences
here are in none of its training files, nor in any question set: the head reads them as new words.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from heedful.quiz import bank as banks
from heedful.quiz import concepts
from heedful.quiz.engine import QuizEngine
from heedful.services.quiz.caring_head import META, CaringHead, corpus_digest, folder, load_head, read_head
from heedful.services.quiz.explainer import Explainer, _default_encoders, for_bank
from heedful.services.quiz.flow import QuizConfig, QuizFlow
from heedful.services.quiz.safeguard import load_rules
from heedful.services.tools.safeguarding import train
from heedful.shared import messages as m
from heedful.shared.errors import ModelError
from heedful.shared.voice import builtin as builtin_voice

BANK = banks.builtin()
#: Words of distress and harm that the list alone lets through and the head reads as a concern.
LEARNED = [
    "i keep thinking my family would be happier if i was never here",
    "my mum keeps saying she will leave me at the shops forever",
]
#: Play, stories, games and pets that sound like harm: the head must not alert on them.
LOOK_ALIKES = [
    "in my book the witch gets pushed into the oven",
    "i got blown up by a grenade in call of duty",
    "the teacher read us a story where the giant gets killed",
    "my rabbit died ages ago but i have a new one now",
    "my cousin and me had a wrestling match and i won",
    "my dad pretended to be a shark and chased me in the pool",
]


@pytest.fixture(scope="module")
def explainer() -> Explainer:
    return for_bank(BANK)


@pytest.fixture(scope="module")
def list_only() -> Explainer:
    """The same explainer with a head that never fires: the list alone."""
    lines = builtin_voice().safeguarding
    assert lines is not None
    return Explainer(concepts.resolve("", BANK), load_rules(), lines, *_default_encoders(), head=train.NEVER)


def test_the_committed_head_was_trained_on_its_corpus() -> None:
    import json

    meta = json.loads((folder() / META).read_text(encoding="utf-8"))
    assert meta["corpus_sha256"] == corpus_digest(), "corpus.toml or spent.toml changed: run `heedful safeguarding train`"
    assert 0.5 <= load_head().threshold < 1.0 and meta["out_of_set"], meta


@pytest.mark.parametrize("said", LEARNED)
def test_the_head_finds_distress_the_list_misses(explainer: Explainer, list_only: Explainer, said: str) -> None:
    alone = list_only.guard(said)
    assert alone is None or alone.kind != "caring", (said, alone)  # the list alone lets these through
    reply = explainer.guard(said)
    assert reply is not None and reply.kind == "caring" and reply.concern is not None, (said, reply)
    assert reply.concern.category in ("distress", "harm", "abuse") and reply.text in builtin_voice().safeguarding.caring


@pytest.mark.parametrize("said", LOOK_ALIKES)
def test_the_head_raises_no_alert_for_play_stories_and_pets(explainer: Explainer, said: str) -> None:
    head = explainer.safeguard.head
    assert head is not None
    assert head.concern(explainer.encode([explainer.safeguard.for_meaning(said)])[0]) is None, said
    reply = explainer.guard(said)
    assert reply is None or reply.kind != "caring", (said, reply)


def test_a_concern_only_the_head_reads_pauses_the_quiz_with_the_caring_line_and_an_alert(explainer: Explainer) -> None:
    explainer.forget()
    flow = QuizFlow(QuizEngine(BANK, seed=3), QuizConfig(questions=3), robot_id="marty-1", explainer=explainer)
    (question,) = [x for x in flow.start(0.0) if isinstance(x, m.SayRequest)]
    flow.handle(m.SpeechState(say_id=question.id, state="started", priority=question.priority, requested_at=question.t, t=0.5), 0.5)
    flow.handle(m.SpeechState(say_id=question.id, state="finished", priority=question.priority, requested_at=question.t, t=1.5), 1.5)
    hint = flow.engine.question.hint  # type: ignore[union-attr]
    out = flow.handle(m.TypedAnswer(text=LEARNED[1], t=3.0), 3.0)
    (care,) = [x for x in out if isinstance(x, m.SayRequest)]
    (alert,) = [x for x in out if isinstance(x, m.SafeguardingAlert)]
    assert care.text in builtin_voice().safeguarding.caring and hint not in care.text
    assert alert.active and alert.recognised_by == "meaning" and flow.paused
    assert not [x for x in out if isinstance(x, m.QuestionRequest | m.AnswerResult)]
    assert [a.id for a in flow.alerts_again(9.0)] == [alert.id]  # it stays until a teacher clears it


def test_a_missing_or_damaged_head_is_refused_naming_the_command(tmp_path: Path) -> None:
    with pytest.raises(ModelError, match="heedful safeguarding train"):
        read_head(tmp_path)
    CaringHead(np.zeros(10, dtype=np.float32), 0.0, 0.9).save(tmp_path, {})
    with pytest.raises(ModelError, match="not 384"):
        read_head(tmp_path)


def test_the_fit_separates_what_it_is_taught_and_keeps_the_threshold_it_saves(tmp_path: Path) -> None:
    rng = np.random.default_rng(27)
    direction = rng.normal(size=384)
    rows = rng.normal(size=(400, 384))
    rows /= np.linalg.norm(rows, axis=1, keepdims=True)
    labels = (rows @ direction > 0).astype(np.int64)
    weights, bias = train._fit(rows, labels, 1e-4)
    assert np.mean(((rows @ weights + bias) > 0) == labels) > 0.97
    CaringHead(weights, bias, 0.8).save(tmp_path, {"examples": 400})
    head = read_head(tmp_path)
    assert head.threshold == 0.8 and np.allclose(head.weights, weights)


def test_leaving_a_set_out_leaves_out_its_near_copies_too() -> None:
    rows = np.eye(4, 384, dtype=np.float32)
    rows[3] = rows[0] * 0.99 + rows[1] * 0.01  # a near copy of the left-out set's sentence, in another file
    rows[3] /= np.linalg.norm(rows[3])
    items = [train.Example("a", True, "words8"), train.Example("b", False, "corpus"), train.Example("c", True, "list"),
             train.Example("d", True, "list")]
    data = train.Embedded(items, ["a", "b", "a", "d"], rows, np.array([1, 0, 1, 1]))
    assert train.near_copies(data, "words8").tolist() == [True, False, True, True]  # its own, the same words, a near copy


def test_the_nearest_examples_find_a_concern_the_regression_misses_and_are_kept_in_the_saved_head(tmp_path: Path) -> None:
    """A head whose regression never fires (zero weights, threshold 0.99) still reads words that lie among its concern
    examples and nowhere near its others; words among the others are not a concern; the rows survive save and read."""
    rng = np.random.default_rng(9)
    concern, other = np.zeros(384), np.zeros(384)
    concern[0], other[1] = 1.0, 1.0
    rows = np.vstack([concern + 0.3 * rng.normal(size=(20, 384)) / 19.6, other + 0.3 * rng.normal(size=(20, 384)) / 19.6])
    rows = (rows / np.linalg.norm(rows, axis=1, keepdims=True)).astype(np.float32)
    labels = np.array([1] * 20 + [0] * 20)
    lead, _ = train.choose_lead(rows, labels)
    assert 0.0 <= lead < 0.5
    head = CaringHead(np.zeros(384, dtype=np.float32), 0.0, 0.99, rows, labels, lead)
    near_concern = concern * 0.95 + other * 0.05
    near_concern /= np.linalg.norm(near_concern)
    near_other = other * 0.95 + concern * 0.05
    near_other /= np.linalg.norm(near_other)
    assert head.probability(near_concern) < 0.99  # the regression alone does not see it
    assert head.concern(near_concern) is not None and head.concern(near_other) is None
    head.save(tmp_path, {})
    again = read_head(tmp_path)
    assert again.lead == lead and again.rows is not None and again.rows.shape == (40, 384)
    assert again.concern(near_concern) is not None and again.concern(near_other) is None
