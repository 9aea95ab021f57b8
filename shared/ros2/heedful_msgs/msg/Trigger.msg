# An engagement event (the paper's Section III-C), from heedful's key
# heedful/<robot_id>/engagement/trigger, with the observation that made it true.

builtin_interfaces/Time stamp
string id
string robot_id
string type                             # hand_raised, struggling, face_absent, no_answer, head_turned or no_movement
uint8 priority                          # its rank in the order in use: 1 (hand_raised, highest) to 6 (no_movement) by default
Observation observation
string quiz_state                       # the quiz's state when it fired; empty outside a quiz
string question_id                      # the question being asked; empty when none
string[] cues                           # wrong_streak, slowing, frowning, quiet, tired: what coloured it
