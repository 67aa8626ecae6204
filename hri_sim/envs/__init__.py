"""The eye-contact task as environments for other policies: ``dm`` (dm_env's interface,
dm-control's) and ``gym`` (Gymnasium's, ``hri_sim/EyeContact-v1``), both over the
session's own step.

May import: ``controllers``, ``hri_sim.infra``, ``hri_sim.physics``,
``hri_sim.participants``, ``hri_sim.perception``, ``hri_sim.policies``,
``hri_sim.session``.
"""
