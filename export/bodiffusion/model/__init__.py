"""Stage 2, the model and its training: the DiT denoiser (`dit`), the Gaussian diffusion apart from
the network (`diffusion`, as improved-diffusion and DiT keep it), the regression baseline on the
same backbone (`regression`), the counter-based frame noise shared with TypeScript (`noise`), the
geometric losses on x̂0 (`pose_losses`) and the training loop with its checkpoints (`train`).
Imports `core` and `data` (the window cache)."""
