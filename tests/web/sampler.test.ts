// The TypeScript DDIM loop through onnxruntime-web (WASM, under Node) against the Python sampler.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as ort from 'onnxruntime-web';
import { describe, expect, it } from 'vitest';
import sampler from '../fixtures/sampler.json';
import sidecar from '../fixtures/tiny-denoiser.json';
import { ddimSample, ddimTimesteps } from '../../web/src/model/ddim';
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
});
