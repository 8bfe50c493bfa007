"""A touch search at a plate's end: the cause of the FR65 touch alarms, and the inset that avoids it."""

import numpy as np

from olp_dsme_controller.touch import BlockWorld, Deviation


def web_plate_world(deviation: Deviation) -> BlockWorld:
    """One web face: the rectangle y = 0, 0 ≤ x ≤ 500, 0 ≤ z ≤ 200 mm (two triangles)."""
    v = np.array([[0.0, 0.0, 0.0], [500.0, 0.0, 0.0], [500.0, 0.0, 200.0], [0.0, 0.0, 200.0]])
    f = np.array([[0, 1, 2], [0, 2, 3]])
    return BlockWorld([("web", v, f)], (0.0, 0.0, 0.0, 0.0), deviation)


def test_a_search_at_the_plate_end_misses_a_block_lying_3_mm_farther():
    w = web_plate_world(Deviation(3.0, -2.0, 0.0))
    r = w.touch((0.0, -30.0, 30.0), (0.0, 1.0, 0.0), 100.0)  # the seam's end point x = 0
    assert r.found_mm is None and r.nominal_mm == 30.0


def test_a_search_20_mm_inside_the_seam_finds_the_injected_offset():
    w = web_plate_world(Deviation(3.0, -2.0, 0.0))
    r = w.touch((20.0, -30.0, 30.0), (0.0, 1.0, 0.0), 100.0)
    assert r.found_mm == 28.0 and r.nominal_mm == 30.0
    assert r.deviation_mm == -2.0 and r.injected_mm == -2.0

