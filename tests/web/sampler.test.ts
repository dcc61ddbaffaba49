// The TypeScript DDIM loop through onnxruntime-web (WASM, under Node) against the Python sampler.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as ort from 'onnxruntime-web';
import { describe, expect, it } from 'vitest';
import type { TrackingFrame } from '../../web/lib/kinematics/features';
import { fromRows } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import { ddimSample, ddimTimesteps, type Prediction } from '../../web/lib/model/ddim';
import { frameNoise } from '../../web/lib/model/frameNoise';
import { checkSidecar, DiffusionModel } from '../../web/lib/model/models';
import { onnxDenoiser } from '../../web/lib/model/onnxDenoiser';
import { synthesizeLatest, synthesizeOnline } from '../../web/lib/model/synthesis';
import features from '../fixtures/features.json';
import sampler from '../fixtures/sampler.json';
import sidecar from '../fixtures/tiny-denoiser.json';

ort.env.wasm.numThreads = 1;

const tracking: TrackingFrame[] = features.track_rot.map((rot, f) => ({
  rot: rot.map((m) => fromRows(m)) as TrackingFrame['rot'],
  pos: features.track_pos[f] as TrackingFrame['pos'],
}));

describe('DDIM sampler', () => {
  it('respaces timesteps exactly as Python does', () => {
    for (const [n, ts] of Object.entries(sampler.timesteps)) expect(ddimTimesteps(Number(n), 1000)).toEqual(ts);
    expect(() => ddimTimesteps(0, 1000)).toThrow(/DDIM steps/);
  });

  it('matches the Python sampler through the same ONNX model, for the same noise, as an ε-, an x̂0- and an edm-model', async () => {
    const bytes = readFileSync(join(__dirname, '../fixtures', sampler.model));
    const session = await ort.InferenceSession.create(bytes, { executionProviders: ['wasm'] });
    const denoise = onnxDenoiser(session, ort.Tensor, sidecar.window);
    const cond = Float32Array.from(sampler.condition.flat());
    for (const c of sampler.cases) {
      const schedule = { ...sidecar.diffusion, prediction: c.prediction as Prediction };
      const out = await ddimSample(denoise, schedule, cond, 1, {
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
    expect(() => checkSidecar(noClip)).toThrow(/x̂0 clip must be a positive number of deviations, or null for none/);
    // An x̂0-model is sampled unclipped (its sidecar says null).
    expect(checkSidecar({ ...sidecar, diffusion: { ...sidecar.diffusion, clip_x0_deviations: null } }).diffusion?.clip_x0_deviations).toBeNull();
    const badPrediction = { ...sidecar, diffusion: { ...sidecar.diffusion, prediction: 'v' } };
    expect(() => checkSidecar(badPrediction)).toThrow(/prediction must be epsilon or x0 or edm, got "v"/);
    const badSamples = { ...sidecar, diffusion: { ...sidecar.diffusion, default_samples: 0.5 } };
    expect(() => checkSidecar(badSamples)).toThrow(/default_samples must be a whole number ≥ 1, got 0.5/);
    expect(checkSidecar(sidecar).diffusion?.data_mean).toHaveLength(132);
    for (const elsewhere of ['../secret.onnx', 'https://example.com/m.onnx', 'model.bin', 3])
      expect(() => checkSidecar({ ...sidecar, wasm_variant: elsewhere })).toThrow(/wasm_variant must name an .onnx file beside it/);
    expect(checkSidecar({ ...sidecar, wasm_variant: 'bodiffusion.int8.onnx' }).wasm_variant).toBe('bodiffusion.int8.onnx');
  });

  it('gives every numbered frame its own noise, the same in every window that holds it', () => {
    const [a, b] = frameNoise(3, [0, 1, 2, 3, 1, 2, 3, 4], 2);  // two windows of 4 frames, one frame apart
    const frame = (z: Float32Array, window: number, i: number) => Array.from(z.subarray((window * 4 + i) * 132, (window * 4 + i + 1) * 132));
    for (const z of [a, b]) for (let i = 0; i < 3; i++) expect(frame(z, 1, i)).toEqual(frame(z, 0, i + 1));
    expect(frame(a, 0, 1)).not.toEqual(frame(a, 0, 0));
    expect(frame(a, 0, 0)).not.toEqual(frame(b, 0, 0));  // the step draws differ from x_T
    expect(frameNoise(4, [0], 1)[0]).not.toEqual(frameNoise(3, [0], 1)[0]);
    expect(frameNoise(3, [0], 1, 1)[0]).not.toEqual(frameNoise(3, [0], 1)[0]);  // another sample, another draw
  });

  it('draws the same frame noise as Python', () => {
    const fx = sampler.frame_noise;
    // Windows of one frame each: draw d of frame f is values[d][f].
    const ours = frameNoise(fx.seed, fx.frames, fx.draws, fx.sample);
    const expected = fx.values.map((draw) => draw.flat());
    const worst = ours.reduce((m, z, d) => z.reduce((w, v, i) => Math.max(w, Math.abs(v - expected[d][i])), m), 0);
    expect(worst).toBeLessThan(1e-8);  // the fixture's 9-decimal rounding: the same float32 values
  });

  it('draws standard normal frame noise', () => {
    const [z] = frameNoise(0, Array.from({ length: 200 }, (_, i) => i - 100), 1);
    const mean = z.reduce((a, b) => a + b, 0) / z.length;
    const variance = z.reduce((a, b) => a + (b - mean) ** 2, 0) / z.length;
    expect(Math.abs(mean)).toBeLessThan(0.02);
    expect(Math.abs(variance - 1)).toBeLessThan(0.03);
  });

  /** The frame numbers of windows of the fixture's length whose first frames are `starts`. */
  const numbers = (starts: number[]) => starts.flatMap((s) => Array.from({ length: sidecar.window }, (_, i) => s + i));

  it('samples a window from its frames\' noise: online, batched or one frame at a time, alike', async () => {
    const bytes = readFileSync(join(__dirname, '../fixtures', sampler.model));
    const session = await ort.InferenceSession.create(bytes, { executionProviders: ['wasm'] });
    const model = new DiffusionModel(session, ort.Tensor, checkSidecar(sidecar), 3);
    expect(model.samples).toBe(sidecar.diffusion.default_samples);
    model.steps = 3;
    model.eta = 0.5;
    model.samples = 1;
    const one = Float32Array.from(sampler.condition.flat());
    const cond = new Float32Array(2 * one.length);
    cond.set(one);
    cond.set(one, one.length);
    const half = (out: Float32Array) => [out.subarray(0, out.length / 2), out.subarray(out.length / 2)];
    const worst = (a: Float32Array, b: Float32Array) => a.reduce((m, v, i) => Math.max(m, Math.abs(v - b[i])), 0);
    const [a, b] = half(await model.predict(cond, 2, numbers([5, 46])));
    expect(worst(a, b)).toBeGreaterThan(1e-3);
    const [c, d] = half(await model.predict(cond, 2, numbers([5, 5])));
    expect(worst(c, d)).toBeLessThan(1e-6);
    expect(worst(a, c)).toBeLessThan(1e-6);
    await expect(model.predict(cond, 2, numbers([5]))).rejects.toThrow(/2 windows need 82 frame numbers, got 41/);
    // The mean of samples: sample s is DDIM from frameNoise(seed, the window's frame numbers, draws, s).
    model.samples = 3;
    const [mean] = half(await model.predict(cond, 2, numbers([5, 46])));
    const denoise = onnxDenoiser(session, ort.Tensor, sidecar.window);
    const alone = await Promise.all([0, 1, 2].map((s) => {
      const z = frameNoise(3, numbers([5]), 4, s);
      return ddimSample(denoise, checkSidecar(sidecar).diffusion!, one, 1, { steps: 3, eta: 0.5, noise: z[0], stepNoise: (k) => z[k + 1] });
    }));
    expect(worst(alone[0], a)).toBeLessThan(1e-5);
    expect(worst(alone[1], alone[0])).toBeGreaterThan(1e-3);
    expect(worst(mean, alone[0].map((v, i) => (v + alone[1][i] + alone[2][i]) / 3))).toBeLessThan(1e-5);
    model.samples = 0;
    await expect(model.predict(cond, 2, numbers([5, 46]))).rejects.toThrow(/samples must be a whole number ≥ 1/);
    // A model that reads its noise says so (synthesis.ts then numbers its windows' frames alike).
    expect(model.fixedNoise).toBe(false);
    expect(new DiffusionModel(session, ort.Tensor, checkSidecar({ ...sidecar, diffusion: { ...sidecar.diffusion, fixed_noise: true } })).fixedNoise).toBe(true);
    expect(() => checkSidecar({ ...sidecar, diffusion: { ...sidecar.diffusion, fixed_noise: 'yes' } }))
      .toThrow(/fixed_noise must be true or false, got "yes"/);
    model.samples = 1;  // the streams below: one sample each
    const online = await synthesizeOnline(model, defaultSkeleton, tracking);
    for (const f of [0, 20, 41]) {
      const latest = await synthesizeLatest(model, defaultSkeleton, tracking.slice(Math.max(0, f - 41), f + 1), f);
      expect(latest.localRot.flatMap((m) => Array.from(m))).toEqual(online[f].localRot.flatMap((m) => Array.from(m)));
    }
  }, 60_000);
});
