# A preference query: which of two segments shows the better behaviour?
# Orientation: `first` is segment 0 (sigma^0), `second` is segment 1 (sigma^1), as in PreferenceLabel.
std_msgs/Header header
uint64 query_id           # unique within a run
uint32 feedback_round     # 0-based index of the feedback round that asked it
string task               # task name, e.g. walker-walk, so a teacher can render it
Segment first
Segment second
uint32 label_window_start # the teacher judges steps [label_window_start, label_window_start + label_window_steps)
uint32 label_window_steps #   of both segments (SURF: 5 and 50 of a 60-step segment; PEBBLE: 0 and 50)
