"""Scripted teams that read the scenario's state: what a reading of the rules is worth.

A reading is only worth training on if a team that *knows* where everything is wins it
(:mod:`.vip`, :mod:`.discovery`: ``oracle_policy``), doing nothing or acting at random
loses (:mod:`.play`), and, since the thesis's premise is that the team needs to talk,
a team whose agents act on their own sensors only (``sensors_policy``: no messages)
loses a clear share of the all-knowing team's return. ``tools/readings.py`` plays them.
"""
