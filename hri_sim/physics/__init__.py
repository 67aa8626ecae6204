"""The MuJoCo body: the world (the scene, the PD every physics step, named read-outs),
the embodiment that turns a gaze decision into motion and measured eye contact, the
mannequin's appearance presets, the compiled PD, offscreen rendering and its worker
pool, the frames' H.264 encoding (``video``), and the choice of GL backend.

May import: ``controllers``, ``mjcf``, ``hri_sim.infra``.
"""
