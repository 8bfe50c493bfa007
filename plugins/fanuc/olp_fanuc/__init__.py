"""olp-fanuc: FANUC robot models, ArcTool/SpotTool .LS programs and FTP upload for olp."""

from olp_core import __version__ as __version__  # the one version of olp and its bundled plugins
