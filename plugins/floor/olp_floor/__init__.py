"""olp-floor: the arrangement stage's packer (blocks on the floor, balanced over the robots'
zones) and the printable work order (PDF, PNG and CSV)."""

from olp_core import __version__

__all__ = ["__version__"]
