"""The plan stage: sequence → per robot the neutral program and how each seam visit is
carried out.

- :mod:`olp_core.plan.steps` — the step pattern (:func:`plan_programs`);
- :mod:`olp_core.plan.vias` — via points over both seams and the plates between;
- :mod:`olp_core.plan.touch_pairs` — touch sensing before a weld;
- :mod:`olp_core.plan.seam_path` — a visit's weld path and entry direction;
- :mod:`olp_core.plan.seam_choice` — gantry station and IK branch per seam;
- :mod:`olp_core.plan.standard` — the ``standard`` planner (the stage implementation);
- :mod:`olp_core.plan.options` — its options (:class:`PlanOptions`).
"""

from olp_core.plan.options import PlanOptions
from olp_core.plan.steps import PlanResult, plan_programs
from olp_core.plan.touch_pairs import touch_directions

__all__ = ["PlanOptions", "PlanResult", "plan_programs", "touch_directions"]
