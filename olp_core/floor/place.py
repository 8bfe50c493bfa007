"""The floor as the robots will meet it: each block at its nominal pose, or where its
markers say it lies (seed 1 §5.1, eqs. 11–13), then merged and checked. Every arranger
ends with :func:`placed_floor`. Lengths in mm, angles in degrees."""

from __future__ import annotations

from typing import TYPE_CHECKING, Mapping

from olp_core.floor.layout import check_floor_layout
from olp_core.floor.merge import floor_block

if TYPE_CHECKING:
    from olp_core.context import StageContext
    from olp_core.domain import Block, BlockSet, FloorBlock, Placement
    from olp_core.floor.markers import MarkerCalibration


def measured_pose(entry: "FloorBlock", nominal: "Placement", ctx: "StageContext") -> "MarkerCalibration":
    """The pose of ``entry`` measured from its marker file (``entry.markers``): the design
    markers of the block (:func:`olp_core.floor.markers.design_markers_mm`, in its {O}), the
    vision sensor's readings (:func:`~olp_core.floor.markers.read_marker_file`) and the rigid
    fit of eqs. 11–13 (:func:`~olp_core.floor.markers.calibrate_block`) with the cell's
    ``vision`` offset and tolerance and the operator's height ``nominal.z_mm``."""
    from olp_core.errors import UserInputError
    from olp_core.floor import markers  # the calibration of eqs. 11-13

    path = ctx.resolve(entry.markers)
    readings = markers.read_marker_file(path)  # its errors name the file and line
    try:
        return markers.calibrate_block(markers.design_markers_mm(entry.block), readings,
                                      offset_mm=ctx.cell.vision.offset_mm, tolerance_mm=ctx.cell.vision.tolerance_mm,
                                      z_mm=nominal.z_mm)
    except UserInputError as exc:
        if exc.path:
            raise
        raise UserInputError(f"block {entry.name!r}: {exc.message}", path=path) from None


def placed_floor(cad: "BlockSet", nominal_poses: Mapping[str, "Placement"], ctx: "StageContext") -> "Block":
    """The floor of ``cad``'s blocks named in ``nominal_poses`` (pose of each block's {O} in
    the floor frame, as arranged or as the job gives it).

    A block with a marker file gets the pose its markers measure (:func:`measured_pose`,
    ``pose_source: markers``, its residuals on its member); a block whose calibration fails
    is left off the floor (``left_off``, with the reason) and a warning says so. The blocks
    are merged (:func:`~olp_core.floor.merge.floor_block`, named after the job) and the
    layout is checked (:func:`~olp_core.floor.layout.check_floor_layout` against
    ``ctx.cell.floor``).

    :raises FloorLayoutError: two blocks overlap, or one lies off the floor or on a keep-out area.
    """
    poses: dict[str, Placement] = {}
    sources: dict[str, str] = {}
    left_off: dict[str, str] = {}
    measured: dict[str, MarkerCalibration] = {}
    for entry in cad.blocks:
        nominal = nominal_poses.get(entry.name)
        if nominal is None:
            continue
        if entry.markers is None:
            poses[entry.name] = nominal
            continue
        m = measured_pose(entry, nominal, ctx)
        measured[entry.name] = m
        if m.ok:
            poses[entry.name] = m.placement
            sources[entry.name] = "markers"
        else:
            left_off[entry.name] = f"marker calibration failed: {m.reason}"
            ctx.warn(f"block {entry.name!r} is left off the floor: marker calibration failed: {m.reason}")
    for entry in cad.blocks:
        if entry.name not in nominal_poses:
            left_off.setdefault(entry.name, "not placed")
    floor = floor_block(cad, poses, name=ctx.job_name, pose_sources=sources, left_off=left_off)
    for member in [*floor.members, *floor.left_off]:
        m = measured.get(member.name)
        if m is not None:
            member.residuals_mm = [float(r) for r in m.residuals_mm]
            member.calibration_ok = bool(m.ok)
    check_floor_layout(floor.members, ctx.cell.floor)
    return floor
