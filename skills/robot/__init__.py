"""Robot actions over the RobotClient: per-thread models, collision-free IK, plan + time + execute."""
