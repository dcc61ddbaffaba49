// Recordings at any rate (issue 15 §2): the page resamples each to the model's 30 Hz before it
// synthesises, compares with the ghost and exports, so 60 and 90 Hz copies of a 30 Hz demo
// recording give its poses at the same instants, through the shipped model.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import * as ort from 'onnxruntime-web';
import { describe, expect, it } from 'vitest';
import type { TrackingFrame } from '../../web/lib/kinematics/features';
import { type Mat3, matrixToAxisAngle, multiply, quatSlerp, transpose } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import { checkSidecar, DiffusionModel } from '../../web/lib/model/models';
import { type PoseFrame, synthesizeOffline } from '../../web/lib/model/synthesis';
import { writeBvh } from '../../web/src/export/bvh';
import { parseRecording } from '../../web/src/recording/recording';
import { MODEL_FPS, resampleRecording } from '../../web/src/recording/resample';

ort.env.wasm.numThreads = 1;
const walkText = readFileSync(join(__dirname, '../../public/recordings/walk.json'), 'utf8');
const sidecar = checkSidecar(JSON.parse(readFileSync(join(__dirname, '../../public/models/bodiffusion.json'), 'utf8')));

type Vec = number[];
/** The 30 Hz recording's JSON at `fps`, sampled from it as the page would (lerp, slerp), its own numbers kept where the instants meet. */
function copyAt(fps: number): string {
  const data = JSON.parse(walkText);
  const up = <T>(list: T[], mix: (a: T, b: T, u: number) => T): T[] => Array.from({ length: Math.floor(((list.length - 1) * fps) / 30) + 1 }, (_, f) => {
    const t = (f * 30) / fps;  // in 30 Hz frames; a whole number exactly where the instants meet
    const i = Math.floor(t);
    return t === i ? list[i] : mix(list[i], list[i + 1], t - i);
  });
  const lerp = (a: Vec, b: Vec, u: number) => a.map((v, c) => v + (b[c] - v) * u);
  for (const joint of Object.values(data.tracking) as { pos: Vec[]; quat: Vec[] }[]) {
    joint.pos = up(joint.pos, lerp);
    joint.quat = up(joint.quat, quatSlerp);
  }
  const gt = data.ground_truth;
  gt.root_pos = up(gt.root_pos, lerp);
  gt.local_quat = up(gt.local_quat as Vec[][], (a, b, u) => a.map((q, j) => quatSlerp(q, b[j], u)));
  return JSON.stringify({ ...data, fps, frames: gt.root_pos.length });
}

/** What the page does with a file: read it, then resample it to the model's rate. */
const prepare = (text: string) => resampleRecording(parseRecording(text), MODEL_FPS);

const angle = (a: Mat3, b: Mat3) => Math.hypot(...matrixToAxisAngle(multiply(transpose(a), b)));
const distance = (a: Vec, b: Vec) => Math.hypot(...a.map((v, c) => v - b[c]));
/** Worst difference between two runs of tracking: position (m) and rotation (rad). */
function trackingDiff(a: TrackingFrame[], b: TrackingFrame[]) {
  let [pos, rot] = [0, 0];
  a.forEach((f, i) => f.pos.forEach((p, k) => {
    pos = Math.max(pos, distance(p, b[i].pos[k]));
    rot = Math.max(rot, angle(f.rot[k], b[i].rot[k]));
  }));
  return { pos, rot };
}
/** Worst distance (m) between the same joints of two runs of poses, after forward kinematics. */
function jointDiff(a: PoseFrame[], b: PoseFrame[]): number {
  const fk = (p: PoseFrame) => defaultSkeleton.forwardKinematics(p.localRot, p.rootPos).globalPos;
  return Math.max(...a.map((p, i) => { const [pa, pb] = [fk(p), fk(b[i])]; return Math.max(...pa.map((j, n) => distance(j, pb[n]))); }));
}

describe('recordings at any rate', async () => {
  const session = await ort.InferenceSession.create(readFileSync(join(__dirname, '../../public/models/bodiffusion.onnx')), { executionProviders: ['wasm'] });
  const model = new DiffusionModel(session, ort.Tensor, sidecar);
  const synthesise = (tracking: TrackingFrame[]) => synthesizeOffline(model, defaultSkeleton, tracking, { reach: true });
  const walk = prepare(walkText);
  const walkPoses = await synthesise(walk.tracking);

  it('the page resamples to the rate of the shipped models', () => {
    expect(sidecar.fps).toBe(MODEL_FPS);
    expect(walk).toEqual(parseRecording(walkText));  // at that rate already: as read
  });

  for (const fps of [60, 90]) {
    it(`a ${fps} Hz copy gives the 30 Hz recording's model input, ghost, poses and BVH`, async () => {
      const read = parseRecording(copyAt(fps));
      expect([read.fps, read.frames]).toEqual([fps, 85 * (fps / 30) + 1]);
      const copy = resampleRecording(read, MODEL_FPS);
      // The same frames at the same instants: the page's clock shows frame floor(t · 30) of both.
      expect([copy.fps, copy.frames]).toEqual([walk.fps, walk.frames]);
      // The copy holds the original's numbers at every 30 Hz instant, so only float64 rounding may
      // differ (index arithmetic, quaternion ↔ matrix; ~1e-15), where a frame taken at the wrong
      // instant would be off by its motion over 1/90 s (millimetres).
      const input = trackingDiff(copy.tracking, walk.tracking);
      expect(input.pos).toBeLessThan(1e-9);
      expect(input.rot).toBeLessThan(1e-9);
      const ghost = (r: typeof walk) => r.groundTruth!.localRot.map((localRot, f) => ({ localRot, rootPos: r.groundTruth!.rootPos[f] }));
      expect(jointDiff(ghost(copy), ghost(walk))).toBeLessThan(1e-9);
      // The model's float32 input may at most flip an ulp (6e-8 relative): the same body to 0.01 mm.
      const poses = await synthesise(copy.tracking);
      expect(jointDiff(poses, walkPoses)).toBeLessThan(1e-5);
      expect(writeBvh(defaultSkeleton, poses, copy.fps)).toMatch(/Frames: 86\nFrame Time: 0\.03333333/);
      if (fps === 60) {  // as the page was before: the copy's own frames taken for 30 Hz ones (motion at twice its speed)
        const raw = await synthesise(read.tracking);
        expect(jointDiff(raw.filter((_, f) => f % 2 === 0), walkPoses)).toBeGreaterThan(0.05);
      }
    });
  }

  it('a 72 Hz copy (a headset rate, no multiple of 30) is interpolated, within the corner the copy cuts', () => {
    const copy = prepare(copyAt(72));
    expect(copy.frames).toBe(walk.frames);
    // At a 30 Hz instant the copy's two samples around it lie on either side of the original's
    // corner there, a and b seconds away (a + b = h = 1/72 s): their chord misses the corner by
    // ab/h · |Δv| ≤ h/4 · |Δv|, Δv the change of velocity there, 30 · (x[k+1] − 2 x[k] + x[k−1]);
    // for rotations the same with angular velocities (to first order in the frame's small turns).
    const cut = (30 / 72) / 4;  // h/4 · 30, per unit of second difference
    const turn = (a: Mat3, b: Mat3) => matrixToAxisAngle(multiply(transpose(a), b));
    for (let k = 1; k < walk.frames - 1; k++) {
      const [prev, now, next] = [walk.tracking[k - 1], walk.tracking[k], walk.tracking[k + 1]];
      for (let j = 0; j < 3; j++) {
        const bend = distance(now.pos[j].map((v, c) => next.pos[j][c] - 2 * v + prev.pos[j][c]), [0, 0, 0]);
        expect(distance(copy.tracking[k].pos[j], now.pos[j])).toBeLessThanOrEqual(cut * bend + 1e-12);
        const turnBend = distance(turn(now.rot[j], next.rot[j]), turn(prev.rot[j], now.rot[j]));
        expect(angle(copy.tracking[k].rot[j], now.rot[j])).toBeLessThanOrEqual(1.01 * cut * turnBend + 1e-9);
      }
    }
  });
});
