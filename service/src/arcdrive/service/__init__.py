"""arcdrive controller service: control laws, trajectories, the timed loop and drive backends."""
