"""The ``scene`` stage: the cell, block, seams and simulated motion as an OpenUSD scene
(:mod:`olp_core.scene.usd`), with a GLB and a PNG preview."""
