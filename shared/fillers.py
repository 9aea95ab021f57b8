"""The words a child says while thinking ("um", "hmm") and around what they mean ("so", "well", "okay").

One list, read by the quiz's classifier (which drops them) and by speech-in's turn-taking (which
reads a question's opening after them): the two must agree on what a filler is.
"""

from __future__ import annotations

#: Sounds of thinking, as a recogniser writes them: a turn does not end on one.
HESITATIONS = r"um+|uh+|uhm+|er+m*|hmm+|mm+"
#: Words said around an answer or a question that carry none of it.
FILLER_WORDS = rf"{HESITATIONS}|ah+|oh+|you know|i mean|so|well|okay|ok|hey|marty|robot|please"
