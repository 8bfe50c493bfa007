"""Block calibration from vision markers (seed 1 §5.1): recovery error against sensor noise and
against the size of the block's offset (not a test).

The block is fr65's outline (a 7200 x 3000 mm deck, {O} at a corner) at (1000, -1500) mm, 0°;
its markers are read by the DSME plugin's emulated vision sensor (olp_dsme_controller.vision)
and calibrated by olp_core.floor.markers.calibrate_block. Per row TRIALS seeded offsets; the
error is that of {O}'s origin (mm) and of the rotation (degrees), mean and max.

Usage: python bench/markers.py [TRIALS]   (default 200)
"""

from __future__ import annotations

import math
import sys


def errors(trials: int, sigma_mm: float, max_shift_mm: float, max_rot_deg: float, seed: int) -> dict[str, float]:
    import numpy as np

    from olp_core.domain import Block, BlockGeometry, Placement
    from olp_core.domain.block import Mesh
    from olp_core.floor.markers import calibrate_block, design_markers_mm, outline_centroid_mm
    from olp_dsme_controller.vision import VisionSensor, offset_placement, sense_markers

    block = Block(name="deck", geometry=BlockGeometry(meshes=[Mesh(
        name="deck", vertices=[(0, 0, 0), (7200, 0, 0), (7200, 3000, 0), (0, 3000, 0)], faces=[(0, 1, 2), (0, 2, 3)])]))
    design, centre = design_markers_mm(block), outline_centroid_mm(block)
    nominal = Placement(x_mm=1000.0, y_mm=-1500.0)
    rng = np.random.default_rng(seed)
    sensor = VisionSensor(sigma_mm=sigma_mm)
    mm, deg, rejected = [], [], 0
    for _ in range(trials):
        dx, dy = rng.uniform(-max_shift_mm, max_shift_mm, 2)
        drz = float(rng.uniform(-max_rot_deg, max_rot_deg))
        true = offset_placement(nominal, centre, dx, dy, drz)
        cal = calibrate_block(design, sense_markers(design, nominal, true, sensor=sensor, rng=rng))
        rejected += not cal.ok
        mm.append(math.hypot(cal.placement.x_mm - true.x_mm, cal.placement.y_mm - true.y_mm))
        deg.append(abs((cal.placement.rz_deg - true.rz_deg + 180.0) % 360.0 - 180.0))
    return {"mean_mm": float(np.mean(mm)), "max_mm": float(np.max(mm)), "mean_deg": float(np.mean(deg)),
            "max_deg": float(np.max(deg)), "rejected": rejected}


def main() -> None:
    trials = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    print(f"fr65's outline, {trials} seeded trials per row; error of {{O}}'s origin (mm) and rotation (deg); "
          "rejected: a residual above the 1 mm tolerance")
    print()
    head = f"{'sigma mm':>9} {'offset':>14} {'mean mm':>9} {'max mm':>9} {'mean deg':>9} {'max deg':>9} {'rejected':>9}"
    print("against sensor noise (offsets up to 8 mm and 2 deg)")
    print(head)
    for sigma in (0.0, 0.05, 0.1, 0.2, 0.5):
        e = errors(trials, sigma, 8.0, 2.0, seed=14)
        print(f"{sigma:9.2f} {'8 mm, 2 deg':>14} {e['mean_mm']:9.4f} {e['max_mm']:9.4f} {e['mean_deg']:9.5f} "
              f"{e['max_deg']:9.5f} {e['rejected']:9d}")
    print()
    print("against the offset (sigma 0.1 mm)")
    print(head)
    for shift, rot in ((0.0, 0.0), (2.0, 0.5), (8.0, 1.0), (8.0, 2.0), (20.0, 2.0)):
        e = errors(trials, 0.1, shift, rot, seed=15)
        label = f"{shift:g} mm, {rot:g} deg"
        print(f"{0.1:9.2f} {label:>14} {e['mean_mm']:9.4f} {e['max_mm']:9.4f} {e['mean_deg']:9.5f} "
              f"{e['max_deg']:9.5f} {e['rejected']:9d}")


if __name__ == "__main__":
    main()
