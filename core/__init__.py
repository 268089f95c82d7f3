"""The foundation: errors, the robot description, categories and instances, failure records, pose maths.

Everything else stands on it; it imports numpy-level libraries only."""
