"""The work floor: many blocks, their arrangement and their calibration from markers.

Merging blocks into one (:mod:`olp_core.floor.merge`), their footprints and the layout
check (:mod:`olp_core.floor.layout`), the poses measured from markers
(:mod:`olp_core.floor.markers`, eqs. 11–13) and the floor as placed
(:mod:`olp_core.floor.place`), the built-in ``as-given`` arranger
(:mod:`olp_core.floor.as_given`) and the report's ``floor`` section
(:mod:`olp_core.floor.report`). Lengths in mm, angles in degrees."""
