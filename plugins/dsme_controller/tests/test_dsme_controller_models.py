"""Where a controller's robot model comes from: the DSME plugin's own models by default, a
lookup the caller gives (``ctx.robot_model``, the registry ``olp controller serve dsme``
loads once) otherwise; no hidden load of every plugin."""

from __future__ import annotations

import pytest

from olp_core.domain.cell import RobotMount
from olp_core.errors import UserInputError
from olp_dsme_controller.commands import registered_controller_factory
from olp_dsme_controller.controller import RobotController


def test_the_default_lookup_knows_the_dsme_models_only():
    c = RobotController.for_mount(RobotMount(name="R1", model="dsme_gantry_robot"))
    assert (c.name, c.model_name, len(c.joint_names), c.dt_s) == ("R1", "dsme_gantry_robot", 10, 0.016)
    with pytest.raises(UserInputError, match="unknown robot model 'fanuc_m6ib': the DSME controller knows "
                                             "dsme_gantry_robot"):
        RobotController.for_mount(RobotMount(name="R1", model="fanuc_m6ib"))


def test_a_given_lookup_is_used_for_every_model():
    asked = []

    def lookup(name):
        asked.append(name)
        from olp_dsme_controller.robot_models import MODELS

        return MODELS["dsme_gantry_robot"]()

    c = RobotController.for_mount(RobotMount(name="R7", model="anything"), robot_model=lookup, collision="off")
    assert asked == ["anything"] and c.collision == "off" and c.model_name == "dsme_gantry_robot"


def test_serve_looks_models_up_in_the_registry_of_the_installed_plugins():
    factory = registered_controller_factory()
    c = factory(RobotMount(name="R1", model="fanuc_m6ib"), None)
    assert (c.model_name, len(c.joint_names)) == ("fanuc_m6ib", 6)
    with pytest.raises(UserInputError, match="no robot model named 'nosuch'"):
        factory(RobotMount(name="R2", model="nosuch"), None)
