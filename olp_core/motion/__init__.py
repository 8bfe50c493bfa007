"""Motion: trapezoidal joint and linear interpolation every 5 ms, sampled every 16 ms
(seed 1 §3). The same code runs in the checker and inside the controller emulator.

- :mod:`olp_core.motion.trajectory` — the sampled :class:`Trajectory` model (contract);
- :mod:`olp_core.motion.profiles` — trapezoids, synchronised joint moves, ``move_time_s``;
- :mod:`olp_core.motion.moves` — :class:`JointMove`, :class:`CartesianMove` (linear, circular);
- :mod:`olp_core.motion.planner` — :class:`MotionPlanner`, :class:`Dwell`,
  :class:`TrajectoryRecorder` (5 ms clock → 16 ms samples);
- :mod:`olp_core.motion.io` — trajectory files (JSON or NPZ) and :class:`SampledTrajectory`.

Nothing heavy is imported here.
"""
