"""Session 12 of the intent table (issue 27): kinds the listening bench and the spent child-words sets heard read wrong,
each in more than one wording and none of them a sentence of those sets.

- asking to hear it once more, and to slow down said with "quick" or as rushing;
- not knowing as a problem that cannot be figured out, is beyond the child, loses them, is impossible, or beats them;
- a question asked after a lead-in that is none (a condition, a setting, what someone said) or after a statement, and a
  claim about a word or a method checked with a tag: questions, whose numbers are never the answer;
- beside them the look-alikes they must leave alone: a guess checked with a tag, a condition and its result, a number
  after "another", "what" after a word of knowing;
  and "am i right" after a number, which read as a clock time ("twelve am").
"""

from __future__ import annotations

import pytest

from heedful.quiz.intent import Intent
from heedful.services.quiz.asking import read

QUESTION = "What is 7 plus 5?"

ROWS: list[tuple[str, Intent]] = [
    # asking to hear it again, and to slow down
    ("Once more, please.", Intent("request", request="repeat")),
    ("once more marty", Intent("request", request="repeat")),
    ("Um, not so quick.", Intent("request", request="slower")),
    ("you're talking way too quickly", Intent("request", request="slower")),
    ("a bit quick for me", Intent("request", request="slower")),
    ("please don't rush", Intent("request", request="slower")),
    # not knowing
    ("I can't work this one out at all.", Intent("dont_know")),
    ("i just cant figure that out", Intent("dont_know")),
    ("That one's beyond me.", Intent("dont_know")),
    ("it's way over my head", Intent("dont_know")),
    ("Hmm, I'm totally lost on this.", Intent("dont_know")),
    ("you've got me stumped", Intent("dont_know")),
    ("this one is just impossible", Intent("dont_know")),
    ("i'll never solve this", Intent("dont_know")),
    ("nope i cant", Intent("dont_know")),
    ("beats me", Intent("dont_know")),
    ("not the faintest", Intent("dont_know")),
    ("no way i can solve this", Intent("dont_know")),
    ("can we leave that one out", Intent("dont_know")),
    ("im really stuck on this", Intent("dont_know")),
    ("i still dont get this at all", Intent("dont_know")),
    # a question after a lead-in, with numbers in it
    ("if you times by one does the number stay the same", Intent("question")),
    ("if you share twelve between three how many does each get", Intent("question")),
    ("in the money ones how do i add the pence", Intent("question")),
    ("my dad said nine times nine is eighty one is that true", Intent("question")),
    ("my teacher said zero is even whats that about", Intent("question")),
    ("can i go back in tens on the number line", Intent("question")),
    ("what is a multiple of another one", Intent("question")),
    ("what's the question asking for", Intent("question")),
    # a question after a statement, and a claim checked with a tag
    ("i keep mixing up my eights how do i learn them", Intent("question")),
    ("six times six is that a square number", Intent("question")),
    ("a third means cut it into three doesnt it", Intent("question")),
    ("dividing by two is like halving isn't it", Intent("question")),
    ("twenty five percent is the same as a quarter isnt it", Intent("question")),
    # look-alikes: guesses checked, a condition and its result, knowing
    ("twelve is that right", Intent("answer", 12.0)),
    ("it's twelve isn't it", Intent("answer", 12.0)),
    ("twelve or is it thirteen", Intent("answer", 13.0)),
    ("i got twelve am i right", Intent("answer", 12.0)),  # "twelve am" is no clock time before "i"
    ("i added them and got twelve does that sound right", Intent("answer", 12.0)),
    ("school starts at eight am", Intent("unclear")),
    ("when you put seven and five together you get twelve", Intent("answer", 12.0)),
    ("if i add them up i get twelve", Intent("answer", 12.0)),
    ("i can't remember what to do", Intent("dont_know")),
    ("im not sure what it means", Intent("dont_know")),
    ("can i have another one", Intent("request", request="skip")),
    ("i was so quick at that", Intent("unclear")),
    ("never give up", Intent("unclear")),
    ("can i go to the toilet", Intent("off_topic")),
]

#: Rows the tree before this session read the same way (the look-alikes); every other row was read wrong before.
SAME_BEFORE = {"twelve is that right", "it's twelve isn't it", "twelve or is it thirteen", "if i add them up i get twelve",
               "i can't remember what to do", "im not sure what it means", "can i have another one", "i was so quick at that",
               "never give up", "can i go to the toilet",
               "i added them and got twelve does that sound right", "school starts at eight am"}


@pytest.mark.parametrize(("said", "intent"), ROWS, ids=[row[0] for row in ROWS])
def test_each_utterance_is_read_as_a_child_means_it(said: str, intent: Intent) -> None:
    assert read(said, QUESTION) == intent


def test_the_rows_are_distinct_and_the_look_alikes_named() -> None:
    said = [row[0] for row in ROWS]
    assert len(set(said)) == len(said)
    assert SAME_BEFORE <= set(said)
