"""Edit and re-verify: move a teaching point or turn the torch, re-check that seam as the
planner verifies it, save the edit into the job's overrides file (``docs/overrides.md``).

A thin layer over the core's :mod:`olp_core.overrides` (the edit, the file) and
:mod:`olp_core.recheck` (one seam re-verified): the studio only turns a selected teaching
point and the panel's numbers into a :class:`~olp_core.overrides.SeamEdit`. Moves are in
{W}, mm; turns (work, travel, roll) in degrees, all deltas from the seam as the run had it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from olp_core.errors import UserInputError

if TYPE_CHECKING:
    from olp_studio.points import TeachPoint
    from olp_studio.state import StudioState

EDIT_FIELDS = ("dx_mm", "dy_mm", "dz_mm", "work_deg", "travel_deg", "roll_deg")


@dataclass
class EditResult:
    """A re-check's verdict as the studio shows it: ``ok``, the core's lines, and the edit."""

    ok: bool
    lines: list[str]
    edit: dict[str, Any]
    seconds: float


def seam_edit(point: "TeachPoint", values: dict[str, float], *, whole_seam: bool = False, note: str = "") -> dict:
    """The override of ``point`` (a weld point: start … end) by ``values`` (``dx_mm`` …
    ``roll_deg``; zeros left out); ``whole_seam``: every weld point of the seam.

    :raises UserInputError: an approach or retreat point (they follow the first and last weld
        point), or nothing to change."""
    if not whole_seam and point.index is None:
        raise UserInputError(f"{point.key}: an {point.name} point follows its seam's "
                             f"{'start' if point.name == 'approach' else 'end'}: edit that weld point")
    unknown = set(values) - set(EDIT_FIELDS)
    if unknown:
        raise UserInputError(f"unknown edit fields {sorted(unknown)}; expected {', '.join(EDIT_FIELDS)}")
    edit: dict[str, Any] = {"seam": point.seam}
    if not whole_seam:
        edit["point"] = point.index
    edit.update({k: float(v) for k, v in values.items() if float(v) != 0.0})
    if note:
        edit["note"] = note
    if not any(k in edit for k in EDIT_FIELDS):
        raise UserInputError("the edit changes nothing: set a move (mm) or a turn (deg)")
    from olp_core.overrides import SeamEdit

    try:
        SeamEdit.model_validate(edit)
    except ValueError as exc:
        raise UserInputError(f"{point.key}: {str(exc).splitlines()[-1].strip()}") from None
    return edit


class SeamEditor:
    """Re-check and save edits of the run ``state`` shows (the run loaded once, on first use)."""

    def __init__(self, state: "StudioState", plugins: Any = None) -> None:
        self.state = state
        self.plugins = plugins
        self._run = None
        self.last: EditResult | None = None

    def _loaded(self):
        from olp_core.recheck import load_run

        if self._run is None:
            self._run = load_run(self.state.outdir, plugins=self.plugins, job=self.state.job_file)
        return self._run

    def preview(self, edit: dict) -> Any:
        """The seam with ``edit`` applied (:class:`~olp_core.domain.Seam`), for the scene."""
        from olp_core.overrides import SeamEdit, edited_seam

        seam = self.state.seams.by_id()[edit["seam"]]
        try:
            return edited_seam(seam, SeamEdit.model_validate(edit))[0]
        except ValueError as exc:
            raise UserInputError(str(exc)) from None

    def recheck(self, edit: dict) -> EditResult:
        """Re-verify ``edit``'s seam with it applied (:func:`olp_core.recheck.recheck_seam`)."""
        from olp_core.recheck import recheck_seam

        r = recheck_seam(self.state.outdir, edit["seam"], [edit], run=self._loaded())
        self.last = EditResult(r.ok, r.lines(), dict(edit), r.seconds)
        return self.last

    def save(self, edit: dict, *, force: bool = False) -> Path:
        """Merge ``edit`` into the job's overrides file; only after a re-check of this very
        edit found it ok, unless ``force``. Returns the file written."""
        from olp_core.overrides import save_override

        if not force and (self.last is None or self.last.edit != edit or not self.last.ok):
            raise UserInputError("re-check this edit first (it is saved only when the re-check is ok)")
        if self.state.job_file is None:
            raise UserInputError("the run's job file is not known: open the studio with --job JOB.yaml")
        body = {k: v for k, v in edit.items() if k != "seam"}
        return save_override(self.state.job_file, edit["seam"], body)
