"""Offline tools that use both the stand-in and the skills (hold checks, functional calibration)."""
