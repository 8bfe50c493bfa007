"""olp-ga: genetic-algorithm seam and point sequencing for olp."""

from olp_core import __version__ as __version__  # the one version of olp and its bundled plugins
