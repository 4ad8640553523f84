"""The one place where the twin and the controller meet: in-process closed loops, the paper's
experiments, benchmarks and the demo. Nothing else in arcdrive imports both."""
