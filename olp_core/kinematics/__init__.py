"""Robot kinematics: models loaded into Pinocchio, FK, Jacobians, singularity measure,
joint conventions, analytic IK (eaik) with a numeric fallback, gantry stations.

Modules (import them directly; nothing heavy is imported here). 4×4 poses (mm) ↔ x, y, z, w, p, r
and the one rotation convention are in :mod:`olp_core.geometry.rotations`.

- :mod:`olp_core.kinematics.urdf` — URDF text from simple solids (pure Python);
- :mod:`olp_core.kinematics.conventions` — FANUC ↔ URDF joint values;
- :mod:`olp_core.kinematics.chain` — :class:`Kinematics` (Pinocchio FK, Jacobian);
- :mod:`olp_core.kinematics.ik` — :class:`IkSolver` (all branches within limits);
- :mod:`olp_core.kinematics.gantry` — :class:`GantryRule` (where the gantry goes);
- :mod:`olp_core.kinematics.solver` — :class:`RobotSolver` (poses in {W}, one robot of a cell).
"""
