"""olp studio: a finished run in the browser (viser) — block, robots, seams, teaching points,
trace playback, joint and coordinate jog, GA convergence, messages — and its HTML replay.

The logic (:mod:`~olp_studio.state`, :mod:`~olp_studio.clock`, :mod:`~olp_studio.jog`,
:mod:`~olp_studio.points`, :mod:`~olp_studio.panel`) is plain Python; every viser call is in
:mod:`~olp_studio.app`.
"""
