"""Stage 5, measuring: the field's metrics (`metrics`), a model on every clip of a mocap folder
(`evaluate`), the model card's generated sections (`model_card`) and onnxruntime speed of exported
models (`bench`). It measures what the other stages make, the exported ONNX models included, so it
may import every stage."""
