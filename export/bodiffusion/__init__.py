"""BoDiffusion for the browser: motion data, model, training, evaluation and export."""
