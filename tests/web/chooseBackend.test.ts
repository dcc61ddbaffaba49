import { describe, expect, it } from 'vitest';
import { type AdapterLike, chooseBackend, softwareAdapter } from '../../web/lib/worker/chooseBackend';

const gpu = (adapter: AdapterLike | null) => ({ requestAdapter: async () => adapter });
// What headless Chromium on this machine reports (GPUAdapter.info, 2026-12-15).
const swiftshader: AdapterLike = { info: { vendor: 'google', architecture: 'swiftshader', device: '', description: '', isFallbackAdapter: true } };
const hardware: AdapterLike = { info: { vendor: 'nvidia', architecture: 'ampere', device: '', description: '' } };

describe('the automatic backend', () => {
  it('recognises software and fallback adapters, and not a hardware GPU', () => {
    expect(softwareAdapter(swiftshader)).toBe('swiftshader');
    expect(softwareAdapter({ info: { vendor: 'mesa', architecture: '', description: 'llvmpipe (LLVM 15.0.6, 256 bits)' } })).toMatch(/llvmpipe/);
    expect(softwareAdapter({ info: { vendor: 'microsoft', description: 'Microsoft Basic Render Driver' } })).toMatch(/Basic Render/);
    expect(softwareAdapter({ isFallbackAdapter: true })).toBe('a fallback adapter');
    expect(softwareAdapter(hardware)).toBeNull();
  });

  it('takes WASM on a software adapter and says why, WebGPU on a GPU', async () => {
    const soft = await chooseBackend('auto', gpu(swiftshader));
    expect(soft.backend).toBe('wasm');
    expect(soft.note).toMatch(/software.*swiftshader.*WASM/);
    expect((await chooseBackend('auto', gpu(hardware))).backend).toBe('webgpu');
    expect((await chooseBackend('auto', gpu(null))).backend).toBe('wasm');
    expect((await chooseBackend('auto', undefined)).backend).toBe('wasm');
  });

  it('keeps the switch: WebGPU asked for is WebGPU even in software, WASM is WASM', async () => {
    expect(await chooseBackend('webgpu', gpu(swiftshader))).toEqual({ backend: 'webgpu', note: 'WebGPU chosen' });
    expect((await chooseBackend('wasm', gpu(hardware))).backend).toBe('wasm');
  });

  it('says why WebGPU cannot run where it cannot, so that an app that asked for it alone is told', async () => {
    expect(await chooseBackend('webgpu', gpu(null))).toEqual({ backend: 'wasm', note: 'WebGPU has no adapter here: using WASM', unavailable: 'WebGPU has no adapter here' });
    expect((await chooseBackend('webgpu', { requestAdapter: () => Promise.reject(new Error('lost')) })).unavailable).toBe('WebGPU has no adapter here');
    expect((await chooseBackend('auto', undefined)).unavailable).toBe('WebGPU is unavailable (no navigator.gpu)');
    expect((await chooseBackend('auto', gpu(swiftshader))).unavailable).toBeUndefined();  // it can run, in software
  });
});
