"""olp-dsme-controller: the DSME welding-robot cell of seed 1 (Kim, Hong, Han 2005).

Standard programs (.pgm/.rpy/.rule), job programs with welding conditions from a
database, the hanging six-axis robot on a four-axis gantry, and (later) the controller
emulator.
"""

from olp_core import __version__ as __version__  # the one version of olp and its bundled plugins
