"""The robot bridge: a real head (or its maker's own simulator) driven by the very
policies hri-sim simulates, at the same 3 Hz, over the robot's network API.

- ``reachy_mini``: Pollen Robotics' Reachy Mini over its daemon's HTTP API
  (``requests`` only: hri-sim never imports ``reachy-mini``), and ``ROBOTS``, the
  robots by name.
- ``safety``: the head's documented limits, the rate limit on its targets, the
  neutral pose, and the watchdog that notices a robot that stopped answering.
- ``body``: the robot as a session's body: a gaze decision becomes a head target
  (the person's face, or a look-away point outside the cone), streamed and read
  back every few tens of milliseconds; eye contact is measured on the pose read back.
- ``perception``: who tells the robot the person's gaze: a synthetic participant
  (dry runs, tests), the paper's wizard at a terminal, or a camera or video file.
- ``config`` and ``session``: a robot session's configuration, and the session
  itself (the simulated session's loop, outputs and statistics, on the robot).

May import: ``controllers``, ``hri_sim.infra``, ``hri_sim.physics`` (the body's interface,
``Embodiment``, and its ``StepOutcome``), ``hri_sim.participants``, ``hri_sim.perception``,
``hri_sim.policies``, ``hri_sim.session``.
"""
