"""Sequencing helpers shared by every sequencer: zone assignment and tour costs (mm)."""
