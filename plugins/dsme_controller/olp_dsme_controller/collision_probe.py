"""Collision checks along a program run: the robot against the real block and itself,
with the check stage's geometry and minimum clearances per body.

The probe is the core's (:func:`olp_core.simulate.collision_probe`); this module decides
when to ask it (every :attr:`RunCollisionProbe.every` samples) and what a collision does:
stop the program with a ``collision`` error, or be listed in the run's report (the first
per program line, at most :data:`~olp_dsme_controller.runtime.MAX_REPORTED_COLLISIONS`).

The due samples of one move are first bounded together in one compiled call
(:meth:`~olp_core.simulate.CollisionProbe.free_at`); the exact query
(:meth:`~olp_core.simulate.CollisionProbe.issues_at`, fcl for the near pairs) runs only
where the bounds do not prove the sample free. In ``report`` mode a line whose first
collision is already in the report is not asked again (:meth:`RunCollisionProbe.settled`:
nothing found further on that line could enter the report); in ``stop`` mode every due
sample is checked until the first collision stops the program.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from olp_dsme_controller.runtime import MAX_REPORTED_COLLISIONS, TIP_CONTACT_MM, ProgramRuntimeError

if TYPE_CHECKING:
    from olp_dsme_controller.controller import RobotController
    from olp_dsme_controller.run_state import RunState
    from olp_dsme_controller.touch import BlockWorld


class RunCollisionProbe:
    """Collision checks along the run with :func:`olp_core.simulate.collision_probe` (robot
    vs the real block, and the robot with itself, each body keeping the controller's
    ``clearance_mm``), every ``every`` samples."""

    every = 8

    def __init__(self, probe: Any) -> None:
        self.probe = probe

    @classmethod
    def create(cls, controller: "RobotController", block: "BlockWorld | None") -> "RunCollisionProbe | None":
        """The probe of ``controller`` against ``block`` (placed with its deviation);
        None when the controller's collision mode is ``off`` or python-fcl is missing."""
        if controller.collision == "off":
            return None
        from olp_core.domain.block import Block, BlockGeometry, Mesh
        from olp_core.domain.cell import Placement
        from olp_core.simulate import collision_probe

        geometry = None
        placement = None
        if block is not None:
            meshes = [Mesh(name=n, vertices=[tuple(map(float, p)) for p in v], faces=[tuple(map(int, f)) for f in fc])
                      for n, v, fc in block.meshes if len(fc)]
            geometry = Block(name=block.name, geometry=BlockGeometry(meshes=meshes))
            x, y, z, rz = block.placement
            d = block.deviation
            placement = Placement(x_mm=x + d.x_mm, y_mm=y + d.y_mm, z_mm=z + d.z_mm, rz_deg=rz + d.rz_deg)
        probe = collision_probe(controller.name, controller.robot, controller.mount, geometry, placement,
                                tip_tolerance_mm=TIP_CONTACT_MM, clearance_mm=getattr(controller, "clearance_mm", None))
        return None if probe is None else cls(probe)

    def proven_free(self, run: "RunState", q_due) -> list[bool | None]:
        """For the samples ``q_due`` (m, n controller values) from ``run.next_sample`` on:
        None where no check is due (not every ``every``-th sample), True where the core's
        bounds prove :meth:`check` would find nothing
        (:meth:`~olp_core.simulate.CollisionProbe.free_at`, one compiled call), False
        where :meth:`check` must look."""
        import numpy as np

        j = np.arange(run.next_sample, run.next_sample + len(q_due))
        due = np.nonzero(j % self.every == 0)[0]
        out: list[bool | None] = [None] * len(q_due)
        if len(due):
            free = self.probe.free_at(run.k.kin.to_urdf(np.asarray(q_due)[due]), sensing=run.touching)
            for m, f in zip(due.tolist(), free.tolist()):
                out[m] = f
        return out

    @staticmethod
    def settled(run: "RunState") -> bool:
        """Whether no check can change the run's report from here to the end of the current
        line: in ``report`` mode the line already has its (first) collision, or the report
        holds :data:`MAX_REPORTED_COLLISIONS` lines (:meth:`check` would note nothing; a
        program's lines run in order, each once)."""
        if run.c.collision != "report":
            return False
        found = run.ex.collisions
        return len(found) >= MAX_REPORTED_COLLISIONS or (bool(found) and found[-1]["line"] == run.line)

    def check(self, run: "RunState", q) -> None:
        """Check the robot at controller values ``q``: raise a ``collision`` error
        (mode ``stop``) or note the first collision of the program line (mode ``report``)."""
        urdf = run.k.kin.to_urdf(q)
        # the torch tip (nozzle, wire) may touch a plate while the TCP is within
        # TIP_CONTACT_MM of one: welding, touch sensing, approaching or leaving a seam
        issues = self.probe.issues_at(urdf, sensing=run.touching)  # a touch search: the nozzle's sensing clearance
        if not issues:
            return
        if run.c.collision == "stop":
            raise ProgramRuntimeError("collision", f"collision: {issues[0].detail}", line=run.line, file=run.file)
        found = run.ex.collisions
        if len(found) < MAX_REPORTED_COLLISIONS and (not found or found[-1]["line"] != run.line):
            found.append({"line": run.line, "t_s": round(run.next_sample * run.c.dt_s, 3),
                          "detail": issues[0].detail})
