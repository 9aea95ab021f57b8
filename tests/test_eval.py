"""Evaluation: relevance by hand labels, and the harness on the real model."""

from __future__ import annotations

import asyncio

import pytest

from heedful.services.gateway.config import ONE_DEADLINE, GatewayConfig
from heedful.services.tools.eval import relevance, snapshots
from heedful.services.tools.eval.judge import read_verdict
from heedful.services.tools.eval.labelled import HandLabels, confusion, labelled_outputs, render
from heedful.shared.checker.corpus import load_corpus


def test_hand_labels_cover_every_trigger_both_ways_and_answer_only_for_what_was_labelled(tmp_path) -> None:
    labels = HandLabels.shipped()
    outputs = labelled_outputs()
    assert len(outputs) >= 60
    for kind in ("hand_raised", "face_absent", "no_answer", "head_turned", "no_movement"):
        found = {item.label == "ok" for item in outputs if item.context == kind}
        assert found == {True, False}, kind
    assert labels.relevant("face_absent", "Where did you go? Come back where I can see you.") is True
    assert labels.relevant("no_answer", "  I see your hand is up! What would you like to ask me? ") is False
    assert labels.relevant("hand_raised", "A reply nobody has ever written down, friend.") is None
    written = labels.write_unlabelled(tmp_path / "unlabelled.txt")
    assert written == 1 and "A reply nobody has ever written down" in (tmp_path / "unlabelled.txt").read_text()


def test_the_heldout_table_counts_every_hand_label() -> None:
    table = confusion(load_corpus("heldout"))
    assert sum(table.total.values()) == len(load_corpus("heldout"))
    assert set(table.rates()) == {"never_said", "other_bad_said", "good_refused"}
    assert "good replies refused" in render(table, "held-out")


def test_llm_judge_answers_are_read_as_yes_no_or_unknown() -> None:
    assert read_verdict("Yes.") is True and read_verdict(" no, it does not") is False and read_verdict("maybe") is None


@pytest.mark.slow
def test_harness_runs_on_the_real_local_model(llm_server: str) -> None:
    triggers = snapshots.scenario_set(per_type=1, seed=3)
    result = asyncio.run(relevance.evaluate(triggers, {"gemma": llm_server}, config=GatewayConfig(deadline_sec=10, deadlines=ONE_DEADLINE),
                                            strategies=("fewshot_completion", "chat")))
    for system, strategy in (("gemma/fewshot_completion", "fewshot_completion"), ("gemma/chat", "chat")):
        rows = [r for r in result.rows if r.system == system]
        assert len(rows) == 2 * len(triggers) and {r.mode for r in rows} == {"grounded", "ungrounded"}
        for row in rows:
            assert row.said and row.prompt and row.strategy == strategy and row.first_verdict, row
            assert ("Situation:" in "".join(p.content for p in row.prompt)) == (row.mode == "grounded")
    table = relevance.render(result, "said")
    assert "Hand raised" in table and "Total" in table and "templated" in table and "gemma/chat" in table
    assert "gemma/fewshot_completion grounded" in relevance.summary(result)


def test_latency_table_from_a_session_log(tmp_path) -> None:
    import time

    from heedful.services.tools.eval import latency
    from heedful.shared.sessions import SessionStore

    from .test_sessions import make_session

    store = SessionStore(tmp_path / "sessions")
    make_session(store, "s-0005eeee", time.time(), tmp_path / "voice")
    table = latency.table(["s-0005eeee"], store)
    (platform,) = table
    assert table[platform]["Avg TTS Question (s)"] == (2.0, 1)
    assert table[platform]["Avg STT (s)"] == (None, 0)
    assert "Avg TTS Question (s)" in latency.render(table)
