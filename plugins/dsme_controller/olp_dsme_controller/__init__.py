"""olp-dsme-controller: the DSME welding-robot cell of seed 1 (Kim, Hong, Han 2005).

Standard programs (.pgm/.rpy/.rule), job programs with welding conditions from a
database, the hanging six-axis robot on a four-axis gantry, and (later) the controller
emulator.
"""

__version__ = "0.1.0"
