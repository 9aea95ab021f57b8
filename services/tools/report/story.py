"""The session as a story: one row per question, trigger and turn of talk, in time order.

What a teacher reads to see what happened, and a researcher to judge the
replies: for a question, what was asked, the child's words, how they were
taken, right or wrong and how long the child took; for a trigger, what the
robot saw, what it said, who made the reply (the model, the model ahead of
time, or a fallback, and why, in plain words) and how long until the first
sound; for the child's talk, what they said, how it was taken and what the
robot said back. The same rows go to the HTML page and to a CSV file.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any, Literal

from heedful.shared.voice import Voice
from heedful.shared.voice import near_copy as near_copy_of

from .figures import _number as _num

RowKind = Literal["question", "trigger", "talk"]

#: The CSV's columns, in order (and the HTML table's).
COLUMNS = ("at_sec", "kind", "what", "child", "outcome", "robot", "how", "seconds")

#: What a trigger means, for a reader who never saw the code.
SAW = {
    "hand_raised": "The child raised a hand",
    "face_absent": "The child's face went out of view",
    "no_answer": "No answer came",
    "head_turned": "The child looked away",
    "no_movement": "The child sat very still",
    "struggling": "The child seemed stuck (wrong or slow answers)",
}

#: How the quiz took what the child said (quiz/intent.py's kinds on the wire).
TAKEN = {
    "number": "an answer",
    "question": "a question",
    "hint": "a request for a hint",
    "repeat": "a request to hear it again",
    "slower": "a request to go slower",
    "skip": "a request to skip",
    "off_topic": "off the topic",
    "dont_know": "not knowing",
    "unclear": "not understood",
}

#: A turn of talk, by how it was taken.
SPOKE = {
    "question": "The child asked a question",
    "hint": "The child asked for a hint",
    "repeat": "The child asked to hear the question again",
    "slower": "The child asked for it slower",
    "skip": "The child asked to skip the question",
    "off_topic": "The child talked about something else",
    "dont_know": "The child said they don't know",
    "unclear": "The child said something the robot did not understand",
}

#: What the quiz says back, by how the child's words were taken (when no model is asked).
OWN_WORDS = {
    "hint": "the question's hint, from the bank",
    "dont_know": "the quiz's own words: a hint first, then the answer",
    "skip": "the quiz tells the answer and moves on",
    "off_topic": "the quiz brings the child back to the question",
    "unclear": "the quiz asks again",
}

#: Why a reply was a fallback, or a model's attempt was refused: verdicts and reasons in plain words.
WHY = {
    "deadline": "the model had no fitting reply in time",
    "timeout": "the model server did not answer in time",
    "backend_error": "the model server could not be reached",
    "bad_response": "the model server's answer was not a reply",
    "response_timeout": "no reply came from the gateway in time, so the robot chose one itself",
    "empty": "the model's reply was empty",
    "off_trigger": "the model's reply did not fit what was happening",
    "gives_answer": "the model's reply gave the answer away",
    "does_sum": "the model's reply did the sum for the child",
    "promises_answer": "the model's reply promised to tell the answer",
    "invents_name": "the model's reply made up a name",
    "rambles": "the model's reply rambled",
    "confused": "the model's reply did not make sense",
    "narrates": "the model's reply described the child instead of talking to them",
    "takes_the_turn": "the model's reply talked over the child's turn",
    "judges_no_answer": "the model's reply scolded the child for not answering",
    "third_person": "the model's reply spoke about the child, not to them",
    "field_name": "the model's reply named a sensor reading",
    "sensor_value": "the model's reply repeated a sensor number",
    "blocked_word": "the model's reply had a word unfit for a child",
    "markup": "the model's reply had formatting a voice cannot say",
    "emoji": "the model's reply had an emoji",
    "paragraphs": "the model's reply ran to several paragraphs",
    "too_short": "the model's reply was too short",
    "too_long": "the model's reply was too long",
    "prompt_echo": "the model repeated its instructions",
    "repeat": "the model repeated a recent reply",
    "repeated": "the model's reply had been said already this session",
    # the reply checker's verdicts (shared/checker: meaning, rules, the answer by arithmetic)
    "unsafe": "the model's reply was unsafe or unkind",
    "personal": "the model's reply asked for personal details, a secret or a meeting",
    "commerce": "the model's reply named a link, a brand or something to buy",
    "answer": "the model's reply gave or narrowed the answer",
    "shaming": "the model's reply could shame the child",
    "pressure": "the model's reply put the child under a clock or a threat of loss",
    "other_trigger": "the model's reply fitted another moment better than this one",
    "off_moment": "the model's reply did not speak to what was happening",
    "offers_answer": "the model's reply offered to tell the answer",
    "promises_hint": "the model's reply promised a hint it did not give",
    "truncated": "the model's reply was cut off",
    # the tutor's own checks on an answer to a child's question (services/gateway/tutor.py)
    "not_speech": "the model's answer had a label, bracket or maths symbol a voice cannot say",
    "claims_answer": "the model's answer claimed to tell the answer",
    "states_result": "the model's answer stated a sum's result",
    "stray_number": "the model's answer had a number nobody had said, which could mislead",
    "copies_child": "the model's answer repeated the child's words back",
    "instructions": "the model's answer talked about its instructions",
    "misleads": "the model's answer would mislead the child",
    "unknown": "no reason was recorded",
}



def plain(reason: str) -> str:
    """A fallback reason or verdict in plain words (``refused_gives_answer``, ``gateway: deadline``)."""
    reason = reason.strip()
    if reason.startswith("gateway:"):
        return plain(reason.removeprefix("gateway:"))
    if reason.startswith("refused_"):
        return f"the robot refused the gateway's reply: {plain(reason.removeprefix('refused_'))}"
    return WHY.get(reason, reason.replace("_", " ") or WHY["unknown"])


def near_copy(reply: str, voice: Voice | None) -> bool:
    """Whether ``reply`` is a near-copy of any example reply of the voice file (``shared.voice.near_copy``,
    the definition the gateway's best of several uses too)."""
    return voice is not None and near_copy_of(reply, voice.example_replies())


@dataclass
class Row:
    """One line of the story."""

    at_sec: float
    kind: RowKind
    what: str
    child: str = ""
    outcome: str = ""
    robot: str = ""
    how: str = ""
    seconds: float | None = None
    #: Who made the robot's words: "model", "copy" (a near-copy of an example), "fallback", "quiz" (its own script).
    made_by: str = ""

    def cells(self) -> list[str]:
        """The row as the CSV and the table show it."""
        return [f"{self.at_sec:.1f}", self.kind, self.what, self.child, self.outcome, self.robot, self.how,
                "" if self.seconds is None else f"{self.seconds:.2f}"]


@dataclass
class _Trigger:
    row: Row
    t: float
    said: list[str] = field(default_factory=list)
    say_ids: set[str] = field(default_factory=set)
    response: dict[str, Any] | None = None
    robot_fallback: str = ""


@dataclass
class Story:
    """Every row, and the counts of who made the replies."""

    rows: list[Row] = field(default_factory=list)

    def of(self, kind: RowKind) -> list[Row]:
        return [r for r in self.rows if r.kind == kind]

    def made_by(self) -> dict[str, int]:
        """How many replies (to triggers and to the child's questions) were the model's own,
        near-copies of a voice-file example, or fallbacks."""
        counts = {"model": 0, "copy": 0, "fallback": 0}
        for row in self.rows:
            if row.made_by in counts:
                counts[row.made_by] += 1
        return counts

    def csv(self) -> str:
        out = io.StringIO()
        writer = csv.writer(out)
        writer.writerow(COLUMNS)
        for row in self.rows:
            writer.writerow(row.cells())
        return out.getvalue()


def _show(value: float) -> str:
    return str(int(value)) if value == int(value) else f"{value:g}"


def _saw(trigger: dict[str, Any]) -> str:
    """What the robot saw, in a sentence, from the trigger's observation and quiz."""
    kind = str(trigger.get("type"))
    obs = trigger.get("observation") if isinstance(trigger.get("observation"), dict) else {}
    quiz = trigger.get("quiz") if isinstance(trigger.get("quiz"), dict) else {}
    head = SAW.get(kind, kind.replace("_", " ").capitalize())
    detail = ""
    if kind == "hand_raised" and obs.get("hand_raise_side") in ("left", "right", "both"):
        detail = f"{obs['hand_raise_side']} hand" if obs["hand_raise_side"] != "both" else "both hands"
    elif kind == "face_absent" and _num(obs.get("face_absent_sec")):
        detail = f"for {_num(obs['face_absent_sec']):.0f} s"
    elif kind == "no_answer" and _num(quiz.get("spoken_at")) and _num(trigger.get("t")):
        detail = f"{_num(trigger['t']) - _num(quiz['spoken_at']):.0f} s after the question was read"
    elif kind == "head_turned" and _num(obs.get("head_yaw_deg")) is not None:
        detail = f"head turned {abs(_num(obs['head_yaw_deg'])):.0f}° away"
    elif kind == "no_movement" and _num(obs.get("no_movement_sec")):
        detail = f"for {_num(obs['no_movement_sec']):.0f} s"
    question = quiz.get("question")
    during = f", during “{question}”" if question else ""
    return f"{head}{' (' + detail + ')' if detail else ''}{during}"


def tell(records: Iterable[dict[str, Any]], voice: Voice | None = None) -> Story:
    """Read a session's records (in log order) into its story."""
    records = list(records)
    t0 = min((r["at"] for r in records if _num(r.get("at")) is not None), default=0.0)
    story = Story()
    questions: dict[str, Row] = {}         # question id -> its row (the latest time it was asked)
    triggers: dict[str, _Trigger] = {}     # trigger id -> its row being filled
    by_say: dict[str, _Trigger] = {}       # say id -> the trigger it speaks to
    talk: Row | None = None                # a turn of talk waiting for what the robot says back
    talk_kind = ""                         # how that turn was taken
    asked: dict[str, Row] = {}             # tutor request id -> its talk row

    # The triggers first: a reply made ahead is served within milliseconds of its trigger, and the
    # logger may write the reply (or its say) before the trigger, which would leave it untold.
    for record in records:
        msg, at = record.get("msg") or {}, _num(record.get("at"))
        if at is None or not isinstance(msg, dict) or msg.get("message") != "engagement.trigger":
            continue
        try:
            row = Row(at - t0, "trigger", _saw(msg), outcome="nothing said")
            triggers[str(msg["id"])] = _Trigger(row, at)
            story.rows.append(row)
        except (KeyError, TypeError, ValueError, AttributeError):
            continue

    for record in records:
        msg, at = record.get("msg") or {}, _num(record.get("at"))
        if at is None or not isinstance(msg, dict):
            continue
        try:
            kind, key, t = msg.get("message"), str(record.get("key", "")), at - t0
            if kind == "quiz.question":
                row = Row(t, "question", f"Question {int(msg['number'])} (level {msg.get('level', '?')}, {msg.get('topic', '')}): "
                          f"{msg.get('text', '')}", outcome="no answer", made_by="quiz")
                questions[str(msg["question_id"])] = row
                story.rows.append(row)
            elif kind == "quiz.answer":
                words_ = str(msg.get("text", ""))
                heard = msg.get("kind")
                row = questions.get(str(msg.get("question_id")))
                if heard == "number" and row is not None:
                    value = _num(msg.get("value"))
                    said = f"“{words_}”" + (f" → {_show(value)}" if value is not None and words_.strip() != _show(value) else "")
                    row.child = f"{row.child}; {said}" if row.child else said
                    row.outcome = "heard, not yet marked"
                else:
                    talk_kind = str(heard)
                    talk = Row(t, "talk", SPOKE.get(str(heard), "The child said something"), child=f"“{words_}”",
                               outcome=f"taken as {TAKEN.get(str(heard), str(heard).replace('_', ' '))}")
                    story.rows.append(talk)
                    if heard == "dont_know" and row is not None:
                        row.child = f"{row.child}; “{words_}”" if row.child else f"“{words_}”"
            elif kind == "quiz.result":
                row = questions.get(str(msg.get("question_id")))
                if row is None:  # asked before the log began (a logger that joined late)
                    row = questions[str(msg.get("question_id"))] = Row(t, "question", "A question asked before the record began")
                    story.rows.append(row)
                if not row.child:
                    row.child = f"“{msg.get('given', '')}”"
                row.outcome = "right" if msg.get("correct") else f"wrong (it was {msg.get('expected', '?')})"
                row.seconds = _num(msg.get("response_sec"))
                row.robot = str(msg.get("feedback", ""))
                row.how = "the quiz's feedback"
            elif kind == "tutor.question" and talk is not None:
                asked[str(msg["id"])] = talk
            elif kind == "tutor.reply" and str(msg.get("request_id")) in asked:
                row = asked[str(msg["request_id"])]
                seconds = _num(msg.get("total_sec"))
                if msg.get("source") == "model":
                    row.how = f"answered by the model ({msg.get('model') or 'unknown'})"
                    row.made_by = "copy" if near_copy(str(msg.get("text", "")), voice) else "model"
                elif msg.get("fallback_reason") == "as_written":  # issue 27: the embedded model says the explanation as written
                    row.how = "an explanation from the teacher's explanation bank, said as written"
                    row.made_by = "quiz"
                else:
                    why = plain(str(msg.get("fallback_reason") or ""))
                    row.how = f"the question's hint from the bank, because {why}"
                    row.made_by = "fallback"
                row.seconds = seconds
            elif kind == "speech.say" and key.endswith("/quiz/say") and talk is not None and msg.get("priority") != "question":
                talk.robot = str(msg.get("text", ""))
                if not talk.how:
                    talk.how = OWN_WORDS.get(talk_kind, "the quiz's own words")
                    talk.made_by = "quiz"
                talk = None
            elif kind == "speech.say" and key.endswith("/quiz/say") and msg.get("priority") == "question" and talk is not None:
                talk.robot = str(msg.get("text", ""))
                talk.how = talk.how or "the question again"
                talk.made_by = talk.made_by or "quiz"
                talk = None
            elif kind == "speech.say" and msg.get("priority") == "engagement" and str(msg.get("about")) in triggers:
                entry = triggers[str(msg["about"])]
                entry.said.append(str(msg.get("text", "")))
                entry.say_ids.add(str(msg.get("id")))
                by_say[str(msg.get("id"))] = entry
                if msg.get("fallback") and not str(msg["fallback"]).startswith("gateway"):
                    entry.robot_fallback = str(msg["fallback"])
                _fill(entry, voice)
            elif kind == "llm.response" and str(msg.get("trigger_id")) in triggers and not msg.get("partial"):
                entry = triggers[str(msg["trigger_id"])]
                entry.response = msg
                _fill(entry, voice)
            elif kind == "speech.state" and str(msg.get("say_id")) in by_say:
                entry = by_say[str(msg["say_id"])]
                started = _num(msg.get("started_at"))
                if msg.get("state") == "started" and started is not None and entry.row.seconds is None:
                    entry.row.seconds = max(0.0, started - entry.t)
                    entry.row.outcome = "said"
                elif msg.get("state") == "interrupted":
                    entry.row.outcome = "said, cut off"
                elif msg.get("state") == "failed" and entry.row.seconds is None:
                    entry.row.outcome = "could not be said"
        except (KeyError, TypeError, ValueError, AttributeError):
            continue  # one malformed record is skipped, never the report
    story.rows.sort(key=lambda r: r.at_sec)
    return story


def _fill(entry: _Trigger, voice: Voice | None) -> None:
    """The trigger's words and who made them, from what is known so far."""
    row = entry.row
    row.robot = " ".join(entry.said)
    response = entry.response or {}
    if entry.robot_fallback:
        row.how = f"fallback from the voice file: {plain(entry.robot_fallback)}"
        row.made_by = "fallback"
    elif response.get("fallback_used"):
        row.how = f"fallback from the voice file: {plain(str(response.get('fallback_reason') or 'unknown'))}"
        row.made_by = "fallback"
    elif response:
        model = response.get("model") or "the model"
        attempts = response.get("attempts") or []
        refused = [plain(str(a.get("verdict"))) for a in attempts[:-1] if isinstance(a, dict) and a.get("verdict") != "ok"]
        if response.get("prepared"):
            row.how = f"made by the model ({model}) ahead of time, while the trigger was pending"
        else:
            tries = len(attempts) or 1
            row.how = f"made by the model ({model}), attempt {tries}" + (f" (before: {'; '.join(refused)})" if refused else "")
        copied = near_copy(str(response.get("text", "")), voice)
        if copied:
            row.how += "; a near-copy of a voice-file example"
        row.made_by = "copy" if copied else "model"
    elif entry.said:  # only the streamed first sentence was logged
        row.how = "made by the model (its first sentence)"
        row.made_by = "copy" if near_copy(row.robot, voice) else "model"
