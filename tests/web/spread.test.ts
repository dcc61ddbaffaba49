// The spread view's pure parts: per-joint spread of K poses, the throttle, and every sample's pose of the newest frame.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as ort from 'onnxruntime-web';
import { describe, expect, it } from 'vitest';
import type { TrackingFrame } from '../../web/lib/kinematics/features';
import { apply, axisRotation, fromRows, identity } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton, HEAD, NUM_JOINTS } from '../../web/lib/kinematics/skeleton';
import { checkSidecar, DiffusionModel } from '../../web/lib/model/models';
import { type PoseFrame, sampleLatest, synthesizeLatest } from '../../web/lib/model/synthesis';
import { jointSpread, LEGS, spreadByPart } from '../../web/src/app/spreadMetrics';
import { Throttle } from '../../web/src/app/Throttle';
import features from '../fixtures/features.json';
import sampler from '../fixtures/sampler.json';
import sidecar from '../fixtures/tiny-denoiser.json';

ort.env.wasm.numThreads = 1;

const standing = (): PoseFrame => ({ localRot: Array.from({ length: NUM_JOINTS }, identity), rootPos: [0.3, 0.9, -1] });
const LEFT_KNEE = 4, LEFT_ANKLE = 7, LEFT_FOOT = 10;

describe('per-joint spread', () => {
  it('is half the distance between two samples, and only below the joint that differs', () => {
    const bent = standing();
    bent.localRot[LEFT_KNEE] = axisRotation('X', Math.PI);  // the shin turned up: the ankle and foot move
    const spread = jointSpread(defaultSkeleton, [standing(), bent]);
    const [ankle, foot] = [LEFT_ANKLE, LEFT_FOOT].map((j) => defaultSkeleton.offsets[j]);
    const below = ankle.map((v, i) => v + foot[i]);
    const moved = (v: number[]) => Math.hypot(...v.map((x, i) => x - apply(axisRotation('X', Math.PI), v)[i])) / 2;
    expect(spread[LEFT_ANKLE]).toBeCloseTo(moved(ankle), 12);
    expect(spread[LEFT_FOOT]).toBeCloseTo(moved(below), 12);
    spread.forEach((s, j) => { if (j !== LEFT_ANKLE && j !== LEFT_FOOT) expect(s).toBe(0); });
  });

  it('is the norm of the per-coordinate standard deviation (over the samples, population)', () => {
    const shifted = (x: number, y: number) => ({ ...standing(), rootPos: [x, y, 0] as PoseFrame['rootPos'] });
    // x: 0, 0.3, 0 (σ² = 0.02), y: 0, 0, 0.3 (σ² = 0.02): every joint moves alike.
    const spread = jointSpread(defaultSkeleton, [shifted(0, 0), shifted(0.3, 0), shifted(0, 0.3)]);
    spread.forEach((s) => expect(s).toBeCloseTo(Math.sqrt(0.04), 12));
  });

  it('is 0 where the samples coincide, and needs two of them', () => {
    expect(jointSpread(defaultSkeleton, [standing(), standing(), standing(), standing()])).toEqual(Array(NUM_JOINTS).fill(0));
    expect(() => jointSpread(defaultSkeleton, [standing()])).toThrow(/at least 2 samples/);
  });

  it('averages the legs (hips, knees, ankles, feet) and the rest of the body apart', () => {
    const perJoint = Array.from({ length: NUM_JOINTS }, (_, j) => (LEGS.includes(j) ? 0.09 : 0.04));
    const { legs, upper } = spreadByPart(perJoint);
    expect(legs).toBeCloseTo(0.09, 12);
    expect(upper).toBeCloseTo(0.04, 12);
  });
});

describe('the spread view\'s throttle', () => {
  const deferred = () => {
    let resolve!: () => void;
    const promise = new Promise<void>((r) => { resolve = r; });
    return { promise, resolve };
  };
  const settle = () => new Promise((r) => setTimeout(r, 0));

  it('runs one task at a time, at most once every interval from start to start', async () => {
    const throttle = new Throttle(1000);
    const first = deferred();
    let started = 0;
    const task = (d: { promise: Promise<void> }) => () => { started++; return d.promise; };
    expect(throttle.run(0, task(first))).toBe(true);
    expect(throttle.run(10, task(first))).toBe(false);  // in flight
    first.resolve();
    await settle();
    expect(throttle.run(999, task(first))).toBe(false);  // done, but not due
    const slow = deferred();
    expect(throttle.run(1000, task(slow))).toBe(true);
    expect(throttle.run(2500, task(slow))).toBe(false);  // due, but the slow one is still in flight
    slow.resolve();
    await settle();
    expect(throttle.run(2501, task(deferred()))).toBe(true);  // the moment it is done
    expect(started).toBe(3);
  });
});

describe('every sample\'s pose of the newest frame', () => {
  const tracking: TrackingFrame[] = features.track_rot.map((rot, f) => ({
    rot: rot.map((m) => fromRows(m)) as TrackingFrame['rot'],
    pos: features.track_pos[f] as TrackingFrame['pos'],
  }));

  it('gives K poses, the first the one-sample pose of synthesizeLatest, spread everywhere but at the tracked head', async () => {
    const session = await ort.InferenceSession.create(readFileSync(join(__dirname, '../fixtures', sampler.model)), { executionProviders: ['wasm'] });
    const model = new DiffusionModel(session, ort.Tensor, checkSidecar(sidecar), 3);
    model.steps = 3;
    const f = 30;
    const recent = tracking.slice(Math.max(0, f - 41), f + 1);
    model.samples = 4;
    const poses = await sampleLatest(model, defaultSkeleton, recent, f);
    expect(poses.length).toBe(4);
    model.samples = 1;  // sample 0 alone: the same noise (the frame numbers'), the same window
    const alone = await synthesizeLatest(model, defaultSkeleton, recent, f);
    const worst = alone.localRot.reduce((m, r, j) => Math.max(m, ...Array.from(r, (v, i) => Math.abs(v - poses[0].localRot[j][i]))), 0);
    expect(worst).toBeLessThan(1e-5);
    const spread = jointSpread(defaultSkeleton, poses);
    expect(spread[HEAD]).toBeLessThan(1e-9);  // each sample's pelvis hangs under the tracked head
    expect(spreadByPart(spread).legs).toBeGreaterThan(1e-3);
  }, 60_000);
});
