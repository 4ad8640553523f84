"""arcdrive controller service: control laws, trajectories, drive backends and identification."""
