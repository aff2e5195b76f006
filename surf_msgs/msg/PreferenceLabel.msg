# A teacher's answer to one SegmentPairQuery.
# Orientation (the one place it is defined): FIRST means segment `first` (sigma^0) is preferred,
# SECOND means segment `second` (sigma^1) is preferred. In B-Pref's numeric convention SECOND is y = 1,
# FIRST is y = 0, EQUAL is y = -1 (trained with the soft target 0.5/0.5); SKIP carries no label.
uint8 FIRST = 0
uint8 SECOND = 1
uint8 EQUAL = 2
uint8 SKIP = 3

uint8 TEACHER_SCRIPTED = 0
uint8 TEACHER_HUMAN = 1
uint8 TEACHER_EXTERNAL = 2

std_msgs/Header header
uint64 query_id           # the SegmentPairQuery answered
uint32 feedback_round
uint8 choice              # FIRST, SECOND, EQUAL or SKIP
uint8 teacher_kind        # TEACHER_*
string teacher_id         # e.g. "oracle", or a person's name
time shown_stamp          # when the query was shown to (or received by) the teacher
time answered_stamp       # when the answer was given
