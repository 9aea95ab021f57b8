"""The output validator: what may reach the robot's speaker."""

from __future__ import annotations

import pytest

from heedful.shared.fallbacks import PHRASES
from heedful.shared.messages import SENSOR_FIELDS
from heedful.shared.validation import validate

from .samples import context, observation

OBS = observation(gaze_on_robot=0.12, head_yaw_deg=-48.3, no_movement_sec=12.4)
QUIZ = context(question="What is 7 + 5?", accepted_answers=["12"])


@pytest.mark.parametrize(
    ("text", "verdict"),
    [
        ("Hey there, can you look back at me so we can carry on?", "ok"),
        ('"Marty: Hey there, can you look back at me, please?"', "ok"),
        ("Look here!", "too_short"),
        (" ".join(["very"] * 36), "too_long"),
        ("", "empty"),
        ("Nice try.\n\nAnd here is a second paragraph for you.", "paragraphs"),
        ("Your head_yaw_deg is large, so please look at me now.", "field_name"),
        ("Your gaze on robot is low, please look at me now, friend.", "field_name"),
        ("Your some_other_value looks odd, please look at me now.", "field_name"),
        ("You turned 48 degrees away, please look back at me.", "sensor_value"),
        ("Your score is 0.12 so please look back at me now.", "sensor_value"),
        ("What is 7 + 5? Have a think and tell me, please.", "ok"),
        ("Great try! The answer is 12, well done you.", "gives_answer"),
        ("Great try! The answer is twelve, well done you.", "gives_answer"),
        ("Look at **this** question with me, please, friend.", "markup"),
        ("Visit https://example.org for more maths games to play.", "url"),
        ("Great job, you are a star today, keep going! ⭐", "emoji"),
        ("Don't be stupid, just look at me and answer now.", "blocked_word"),
        ("Situation: the child looks away, so Marty says hello.", "prompt_echo"),
        ("The user is looking away, so let us bring them back.", "third_person"),
    ],
)
def test_validator(text: str, verdict: str) -> None:
    assert validate(text, OBS, QUIZ).verdict == verdict


def test_every_field_name_is_refused_in_both_forms() -> None:
    for name in SENSOR_FIELDS:
        if "_" not in name:
            continue  # one ordinary word: the next test
        for form in {name, name.replace("_", " ")} - {"hand raised", "head moving"}:
            assert validate(f"Well now, your {form} tells me something, friend.", OBS, QUIZ).verdict == "field_name", form


def test_a_field_named_by_one_ordinary_word_is_refused_only_where_it_is_written_as_a_reading() -> None:
    words = [name for name in SENSOR_FIELDS if "_" not in name]
    assert words  # frowning, yawning
    for name in words:
        for leak in (f"Your {name}: 0.7, so let's try again, friend.", f"I see {name} = true, shall we have a rest?",
                     f"Hmm, {name} is 0.8 today. Shall we try again?", f"{name.capitalize()} 1, so shall we take a break?"):
            assert validate(leak, OBS, QUIZ).verdict == "field_name", leak
        # the word itself says what a person sees, as a teacher would say it
        spoken = f"{name.capitalize()} a bit? That's okay, let's try another way."
        assert validate(spoken, OBS, QUIZ).ok, spoken
    assert validate("No more yawning, let's do a big stretch together!", OBS, QUIZ).ok


def test_every_fallback_phrase_is_speakable() -> None:
    for kind, phrases in PHRASES.items():
        for phrase in phrases:
            assert validate(phrase, OBS, QUIZ).ok, (kind, phrase)
