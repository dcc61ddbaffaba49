// Sliding-window synthesis in TypeScript against Python's, through the same (deterministic) model.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as ort from 'onnxruntime-web';
import { describe, expect, it } from 'vitest';
import { mirrorCondition, type TrackingFrame } from '../../web/lib/kinematics/features';
import { fromRows } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import { MirrorAveraged } from '../../web/lib/model/MirrorAveraged';
import { checkSidecar, RegressionModel } from '../../web/lib/model/models';
import { DEFAULT_ONE_EURO, FIXTURE_ONE_EURO, OneEuroPoseFilter } from '../../web/lib/model/oneEuroFilter';
import { type PoseFrame, synthesizeLatest, synthesizeOffline, synthesizeOnline } from '../../web/lib/model/synthesis';
import features from '../fixtures/features.json';
import synthesis from '../fixtures/synthesis.json';
import sidecarJson from '../fixtures/tiny-regression.json';

ort.env.wasm.numThreads = 1;

const tracking: TrackingFrame[] = features.track_rot.map((rot, f) => ({
  rot: rot.map((m) => fromRows(m)) as TrackingFrame['rot'],
  pos: features.track_pos[f] as TrackingFrame['pos'],
}));

function worstDiff(poses: PoseFrame[], expected: { local_rot: number[][][][]; root_pos: number[][] }): number {
  let worst = 0;
  poses.forEach((p, f) => {
    p.rootPos.forEach((v, i) => { worst = Math.max(worst, Math.abs(v - expected.root_pos[f][i])); });
    p.localRot.forEach((m, j) => fromRows(expected.local_rot[f][j]).forEach((v, i) => { worst = Math.max(worst, Math.abs(v - m[i])); }));
  });
  return worst;
}

describe('synthesis', async () => {
  const bytes = readFileSync(join(__dirname, '../fixtures', synthesis.model));
  const session = await ort.InferenceSession.create(bytes, { executionProviders: ['wasm'] });
  const model = new RegressionModel(session, ort.Tensor, checkSidecar(sidecarJson));

  it('numbers every window\'s noise as Python does, for a model that reads its noise (fixedNoise) and one that does not', async () => {
    for (const [name, expected] of Object.entries(synthesis.noise_numbers)) {
      const asked: number[] = [];
      const recording = { window: model.window, fps: model.fps, fixedNoise: name.endsWith('_fixed'),
        predict: (cond: Float32Array, batch: number, frames: ArrayLike<number>) => {
          asked.push(...Array.from(frames));
          return model.predict(cond, batch);
        } };
      const clip = tracking.slice(0, expected.frames);
      if (name.startsWith('online')) await synthesizeOnline(recording, defaultSkeleton, clip, { batch: 8 });
      else await synthesizeOffline(recording, defaultSkeleton, clip);
      expect(asked, name).toEqual(expected.numbers);
    }
    expect(Object.keys(synthesis.noise_numbers).sort()).toEqual(['offline', 'offline_fixed', 'online', 'online_fixed']);
  });

  it('offline windows, blended, match Python', async () => {
    expect(worstDiff(await synthesizeOffline(model, defaultSkeleton, tracking), synthesis.modes.offline)).toBeLessThan(1e-4);
  });

  it('online windows match Python, batched or one frame at a time', async () => {
    const online = await synthesizeOnline(model, defaultSkeleton, tracking);
    expect(worstDiff(online, synthesis.modes.online)).toBeLessThan(1e-4);
    for (const f of [0, 5, 41]) {
      const latest = await synthesizeLatest(model, defaultSkeleton, tracking.slice(0, f + 1));
      expect(worstDiff([latest], { local_rot: [synthesis.modes.online.local_rot[f]], root_pos: [synthesis.modes.online.root_pos[f]] })).toBeLessThan(1e-4);
    }
  });

  it('mirror-averaged online windows match Python, batched or one frame at a time', async () => {
    const mirrored = new MirrorAveraged(model);
    const expected = synthesis.modes.online_mirror;
    expect(worstDiff(await synthesizeOnline(mirrored, defaultSkeleton, tracking), expected)).toBeLessThan(1e-4);
    expect(worstDiff(await synthesizeOnline(model, defaultSkeleton, tracking), expected)).toBeGreaterThan(1e-2);
    const latest = await synthesizeLatest(mirrored, defaultSkeleton, tracking.slice(0, 42));
    expect(worstDiff([latest], { local_rot: [expected.local_rot[41]], root_pos: [expected.root_pos[41]] })).toBeLessThan(1e-4);
  });

  it('mirror-averaged, each window goes beside its mirror image into the same call, with the same frame numbers', async () => {
    const calls: { cond: Float32Array; batch: number; frames: number[] }[] = [];
    const recording = { window: model.window, fps: model.fps, predict: (cond: Float32Array, batch: number, frames: ArrayLike<number>) => {
      calls.push({ cond: cond.slice(), batch, frames: Array.from(frames) });
      return model.predict(cond, batch);
    } };
    const w = model.window * 54;
    const cond = Float32Array.from({ length: 3 * w }, (_, i) => Math.sin(i));
    const frames = Array.from({ length: 3 * model.window }, (_, i) => i);
    await new MirrorAveraged(recording).predict(cond, 3, frames);
    expect(calls.map((c) => c.batch)).toEqual([6]);
    for (let b = 0; b < 3; b++) {
      const own = cond.subarray(b * w, (b + 1) * w);
      expect(Array.from(calls[0].cond.subarray(2 * b * w, (2 * b + 1) * w))).toEqual(Array.from(own));
      expect(Array.from(calls[0].cond.subarray((2 * b + 1) * w, (2 * b + 2) * w))).toEqual(Array.from(mirrorCondition(own)));
    }
    const perWindow = frames.slice(0, model.window);
    expect(calls[0].frames.slice(0, 2 * model.window)).toEqual([...perWindow, ...perWindow]);
  });

  it('online through the 1€ filter matches Python, batched or frame by frame with one filter', async () => {
    const expected = synthesis.modes.online_one_euro;
    expect(worstDiff(await synthesizeOnline(model, defaultSkeleton, tracking, { smoothing: FIXTURE_ONE_EURO }), expected)).toBeLessThan(1e-4);
    expect(worstDiff(await synthesizeOnline(model, defaultSkeleton, tracking), expected)).toBeGreaterThan(1e-3);  // it does smooth
    const smoother = new OneEuroPoseFilter(model.fps, FIXTURE_ONE_EURO);
    for (let f = 0; f < tracking.length; f++) {
      const latest = await synthesizeLatest(model, defaultSkeleton, tracking.slice(0, f + 1), f, { smoother });
      expect(worstDiff([latest], { local_rot: [expected.local_rot[f]], root_pos: [expected.root_pos[f]] })).toBeLessThan(1e-4);
    }
  });

  it('puts the head and wrists at their tracking as Python does, offline and live (with the 1€ filter)', async () => {
    expect(worstDiff(await synthesizeOffline(model, defaultSkeleton, tracking, { reach: true }), synthesis.modes.offline_reach)).toBeLessThan(1e-4);
    const expected = synthesis.modes.online_one_euro_reach;
    const smoother = new OneEuroPoseFilter(model.fps, FIXTURE_ONE_EURO);
    for (let f = 0; f < tracking.length; f++) {
      const latest = await synthesizeLatest(model, defaultSkeleton, tracking.slice(0, f + 1), f, { smoother, reach: true });
      expect(worstDiff([latest], { local_rot: [expected.local_rot[f]], root_pos: [expected.root_pos[f]] })).toBeLessThan(1e-4);
    }
  });
});

describe('1€ pose filter', () => {
  it('matches Python where frame numbers skip, repeat and go back', () => {
    const { fps, frames, input, output } = synthesis.one_euro;
    const filter = new OneEuroPoseFilter(fps, FIXTURE_ONE_EURO);
    frames.forEach((frame, i) => {
      const out = filter.step(input[i], frame);
      out.forEach((joint, j) => joint.forEach((v, c) => expect(Math.abs(v - output[i][j][c])).toBeLessThan(1e-8)));
    });
  });

  it('has the settings Python has: its defaults (OneEuro()) and the fixture\'s', () => {
    const camel = (s: object) => Object.fromEntries(Object.entries(s).map(([k, v]) => [k.replace(/_(.)/g, (_, c) => c.toUpperCase()), v]));
    expect(DEFAULT_ONE_EURO).toEqual(camel(synthesis.one_euro.defaults));
    expect(FIXTURE_ONE_EURO).toEqual(camel(synthesis.one_euro.settings));
  });

  it('refuses settings that are no filter', () => {
    expect(() => new OneEuroPoseFilter(30, { ...DEFAULT_ONE_EURO, minCutoff: 0 })).toThrow(/1€ filter/);
    expect(() => new OneEuroPoseFilter(30, { ...DEFAULT_ONE_EURO, beta: -1 })).toThrow(/1€ filter/);
  });
});
