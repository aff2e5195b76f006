"""Python side of surf_teacher: the human teacher GUI (journal, labelling session, Qt widgets, ROS bridge)."""
