// The TypeScript DDIM loop through onnxruntime-web (WASM, under Node) against the Python sampler.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as ort from 'onnxruntime-web';
import { describe, expect, it } from 'vitest';
import sampler from '../fixtures/sampler.json';
import sidecar from '../fixtures/tiny-denoiser.json';
import { ddimSample, ddimTimesteps } from '../../web/src/model/ddim';
import { checkSidecar, DiffusionModel } from '../../web/src/model/models';
import { onnxDenoiser } from '../../web/src/model/onnxDenoiser';

ort.env.wasm.numThreads = 1;

describe('DDIM sampler', () => {
  it('respaces timesteps exactly as Python does', () => {
    for (const [n, ts] of Object.entries(sampler.timesteps)) expect(ddimTimesteps(Number(n), 1000)).toEqual(ts);
    expect(() => ddimTimesteps(0, 1000)).toThrow(/DDIM steps/);
  });

  it('matches the Python sampler through the same ONNX model, for the same noise', async () => {
    const bytes = readFileSync(join(__dirname, '../fixtures', sampler.model));
    const session = await ort.InferenceSession.create(bytes, { executionProviders: ['wasm'] });
    const denoise = onnxDenoiser(session, ort.Tensor, sidecar.window);
    const cond = Float32Array.from(sampler.condition.flat());
    for (const c of sampler.cases) {
      const out = await ddimSample(denoise, sidecar.diffusion, cond, 1, {
        steps: c.steps, eta: c.eta, noise: Float32Array.from(sampler.noise.flat()),
        stepNoise: (k) => Float32Array.from(sampler.step_noise[k].flat()),
      });
      const expected = c.output.flat();
      let worst = 0;
      out.forEach((v, i) => { worst = Math.max(worst, Math.abs(v - expected[i])); });
      expect(worst).toBeLessThan(1e-4);
    }
  }, 60_000);

  it('refuses a model description without the motion standardisation', () => {
    const without = { ...sidecar, diffusion: { ...sidecar.diffusion, data_std: sidecar.diffusion.data_std.slice(1) } };
    expect(() => checkSidecar(without)).toThrow(/standardisation needs 132 means and 132 positive deviations/);
    const zero = { ...sidecar, diffusion: { ...sidecar.diffusion, data_std: sidecar.diffusion.data_std.map(() => 0) } };
    expect(() => checkSidecar(zero)).toThrow(/positive deviations/);
    const noClip = { ...sidecar, diffusion: { ...sidecar.diffusion, clip_x0_deviations: undefined } };
    expect(() => checkSidecar(noClip)).toThrow(/x̂0 clip must be a positive number of deviations/);
    expect(checkSidecar(sidecar).diffusion?.data_mean).toHaveLength(132);
  });

  it('samples a stream\'s windows from one noise, and other windows from their own', async () => {
    const bytes = readFileSync(join(__dirname, '../fixtures', sampler.model));
    const session = await ort.InferenceSession.create(bytes, { executionProviders: ['wasm'] });
    const model = new DiffusionModel(session, ort.Tensor, checkSidecar(sidecar), 3);
    model.steps = 3;
    model.eta = 0.5;
    const one = Float32Array.from(sampler.condition.flat());
    const cond = new Float32Array(2 * one.length);
    cond.set(one);
    cond.set(one, one.length);
    const half = (out: Float32Array) => [out.subarray(0, out.length / 2), out.subarray(out.length / 2)];
    const worst = (a: Float32Array, b: Float32Array) => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i])), 0);
    const [a, b] = half(await model.predict(cond, 2));
    expect(worst(a, b)).toBeGreaterThan(1e-3);
    const [c, d] = half(await model.predict(cond, 2, true));
    expect(worst(c, d)).toBeLessThan(1e-6);
    const [e] = half(await model.predict(cond, 2, true));  // the next call of the stream: the same noise again
    expect(worst(c, e)).toBeLessThan(1e-6);
  });
});
