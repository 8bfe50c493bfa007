"""Hook implementations of olp-fanuc (imports stay inside the hooks)."""

from __future__ import annotations

from olp_core import hookimpl


@hookimpl
def olp_register_robot_models(register):
    from olp_fanuc.robot_models import MODELS

    for name, factory in MODELS.items():
        register(name, factory)


@hookimpl
def olp_register_cad_readers(register):
    from olp_fanuc.joints_reader import JointsCsvReader

    register("joints-csv", JointsCsvReader)


@hookimpl
def olp_register_geometry_classifiers(register):
    from olp_fanuc.point_task import PointTaskClassifier

    register("point-task", PointTaskClassifier)


@hookimpl
def olp_register_checkers(register):
    from olp_fanuc.point_cycle import PointCycleChecker

    register("point-cycle", PointCycleChecker)


@hookimpl
def olp_register_program_writers(register):
    from olp_fanuc.writer import FanucLsWriter

    register("fanuc", FanucLsWriter)


@hookimpl
def olp_register_controller_links(register):
    from olp_fanuc.ftp_link import FanucFtpLink

    register("fanuc-ftp", FanucFtpLink)


@hookimpl
def olp_register_commands(app):
    from olp_fanuc.commands import add_commands

    add_commands(app)
