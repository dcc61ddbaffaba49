"""BoDiffusion for the browser: motion data, model, training, synthesis, evaluation and export.

The package is in stages, in pipeline order; each imports only itself and the stages before it
(tests/python/test_layout.py checks it):

- `core`: rotations, the one 22-joint skeleton (offsets in skeleton.json here, at the root, which
  the browser imports too) and the 3-point features; the base every stage may import;
- `data`: mocap readers, skeleton kinds, retargeting, resampling, the clip catalog and split, the
  window cache, the data checks;
- `model`: the DiT denoiser, the diffusion math, the regression baseline, frame noise, pose losses,
  training;
- `synthesis`: predictors and sliding windows, the 1€ filter, IK on the arms;
- `browser`: what the page reads: ONNX export and sidecar, the int8 variant, recordings, the shared
  test vectors;
- `evaluation`: metrics, evaluation over a mocap folder, the model card, benchmarks.

`cli` (the `bodiffusion` command, also `python -m bodiffusion`) sits above them all.
"""
