"""Motion: trapezoidal joint and linear interpolation every 5 ms, sampled every 16 ms
(seed 1 §3). The same code runs in the checker and inside the controller emulator."""
