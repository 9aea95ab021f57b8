"""Engagement's part of the robot's voice (issue 15), on a scripted clock:
timed triggers announced ahead and cancelled, and a reply said in two parts."""

from __future__ import annotations

import msgspec

from heedful.services.engagement.config import EngagementConfig
from heedful.services.engagement.manager import EngagementManager
from heedful.shared import messages as m

from .samples import observation
from .test_engagement import feed

#: The lead these tests count in (the default's is longer than face_absent_sec, so a face gone is announced at once).
CFG = EngagementConfig(pending_lead_sec=2.5)
AWAY = dict(face_detected=False, gaze_on_robot=0.0, body_detected=False)


def pendings(out: list) -> list[tuple[str, str, float]]:
    return [(msg.type, msg.state, msg.t) for msg in out if isinstance(msg, m.PendingTrigger)]


def response(trigger: m.Trigger, text: str, t: float, *, partial: bool = False) -> m.LLMResponse:
    return m.LLMResponse(
        id="r",
        trigger_id=trigger.id,
        robot_id="marty-1",
        trigger_type=trigger.type,
        mode="grounded",
        text=text,
        fallback_used=False,
        backend_id="b",
        model="m",
        received_at=t,
        total_sec=0.3,
        backend_sec=0.2,
        t=t,
        partial=partial,
    )


def test_face_absent_is_announced_ahead_and_the_fired_trigger_names_the_announcement() -> None:
    manager = EngagementManager(CFG, "marty-1")
    feed(manager, 0, 2)
    out = feed(manager, 2, 6, **AWAY)
    assert pendings(out) == [("face_absent", "pending", 2.5)], "announced 2.5 s before it fires"
    announced = next(msg for msg in out if isinstance(msg, m.PendingTrigger))
    fired = next(msg for msg in out if isinstance(msg, m.Trigger))
    assert fired.type == "face_absent" and fired.pending_id == announced.id and announced.fires_at == fired.t == 5.0


def test_with_the_default_lead_a_face_gone_is_announced_as_it_goes() -> None:
    """The default lead is longer than face_absent_sec: the reply is made from the moment the face goes."""
    manager = EngagementManager(EngagementConfig(), "marty-1")
    assert manager.config.pending_lead_sec > manager.config.face_absent_sec
    feed(manager, 0, 2)
    out = feed(manager, 2, 6, **AWAY)
    assert pendings(out) == [("face_absent", "pending", 2.0)]
    fired = next(msg for msg in out if isinstance(msg, m.Trigger))
    assert fired.t == 5.0 and fired.pending_id == next(msg for msg in out if isinstance(msg, m.PendingTrigger)).id


def test_an_announcement_is_cancelled_when_the_face_comes_back_and_nothing_fires() -> None:
    manager = EngagementManager(CFG, "marty-1")
    feed(manager, 0, 2)
    out = feed(manager, 2, 4, **AWAY) + feed(manager, 4, 12)
    assert pendings(out) == [("face_absent", "pending", 2.5), ("face_absent", "cancelled", 4.0)]
    assert not [msg for msg in out if isinstance(msg, (m.Trigger, m.SayRequest))]


def test_no_movement_is_announced_from_the_stillness_it_sees() -> None:
    manager = EngagementManager(CFG, "marty-1")
    out = []
    for step in range(0, 24):
        t = step * 0.5
        out += manager.handle(observation(no_movement_sec=t), t)
    assert ("no_movement", "pending", 7.5) in pendings(out)
    fired = [msg for msg in out if isinstance(msg, m.Trigger)]
    assert fired and fired[0].type == "no_movement" and fired[0].pending_id


def test_a_streamed_reply_is_said_in_two_parts_the_second_continuing_the_first() -> None:
    manager = EngagementManager(CFG, "marty-1")
    out = feed(manager, 0, 2, gaze_on_robot=0.1)
    fired = next(msg for msg in out if isinstance(msg, m.Trigger))
    first = manager.handle(response(fired, "Hey, look over here at me please!", 1.0, partial=True), 1.0)
    assert [s.text for s in first if isinstance(s, m.SayRequest)] == ["Hey, look over here at me please!"]
    rest = manager.handle(response(fired, "Hey, look over here at me please! We are nearly done.", 1.3), 1.3)
    says = [s for s in rest if isinstance(s, m.SayRequest)]
    assert [(s.text, s.continues) for s in says] == [("We are nearly done.", first[0].id)]


def test_a_streamed_reply_whose_whole_fails_keeps_only_its_first_sentence() -> None:
    manager = EngagementManager(CFG, "marty-1")
    out = feed(manager, 0, 2, gaze_on_robot=0.1)
    fired = next(msg for msg in out if isinstance(msg, m.Trigger))
    manager.handle(response(fired, "Hey, look over here at me please!", 1.0, partial=True), 1.0)
    rest = manager.handle(response(fired, "Hey, look over here at me please! Your gaze_on_robot is low.", 1.3), 1.3)
    assert not [s for s in rest if isinstance(s, m.SayRequest)]
    assert not [s for s in manager.tick(9.0) if isinstance(s, m.SayRequest)], "no fallback after a first sentence was said"


def test_a_fallback_said_by_engagement_says_why() -> None:
    manager = EngagementManager(CFG, "marty-1")
    out = feed(manager, 0, 2, gaze_on_robot=0.1)
    assert any(isinstance(msg, m.Trigger) for msg in out)
    says = [s for s in manager.tick(7.0) if isinstance(s, m.SayRequest)]
    assert len(says) == 1 and says[0].fallback == "response_timeout"


def prepared(pending: m.PendingTrigger, text: str, t: float) -> m.PreparedReply:
    return m.PreparedReply(pending_id=pending.id, robot_id="marty-1", type=pending.type, text=text, made_sec=0.8, t=t)


def test_a_reply_made_ahead_has_its_sound_made_ahead_while_its_announcement_stands() -> None:
    manager = EngagementManager(CFG, "marty-1")
    feed(manager, 0, 2)
    out = feed(manager, 2, 3, **AWAY)
    announced = next(msg for msg in out if isinstance(msg, m.PendingTrigger))
    ahead = [msg for msg in manager.handle(prepared(announced, "I can't see you. Please come back!", 3.0), 3.0)
             if isinstance(msg, m.SpeechPrepare)]
    assert [(s.text, s.about) for s in ahead] == [("I can't see you. Please come back!", announced.id)]
    # Only synthesised: nothing is said before the trigger fires.
    assert not [msg for msg in out if isinstance(msg, m.SayRequest)]


def test_a_reply_made_ahead_is_not_voiced_when_stale_or_unfit() -> None:
    manager = EngagementManager(CFG, "marty-1")
    feed(manager, 0, 2)
    out = feed(manager, 2, 3, **AWAY)
    announced = next(msg for msg in out if isinstance(msg, m.PendingTrigger))
    unfit = manager.handle(prepared(announced, "Your gaze_on_robot is low. Come back!", 3.0), 3.0)
    other = manager.handle(
        msgspec.structs.replace(prepared(announced, "I can't see you. Please come back!", 3.0), pending_id="t-000000000000"), 3.0
    )
    feed(manager, 3, 4)  # the face is back: the announcement is cancelled
    late = manager.handle(prepared(announced, "I can't see you. Please come back!", 4.0), 4.0)
    assert not [msg for msg in unfit + other + late if isinstance(msg, m.SpeechPrepare)]


def test_a_silence_that_goes_on_is_announced_again_before_its_cooldown_ends() -> None:
    from .samples import context

    manager = EngagementManager(CFG, "marty-1")
    manager.handle(context(state="waiting", spoken_at=100.0), 100)
    out = []
    t = 100.0
    while t < 132:
        out += manager.handle(observation(), t)
        for msg in list(out):
            if isinstance(msg, m.Trigger) and not any(isinstance(s, m.SayRequest) and s.about == msg.id for s in out):
                out += manager.handle(response(msg, "Take your time. Would you like a little hint?", t), t)
                out += manager.handle(m.SpeechState(say_id=out[-1].id, state="finished", priority="engagement", requested_at=t, t=t), t)
        t += 0.5
    fired = [msg for msg in out if isinstance(msg, m.Trigger)]
    assert [(f.type, f.t) for f in fired] == [("no_answer", 115.0), ("no_answer", 130.0)], "again when the cooldown ends"
    announced = [p for p in out if isinstance(p, m.PendingTrigger) and not p.anticipated]  # the hand and head are anticipated
    assert [(p.state, p.t, p.fires_at) for p in announced] == [("pending", 112.5, 115.0), ("pending", 127.5, 130.0)]
    assert [f.pending_id for f in fired] == [p.id for p in announced]


def test_a_question_that_starts_just_after_a_hand_went_up_is_stopped() -> None:
    manager = EngagementManager(CFG, "marty-1")
    out = feed(manager, 0, 2, hand_raised=True)
    fired = next(msg for msg in out if isinstance(msg, m.Trigger))
    assert fired.type == "hand_raised"
    # The quiz had decided to ask before it heard of the hand: its question starts now.
    started = m.SpeechState(say_id="say-q", state="started", priority="question", requested_at=2.0, started_at=2.0, t=2.0)
    stops = [msg for msg in manager.handle(started, 2.0) if isinstance(msg, m.StopSpeech)]
    assert [(s.say_id, s.reason) for s in stops] == [("say-q", "hand_raised")]
    # Once the hand raise is answered, the quiz's speech is left alone.
    manager.handle(response(fired, "I see your hand is up! What would you like to ask me?", 2.5), 2.5)
    later = m.SpeechState(say_id="say-q2", state="started", priority="question", requested_at=9.0, started_at=9.0, t=9.0)
    assert not [msg for msg in manager.handle(later, 9.0) if isinstance(msg, m.StopSpeech)]


def test_no_answer_counts_from_the_robot_s_own_reply_not_only_from_the_question() -> None:
    """A child just asked to look back gets the whole time to answer: no nudge the moment the robot stops."""
    from .samples import context

    manager = EngagementManager(CFG, "marty-1")
    manager.handle(context(state="waiting", spoken_at=100.0), 100)
    started = m.SpeechState(say_id="say-e", state="started", priority="engagement", requested_at=110.0, started_at=110.0, t=110.0)
    manager.handle(started, 110.0)
    manager.handle(m.SpeechState(say_id="say-e", state="finished", priority="engagement", requested_at=110.0, t=113.0), 113.0)
    out = []
    t = 113.0
    while t < 130.0:
        out += manager.handle(observation(), t)
        t = round(t + 0.5, 6)
    fired = [msg for msg in out if isinstance(msg, m.Trigger)]
    assert [(f.type, f.t) for f in fired] == [("no_answer", 128.0)], "15 s from the reply's end, not from the question"
    # The quiz's own speech (its feedback, the question read again) does not restart the count.
    manager = EngagementManager(CFG, "marty-1")
    manager.handle(context(state="waiting", spoken_at=100.0), 100)
    manager.handle(m.SpeechState(say_id="say-f", state="finished", priority="feedback", requested_at=110.0, t=113.0), 113.0)
    out = [msg for t in range(113, 120) for msg in manager.handle(observation(), float(t))]
    assert [(f.type, f.t) for f in out if isinstance(f, m.Trigger)] == [("no_answer", 115.0)]


def anticipated(out: list) -> list[tuple[str, str, float, str]]:
    return [(p.type, p.state, p.t, p.quiz.topic if p.quiz else "") for p in out if isinstance(p, m.PendingTrigger) and p.anticipated]


def test_a_hand_and_a_turned_head_are_announced_while_a_question_is_open_and_a_raised_hand_names_it() -> None:
    from .samples import context

    manager = EngagementManager(CFG, "marty-1")
    assert anticipated(feed(manager, 0, 1)) == [], "no question open: nothing to make ahead"
    out = manager.handle(context(spoken_at=1.0), 1.0) + feed(manager, 1, 3)
    assert anticipated(out) == [("hand_raised", "pending", 1.0, "addition"), ("head_turned", "pending", 1.0, "addition")]
    hand = next(p for p in out if isinstance(p, m.PendingTrigger) and p.type == "hand_raised")
    assert hand.observation.hand_raised is False and hand.fires_at == 1.0 + CFG.pending_lead_sec
    # The next question: the reply made ahead still stands (the gateway checks it against the fired snapshot).
    assert anticipated(manager.handle(context(topic="subtraction", question="What is 9 - 4?", spoken_at=3.0), 3.0)) == []
    fired = next(t for t in feed(manager, 3, 4, hand_raised=True) if isinstance(t, m.Trigger))
    assert fired.type == "hand_raised" and fired.pending_id == hand.id and fired.quiz.topic == "subtraction"
    # Not announced again while it cools down (15 s), then announced the lead before the cooldown ends.
    later = feed(manager, 4, 3.0 + 15.0)
    assert [(t, s) for t, s, _, _ in anticipated(later) if t == "hand_raised"] == [("hand_raised", "pending")]
    assert next(p for p in later if isinstance(p, m.PendingTrigger) and p.type == "hand_raised").t == 3.0 + 15.0 - CFG.pending_lead_sec
    # The camera goes quiet: a child not seen is not about to raise a hand; the announcements are cancelled.
    gone = manager.tick(3.0 + 15.0 + CFG.observation_stale_sec + 1)
    assert {(t, s) for t, s, _, _ in anticipated(gone)} == {("hand_raised", "cancelled"), ("head_turned", "cancelled")}
