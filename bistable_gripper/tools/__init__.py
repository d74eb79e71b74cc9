"""Tools a user runs: calibrations, the figures table, the sensitivity study, the example
object set and the profile drawing; each is ``bistable-gripper <name>`` and
``python -m bistable_gripper.tools.<module>``."""
