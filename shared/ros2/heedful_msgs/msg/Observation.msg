# What heedful's sensing service saw over a sliding window (default 5 s): the
# paper's observation dictionary (Section III-A), from heedful's key
# heedful/<robot_id>/sensing/observation. No frame or sound is ever part of it.

builtin_interfaces/Time stamp           # the end of the window
builtin_interfaces/Time window_start
bool face_detected
float64 gaze_on_robot                   # 0..1, the paper's proxy from head yaw (not eye tracking)
float64 head_yaw_deg                    # positive when the child turns to their left
float64 head_pitch_deg                  # positive when the child looks up
bool head_moving
bool body_detected
bool hand_raised
string hand_raise_side                  # none, left, right or both
float64 no_movement_sec
float64 speech_energy                   # 0..1
uint32 frames                           # camera frames averaged in the window
float64 frowning                        # 0..1, the share of the window's face frames that frown
float64 eyes_closed_sec                 # how long the eyes have been closed, now
bool yawning                            # a yawn was seen in the window
