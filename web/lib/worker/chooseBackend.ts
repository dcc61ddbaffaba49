/**
 * Which backend the worker runs on. 'auto' takes WebGPU only on a real GPU: browsers without one
 * (and headless Chromium) offer WebGPU on a software rasteriser, ~80× slower than WASM there.
 */
import type { Backend } from './protocol';

/** What the page reads from a WebGPU adapter (`GPUAdapter.info`, older `isFallbackAdapter`). */
export interface AdapterLike {
  info?: { vendor?: string; architecture?: string; device?: string; description?: string; isFallbackAdapter?: boolean };
  isFallbackAdapter?: boolean;
}
export interface GpuLike { requestAdapter(): Promise<AdapterLike | null> }

// Software implementations of WebGPU (Chromium's SwiftShader, Mesa's llvmpipe/lavapipe, Windows' WARP).
const SOFTWARE = /swiftshader|llvmpipe|lavapipe|softpipe|\bwarp\b|basic render|software/i;

/** The software adapter's name, or null for a hardware GPU. */
export function softwareAdapter(adapter: AdapterLike): string | null {
  const info = adapter.info ?? {};
  const named = [info.architecture, info.description, info.device, info.vendor].find((s) => s && SOFTWARE.test(s));
  if (named) return named;
  return info.isFallbackAdapter || adapter.isFallbackAdapter ? 'a fallback adapter' : null;
}

/** `unavailable`: why WebGPU cannot run here, where it cannot (an app that asked for it alone is told so). */
export async function chooseBackend(requested: Backend | 'auto', gpu: GpuLike | undefined): Promise<{ backend: Backend; note: string; unavailable?: string }> {
  if (requested === 'wasm') return { backend: 'wasm', note: 'WASM chosen' };
  const adapter = gpu ? await gpu.requestAdapter().catch(() => null) : null;
  if (!adapter) {
    const unavailable = gpu ? 'WebGPU has no adapter here' : 'WebGPU is unavailable (no navigator.gpu)';
    return { backend: 'wasm', note: `${unavailable}: using WASM`, unavailable };
  }
  if (requested === 'webgpu') return { backend: 'webgpu', note: 'WebGPU chosen' };
  const software = softwareAdapter(adapter);
  if (software) return { backend: 'wasm', note: `WebGPU runs in software here (${software}): using WASM` };
  return { backend: 'webgpu', note: 'WebGPU available: using it' };
}
