"""Rerun recordings of sessions: the recorder and its entity paths, how a recording
reads in the viewer (``layout``), reading a recording back (``reader``; its camera
frames: ``frames``), a recording's frames as an MP4 clip and a contact sheet
(``export``), live viewing (``live``) and wall-clock pacing (``pacing``).

May import: ``controllers``, ``hri_sim.infra``, ``hri_sim.physics``,
``hri_sim.policies``, ``hri_sim.session``.
"""
