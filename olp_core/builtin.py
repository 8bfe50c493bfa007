"""The implementations that ship with the core, registered like any plugin's.

Imports of the implementation modules are inside the hooks so that loading plugins
stays cheap.
"""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_arrangers(register):
    from olp_core.floor.as_given import AsGivenArranger

    register("as-given", AsGivenArranger)


@hookimpl
def olp_register_sequencers(register):
    from olp_core.sequencing.as_read import AsReadSequencer

    register("as-read", AsReadSequencer)


@hookimpl
def olp_register_geometry_classifiers(register):
    from olp_core.classify.simple_geometry import SimpleGeometryClassifier

    register("simple-geometry", SimpleGeometryClassifier)


@hookimpl
def olp_register_scene_exporters(register):
    from olp_core.scene.usd import UsdSceneExporter

    register("usd", UsdSceneExporter)


@hookimpl
def olp_register_planners(register):
    from olp_core.plan.standard import StandardPlanner

    register("standard", StandardPlanner)


@hookimpl
def olp_register_checkers(register):
    from olp_core.check.kinematic import KinematicChecker

    register("kinematic", KinematicChecker)
