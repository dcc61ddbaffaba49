"""Stage 3, synthesis: from 3-point tracking of any length to a full-body motion. Predictors and
the sliding windows, offline blended and online causal (`inference`), the 1€ filter on streamed
poses (`smoothing`) and the tracked head and wrists put back by two-bone IK (`reach`); each has a
TypeScript twin in web/lib. Imports `core` and `model`."""
