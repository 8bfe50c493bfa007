"""The ``check`` stage: reachability, simulated motion and collisions (``kinematic``)."""
