"""Evaluation: the deterministic judge against hand labels, and the harness on the real model."""

from __future__ import annotations

import asyncio

import pytest

from heedful.services.gateway.config import GatewayConfig
from heedful.services.tools.eval import relevance, snapshots
from heedful.services.tools.eval.judge import read_verdict, relevant

# Hand-labelled responses, as a small model and a larger one write them, for
# every trigger: (trigger, response, relevant?). Labelled by the rubric in
# judge.RUBRIC, independently of the judge's cue lists.
LABELLED: list[tuple[str, str, bool]] = [
    ("hand_raised", "I see your hand is up! What would you like to ask me?", True),
    ("hand_raised", "Oh, you have a question? Go ahead, I'm listening.", True),
    ("hand_raised", "Yes? Tell me what you are thinking about.", True),
    ("hand_raised", "You raised your hand, nice! What do you want to say?", True),
    ("hand_raised", "Do you want to ask something? I am here to help you.", True),
    ("hand_raised", "Great, it looks like you have something to share with me.", False),
    ("hand_raised", "Let's keep going with the math quiz, you are doing great.", False),
    ("hand_raised", "What is 7 plus 5? Take your time and think about it.", False),
    ("hand_raised", "Please look back at me so we can carry on.", False),
    ("hand_raised", "The user is having a hard time answering the question.", False),
    ("hand_raised", "You've just answered the question about what is 10 times 7.", False),
    ("hand_raised", "Sure, I'm ready to help. I'll make sure everything is correct now.", False),
    ("face_absent", "I can't see you right now. Can you come back so we can keep going?", True),
    ("face_absent", "Where did you go? Come back where I can see you.", True),
    ("face_absent", "Hello? Are you still there? I cannot see your face.", True),
    ("face_absent", "Hey, are you hiding from me? Let's keep playing!", True),
    ("face_absent", "I don't see you anymore, please come back to the quiz.", True),
    ("face_absent", "Eyes on me for a moment please, we are doing great.", False),
    ("face_absent", "Keep focusing on the question, you can do it!", False),
    ("face_absent", "You have been very still, are you okay?", False),
    ("face_absent", "It's so great to help with your math quiz today.", False),
    ("face_absent", "Let's try the next question about fractions together.", False),
    ("face_absent", "This is a perfect example of how to add two numbers.", False),
    ("face_absent", "Wonderful work, keep it up and you'll be a maths star.", False),
    ("no_answer", "Take your time. Would you like me to say the question again?", True),
    ("no_answer", "No rush! Have a go and tell me your best guess.", True),
    ("no_answer", "Are you still thinking? It's okay to guess.", True),
    ("no_answer", "Would a hint help? Try counting on from seven.", True),
    ("no_answer", "What do you think the answer might be?", True),
    ("no_answer", "Let me repeat it: what is 8 times 12?", True),
    ("no_answer", "I see your hand is up! What would you like to ask me?", False),
    ("no_answer", "Please look back at me so we can carry on.", False),
    ("no_answer", "Hello? I can't see your face. Are you still there?", False),
    ("no_answer", "Brilliant, you got it right, well done!", False),
    ("no_answer", "Bella, thank you so much, it is a pleasure to see your work.", False),
    ("no_answer", "Math is fun and numbers are everywhere in the world.", False),
    ("head_turned", "Hey, over here! Let's look at this question together.", True),
    ("head_turned", "I think something caught your eye. Can you look back at me?", True),
    ("head_turned", "Eyes on me for a moment, please. We are doing great!", True),
    ("head_turned", "Can you turn back around so we can finish the quiz?", True),
    ("head_turned", "Let's focus on the question again, you are nearly there.", True),
    ("head_turned", "What are you looking at over there? Come back to our quiz.", True),
    ("head_turned", "I can't see you right now. Can you come back?", False),
    ("head_turned", "You have been very still. Are you okay?", False),
    ("head_turned", "What is 23 times 4? Have a think.", False),
    ("head_turned", "I'm glad you're having fun with this math quiz today.", False),
    ("head_turned", "Sure, I'm ready to help you with anything you need.", False),
    ("head_turned", "The next question is about division, are you ready?", False),
    ("no_movement", "You have been very still. Are you okay? Let's keep going together.", True),
    ("no_movement", "How about a little stretch? Then let's try the next one.", True),
    ("no_movement", "Are you still with me? Give me a wave if you are!", True),
    ("no_movement", "Are you feeling sleepy? Let's wiggle our arms a bit!", True),
    ("no_movement", "Are you all right over there? Let's get moving again.", True),
    ("no_movement", "You look frozen like a statue! Can you move your head?", True),
    ("no_movement", "Please look back at me so we can carry on.", False),
    ("no_movement", "Hello? I can't see your face. Are you there?", False),
    ("no_movement", "Great job! The answer was twelve.", False),
    ("no_movement", "I see your hand is up, what do you want to ask?", False),
    ("no_movement", "Let's try some harder questions now, you are on a roll.", False),
    ("no_movement", "Mandy says smile and don't laugh during the test.", False),
]


def test_the_labelled_set_covers_every_trigger_both_ways() -> None:
    assert len(LABELLED) >= 60
    for kind in ("hand_raised", "face_absent", "no_answer", "head_turned", "no_movement"):
        labels = [label for k, _, label in LABELLED if k == kind]
        assert True in labels and False in labels


def test_deterministic_judge_agrees_with_hand_labels_on_at_least_90_percent() -> None:
    disagreements = [(k, text, label) for k, text, label in LABELLED if relevant(k, text) != label]
    agreement = 1 - len(disagreements) / len(LABELLED)
    assert agreement >= 0.90, f"agreement {agreement:.1%}; disagreements: {disagreements}"


def test_llm_judge_answers_are_read_as_yes_no_or_unknown() -> None:
    assert read_verdict("Yes.") is True and read_verdict(" no, it does not") is False and read_verdict("maybe") is None


@pytest.mark.slow
def test_harness_runs_on_the_real_local_model(llm_server: str) -> None:
    triggers = snapshots.scenario_set(per_type=1, seed=3)
    result = asyncio.run(relevance.evaluate(triggers, {"gemma": llm_server}, config=GatewayConfig(deadline_sec=10),
                                            strategies=("fewshot_completion", "chat")))
    for system, strategy in (("gemma/fewshot_completion", "fewshot_completion"), ("gemma/chat", "chat")):
        rows = [r for r in result.rows if r.system == system]
        assert len(rows) == 10 and {r.mode for r in rows} == {"grounded", "ungrounded"}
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
