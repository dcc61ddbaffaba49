"""Stage 4, what the browser reads: a checkpoint exported to ONNX with its JSON sidecar
(`export_onnx`), its int8 variant for WASM (`quantize`), the demo recordings (`recording`) and the
shared test vectors that keep the TypeScript twins equal to Python (`fixtures`). Imports `core`,
`data`, `model` and `synthesis`."""
