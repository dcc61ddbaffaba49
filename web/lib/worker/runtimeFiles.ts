/**
 * onnxruntime-web's runtime files, by name (the threaded asyncify build that onnxruntime-web/webgpu
 * loads on both backends), and where a `Runtime` says they are.
 */
import type { Runtime } from './protocol';

export const ORT_FILES = ['ort-wasm-simd-threaded.asyncify.mjs', 'ort-wasm-simd-threaded.asyncify.wasm'] as const;

/** The two files' URLs: in the folder `runtime` names (ending in '/'), or as it names each. */
export function runtimeFiles(runtime: Runtime): { mjs: string; wasm: string } {
  if (typeof runtime !== 'string') return runtime;
  return { mjs: runtime + ORT_FILES[0], wasm: runtime + ORT_FILES[1] };
}
