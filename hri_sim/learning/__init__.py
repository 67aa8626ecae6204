"""Learned gaze policies: training a Stable-Baselines3 agent on the Gymnasium
environment (``training``) and its learning curve (``curve``). A trained policy is
loaded as ``learned:DIR`` by hri_sim.policies.learned.

Stable-Baselines3 and PyTorch are the optional extra ``hri-sim[learn]``; nothing here
imports them until a training starts.

May import: ``controllers``, ``hri_sim.infra``, ``hri_sim.envs``, ``hri_sim.policies``,
``hri_sim.participants``, ``hri_sim.session``.
"""
