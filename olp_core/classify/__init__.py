"""Seam classification: a block's welds → seams with simple-geometry class, seed 1
torch case and teaching points in {W}.

- :mod:`olp_core.classify.simple_geometry`: the ``simple-geometry`` classifier
  (stage ``classify``), light to import;
- :mod:`olp_core.classify.shapes`: the simple-geometry rules;
- :mod:`olp_core.classify.paths`: a weld's segments as a joined path;
- :mod:`olp_core.classify.torch_cases`: eqs. 1–9 on the vertex chain;
- :mod:`olp_core.classify.teaching`: teaching points and torch directions.

Rules and their reasons: ``docs/classification.md``.
"""
