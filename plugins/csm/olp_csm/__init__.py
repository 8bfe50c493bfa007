"""olp-csm: seed 2's camera-space manipulation (CSM) on a simulated camera rig."""
