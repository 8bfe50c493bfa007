"""The work floor: many blocks, their arrangement and their calibration from markers."""
