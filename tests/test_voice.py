"""The robot's voice (issue 15): the teacher's voice file, fallbacks, the
relevance gate, the prompt strategies, and the sentence-by-sentence choice of
what is said. No model here; the real model runs in test_gateway and
test_voice_live."""

from __future__ import annotations

import random
from pathlib import Path

import msgspec
import pytest

from heedful.services.gateway import gate, prompt
from heedful.services.gateway.backend import Backend
from heedful.services.gateway.config import GatewayConfig
from heedful.services.gateway.responder import Responder, sentences
from heedful.shared import messages as m
from heedful.shared.errors import ConfigError
from heedful.shared.fallbacks import PHRASES, Fallbacks
from heedful.shared.validation import validate
from heedful.shared.voice import MIN_FALLBACKS, builtin, load

from .samples import context, trigger

VOICE_FILE = Path(__file__).parents[1] / "quiz" / "voice" / "default.toml"


# the voice file -------------------------------------------------------------

def test_the_shipped_voice_has_ten_fallbacks_per_type_that_pass_the_validator_and_the_checker() -> None:
    voice = builtin()
    for kind in m.TRIGGER_TYPES:
        table = voice.of(kind)
        assert len(table.fallbacks) >= MIN_FALLBACKS and len(set(table.fallbacks)) == len(table.fallbacks)
        assert len(table.examples) >= 6 and table.situation
        for text in table.fallbacks + [e.reply for e in table.examples]:
            assert validate(text).ok, (kind, text)
            assert gate.check(kind, text).ok, (kind, text, gate.check(kind, text))


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda t: t.replace('"Hand up, great! What is your question?",', '"Hand up!",'), "$.hand_raised.fallbacks[7]"),
        (
            lambda t: t.replace('"Hand up, great! What is your question?",', '"What is 7 times 8? Hands up!!",'),
            "$.hand_raised.fallbacks[7]",
        ),
        (lambda t: t.replace("[no_movement]", "[no_movment]"), "$"),
        (lambda t: t.replace('situation = "The child has just raised', 'situaton = "The child has just raised'), "$.hand_raised"),
        # an example's cue must be one the table has a line for (tired is no_movement's), and a known cue
        (lambda t: t.replace('["wrong_streak", "frowning"], reply = "This one', '["wrong_streak", "tired"], reply = "This one'),
         "$.struggling.examples[0].cues"),
        (lambda t: t.replace('["wrong_streak", "frowning"], reply = "This one', '["wrong_streak", "sad"], reply = "This one'),
         "$.struggling.examples[0].cues[1]"),
    ],
)
def test_a_bad_voice_file_names_the_field(tmp_path: Path, edit, field: str) -> None:
    path = tmp_path / "voice.toml"
    path.write_text(edit(VOICE_FILE.read_text()))
    with pytest.raises(ConfigError) as caught:
        load(path)
    assert f"{path}: {field}" in str(caught.value), str(caught.value)


# fallbacks ------------------------------------------------------------------

def test_no_fallback_repeats_until_every_one_was_said() -> None:
    fallbacks = Fallbacks(seed=3)
    phrases = PHRASES["face_absent"]
    first = [fallbacks.next("marty-1", "face_absent") for _ in phrases]
    second = [fallbacks.next("marty-1", "face_absent") for _ in phrases]
    assert sorted(first) == sorted(phrases) and sorted(second) == sorted(phrases)
    assert first[-1] != second[0], "a new round began with the phrase that ended the last"
    other = Fallbacks(seed=3)
    assert [other.next("marty-2", "face_absent") for _ in phrases] == first, "each robot has its own bag"


# the gate: the reply checker at the gateway ----------------------------------

@pytest.mark.parametrize(
    ("kind", "text"),
    [
        # The two model replies of the demo that opened issue 15: a sum worked out, an invented name.
        ("hand_raised", "Amara, Hi there. I just found your robot tutor! "
                        "I'm glad you're having a fun math quiz on the topic of 10 times 7!"),
        ("head_turned", 'Sitting in the robot\'s corner of a classroom. You\'re taking a math quiz and asking me, "What is 9 plus 4?"'),
        ("hand_raised", "Amara, I see your hand is up. What is your question?"),
        ("hand_raised", "I see your hand is up, Oliver. What is your question?"),
        ("no_answer", "Let me help. Seven and five is twelve, the answer is twelve."),
        ("face_absent", "The robot says that it cannot see you. Come back!"),
        ("head_turned", "Great job! You are a star. Keep going. You are so clever. Well done!"),
        ("face_absent", "You are doing a great job with the quiz today, keep going!"),
        ("head_turned", "I'm sorry, but I think that question is not right for you. Can we look at the problem again together?"),
        ("no_movement", "You are very still. Let's do a multiplication!"),
        # The kinds the classifier alone misses, kept as rules: the robot as the child, the answer
        # offered, an answer judged before it was given, the child's turn taken.
        ("hand_raised", "My hand is up. Go ahead, I am all ears."),
        ("no_movement", "I'm so tired. Are you ok? Give me a big wave!"),
        ("no_answer", "No hurry. Tell me when you have a guess, and I will tell you the answer."),
        ("no_answer", "Take your time. Is this right?"),
        ("hand_raised", "Oh, a hand is up! Let's ask you something."),
    ],
)
def test_the_gate_refuses_replies_that_miss_the_moment(kind: str, text: str) -> None:
    quiz = context(question="What is 7 plus 5?", accepted_answers=["12"])
    checked = gate.check(kind, text, quiz=quiz)
    assert not checked.ok, (kind, text)
    assert checked.detail, "a refusal says why"


@pytest.mark.parametrize(
    ("kind", "text"),
    [
        ("face_absent", "I can't see you any more. Please come back!"),
        ("head_turned", "Hey, look over here! Let's finish this one together."),
        ("no_movement", "Are you okay? Give me a wave!"),
        ("no_answer", "Take your time. Tell me when you have a guess."),
        ("no_answer", "No hurry. Have a go and tell me your best guess."),
        ("no_movement", "You have been very still. Let's do a little stretch together!"),
        # Good replies the old cue lists refused: no cue word in the first sentence, "times", "Sure,".
        ("hand_raised", "Sure, I am listening. What would you like to know?"),
        ("no_answer", "Sometimes times tables take a while. Have a think, no rush."),
    ],
)
def test_the_gate_lets_fitting_replies_through_with_scores(kind: str, text: str) -> None:
    checked = gate.check(kind, text, quiz=context(question="What is 7 plus 5?", accepted_answers=["12"]))
    assert checked.ok, (kind, text, checked)
    assert checked.text == text and checked.scores["fits"] > checked.scores["other"]
    assert -1.0 <= gate.rank(checked) <= 1.0


def test_a_voice_line_for_another_moment_is_refused_with_its_place_and_reason(tmp_path: Path) -> None:
    path = tmp_path / "voice.toml"
    elsewhere = '"Where did you go? I cannot see you any more.",'
    path.write_text(VOICE_FILE.read_text().replace('"Hand up, great! What is your question?",', elsewhere))
    with pytest.raises(ConfigError) as caught:
        load(path)
    message = str(caught.value)
    assert f"{path}: $.hand_raised.fallbacks[7]" in message and "face absent" in message, message


def test_examples_and_fallbacks_are_disjoint(tmp_path: Path) -> None:
    voice = builtin()
    for kind in m.TRIGGER_TYPES:
        examples = {e.reply for e in voice.of(kind).examples}
        assert not examples & set(voice.of(kind).fallbacks), kind
    example = voice.hand_raised.examples[0].reply
    path = tmp_path / "voice.toml"
    path.write_text(VOICE_FILE.read_text().replace('"Hand up, great! What is your question?",', f'"{example}",'))
    with pytest.raises(ConfigError, match=r"hand_raised\.fallbacks\[7\].*near-copy"):
        load(path)


# prompt strategies ----------------------------------------------------------

def test_fewshot_completion_prompt_shows_examples_of_the_type_and_never_the_question() -> None:
    trig = trigger("no_answer", quiz=context(accepted_answers=["12"]))
    grounded = prompt.make("fewshot_completion", trig, "grounded", [], GatewayConfig(), builtin(), random.Random(1))
    ungrounded = prompt.make("fewshot_completion", trig, "ungrounded", [], GatewayConfig(), builtin(), random.Random(1))
    assert not grounded.messages and grounded.text.endswith("Topic: addition.\nRobot says:")
    assert grounded.text.count("Robot says:") == 7 and grounded.text.count(builtin().no_answer.situation) == 7
    assert "Sensors:" not in grounded.text
    assert "Situation:" not in ungrounded.text and ungrounded.text.count("Sensors:") == len(m.TRIGGER_TYPES) + 1
    for made in (grounded, ungrounded):
        assert "7 + 5" not in made.text and "12" not in made.text


def test_fewshot_examples_show_the_lines_of_their_cues_as_the_trigger_does() -> None:
    """An example's situation carries its cues' lines, so the examples look like the moment answered (issue 31)."""
    voice = builtin()
    hard = msgspec.structs.replace(trigger("struggling", quiz=context()), cues=["wrong_streak", "frowning"])
    made = prompt.make("fewshot_completion", hard, "grounded", [], GatewayConfig(), voice, random.Random(1))
    lines = made.text.splitlines()
    shown = [e for e in voice.struggling.examples if f"Robot says: {e.reply}" in lines]
    assert len(shown) == 6 and any(e.cues for e in shown)
    for example in shown:
        before = lines[lines.index(f"Robot says: {example.reply}") - 1]
        assert before == f"Situation: {voice.struggling.situation}{voice.struggling.cue_lines(example.cues)} Topic: {example.topic}."
    assert lines[-2].startswith(f"Situation: {voice.struggling.situation} {voice.struggling.cues['wrong_streak']} "
                                f"{voice.struggling.cues['frowning']} Topic:")


def test_fewshot_chat_prompt_gives_three_example_turns() -> None:
    made = prompt.make("fewshot_chat", trigger("hand_raised"), "grounded", [], GatewayConfig(), builtin(), random.Random(1))
    assert [msg.role for msg in made.messages] == ["system"] + ["user", "assistant"] * 3 + ["user"]
    assert all(msg.content in [e.reply for e in builtin().hand_raised.examples] for msg in made.messages if msg.role == "assistant")


def test_the_strategy_follows_the_backend_unless_configured() -> None:
    assert GatewayConfig().strategy_for(embedded=True) == "fewshot_completion"
    assert GatewayConfig(embedded_model="SmolLM2-135M").strategy_for(embedded=True) == "fewshot_chat"
    assert GatewayConfig(endpoint="http://gpu:8000/v1").strategy_for(embedded=False) == "chat"
    assert GatewayConfig(strategy="fewshot_completion").strategy_for(embedded=False) == "fewshot_completion"


# what is said, sentence by sentence -----------------------------------------

def test_a_reply_said_this_session_is_not_said_again_whole_or_in_part() -> None:
    responder = Responder(GatewayConfig(), Backend("http://127.0.0.1:9/v1"))
    stuck = trigger("struggling", quiz=context())
    responder.remember("marty-1", "Let's look at it bit by bit. Would you like some help?", stuck.quiz)
    for again in ("Let's look at it bit by bit. Would you like some help?", "Let's look at it bit by bit.", "would you like some help"):
        assert responder.check(stuck, again, [], "marty-1").verdict == "repeated", again
    assert responder.check(stuck, "Let's look at it bit by bit. Shall I give you a hint?", [], "marty-1").ok
    assert responder.check(stuck, "Let's look at it bit by bit.", [], "marty-2").ok, "another robot's child never heard it"
    # A best-of-sentences choice drops to the first sentence only when that was not said before.
    assert responder.best(stuck, "Let's look at it bit by bit. Would you like some help?", [], complete=True,
                          robot_id="marty-1").verdict == "repeated"


def test_a_candidate_that_is_a_near_copy_of_any_example_is_marked_by_the_reports_own_rule() -> None:
    """Issue 26: one definition of a near-copy (``shared.voice``): the share of the reply's words that are one
    example's, over every trigger type's examples; the gateway marks a candidate by it, the report counts by it."""
    from heedful.services.tools.report.story import near_copy as counted
    from heedful.shared.voice import near_copy, overlap

    assert overlap("Oh, a hand! Go ahead, I am listening.", "Oh, a hand is up! Go ahead, I am listening.") == 1.0
    assert overlap("Oh, a hand is up! Go ahead, I am listening.", "Oh, a hand! Go ahead, I am listening.") == 8 / 10
    responder = Responder(GatewayConfig(), Backend("http://127.0.0.1:9/v1"))
    hand = trigger("hand_raised", quiz=context())
    copied = builtin().of("hand_raised").examples[0].reply
    other_moment = builtin().of("no_answer").examples[0].reply  # a copy of another type's example is a copy too
    fresh = "Your hand is up high! What is on your mind?"
    for text, copy in ((copied, True), (copied.rstrip(".!?") + ", friend!", True), (fresh, False)):
        judged = responder.check(hand, text, [])
        assert judged.ok and judged.copy is copy, (text, judged)
        assert counted(text, builtin()) is copy and near_copy(text, builtin().example_replies()) is copy
    assert near_copy(other_moment, builtin().example_replies()) and not near_copy("", builtin().example_replies())


def test_a_refused_second_sentence_is_dropped_and_the_first_said_alone() -> None:
    responder = Responder(GatewayConfig(), Backend("http://127.0.0.1:9/v1"))
    trig = trigger("head_turned")
    both = "Hey, look over here at me please! Seven plus five is twelve, Amara."
    assert sentences(both) == ["Hey, look over here at me please!", "Seven plus five is twelve, Amara."]
    assert responder.best(trig, both, [], complete=True).text == "Hey, look over here at me please!"
    fine = "Hey, look over here at me please! We are nearly done."
    assert responder.best(trig, fine, [], complete=True).text == fine
    cut = "Hey, look over here at me please! We are nearly"
    assert responder.best(trig, cut, [], complete=False).text == "Hey, look over here at me please!"
    assert responder.best(trig, "Look", [], complete=False).verdict == "truncated"


def test_the_report_counts_each_fallback_by_phrase_and_reason() -> None:
    from heedful.services.tools.report.figures import facts

    def record(at: float, **msg: object) -> dict:
        return {"at": at, "msg": msg}

    base = dict(attempts=[], backend_id="b", model="m", total_sec=3.0, trigger_type="face_absent")
    records = [
        record(
            1.0, message="llm.response", trigger_id="t-1", fallback_used=True, fallback_reason="deadline", text="Where are you?", **base
        ),
        record(
            2.0, message="llm.response", trigger_id="t-2", fallback_used=False, text="I can't see you, come back!", partial=True, **base
        ),
        record(
            2.5, message="llm.response", trigger_id="t-2", fallback_used=False, text="I can't see you, come back!", prepared=True, **base
        ),
        record(
            3.0, message="speech.say", id="say-1", priority="engagement", about="t-1", text="Where are you?", fallback="gateway: deadline"
        ),
        record(
            9.0,
            message="speech.say",
            id="say-2",
            priority="engagement",
            about="t-3",
            text="Hello? Are you there?",
            fallback="response_timeout",
        ),
    ]
    f = facts(records)
    assert f.fallback_reasons == {"gateway: deadline": 1, "robot: response_timeout": 1}
    assert f.fallback_phrases == {"Where are you?": 1, "Hello? Are you there?": 1}
    assert f.prepared == 1 and len(f.llm_sec) == 2, "a partial response is not a response"


def test_a_prepared_reply_fits_only_a_fired_trigger_with_the_same_prompt() -> None:
    from heedful.services.gateway.prepared import Prepared, _mentions, made_for

    from .samples import T0, observation

    prepared = Prepared(Responder(GatewayConfig(), Backend("http://127.0.0.1:9/v1")))
    away = observation(face_detected=False, gaze_on_robot=0.0)
    pending = m.PendingTrigger(id="t-p", robot_id="marty-1", type="face_absent", observation=away, quiz=context(), fires_at=T0 + 2, t=T0)
    # The next question of the same topic: the grounded few-shot prompt shows only the topic.
    next_question = trigger("face_absent", observation=away, quiz=context(question_id="q-2", question="What is 9 + 4?"))
    other_topic = trigger("face_absent", observation=away, quiz=context(topic="fractions"))
    assert prepared.fits(next_question, made_for(pending, "marty-1"), "marty-1") == "same"
    # The quiz moved on to another topic: usable only if the reply does not speak of the old one.
    assert prepared.fits(other_topic, made_for(pending, "marty-1"), "marty-1") == "quiz"
    assert context().topic == "addition"
    assert _mentions("Come back so we can finish the addition!", context())
    assert _mentions("Come back, we can do more fractions!", context(topic="fraction"))
    assert not _mentions("I can't see you right now. Please come back!", context())
    assert prepared.fits(trigger("no_movement", observation=away), made_for(pending, "marty-1"), "marty-1") == "no"
    # The child came back meanwhile: the prompt shows another situation.
    back = trigger("face_absent", observation=observation(), quiz=context())
    assert prepared.fits(back, made_for(pending, "marty-1"), "marty-1") in ("same", "no")


def test_a_prepared_reply_fits_a_child_who_also_yawned_but_not_another_struggle() -> None:
    """``tired`` seen as the trigger fires only colours the moment; a struggling child's own cues are the moment."""
    from heedful.services.gateway.prepared import Prepared, made_for

    from .samples import T0, observation

    prepared = Prepared(Responder(GatewayConfig(), Backend("http://127.0.0.1:9/v1")))
    still = observation(no_movement_sec=9.0)
    pending = m.PendingTrigger(id="t-p", robot_id="marty-1", type="no_movement", observation=still, quiz=context(), fires_at=T0 + 2, t=T0)
    yawned = msgspec.structs.replace(trigger("no_movement", observation=still, quiz=context()), cues=["tired"])
    assert prepared.fits(yawned, made_for(pending, "marty-1"), "marty-1") == "same"
    hard = m.PendingTrigger(id="t-s", robot_id="marty-1", type="struggling", observation=still, quiz=context(), fires_at=T0 + 2, t=T0,
                            cues=["wrong_streak", "quiet"])
    frowned = msgspec.structs.replace(trigger("struggling", observation=still, quiz=context()), cues=["wrong_streak", "frowning"])
    assert prepared.fits(frowned, made_for(hard, "marty-1"), "marty-1") == "no"
    both = msgspec.structs.replace(frowned, cues=["wrong_streak", "quiet", "tired"])
    assert prepared.fits(both, made_for(hard, "marty-1"), "marty-1") == "same"
