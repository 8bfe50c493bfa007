"""olp-tribon: the TRIBON CAD welding-information reader and VRML block geometry for olp."""

from olp_core import __version__ as __version__  # the one version of olp and its bundled plugins
