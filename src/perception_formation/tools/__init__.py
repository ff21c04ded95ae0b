"""Mission runner, report generator and other user tools (rospy where needed)."""
