/**
 * Tracking of any length → full-body motion, window by window: the TypeScript twin of
 * export/bodiffusion/synthesis/inference.py. The first tracking frame is repeated W times in front, so that
 * every frame has a full window (and a previous frame for velocities).
 * - offline: windows every 20 frames plus one ending at the last, blended with tent weights;
 * - online (causal): the window ending at each frame gives that frame, optionally through the 1€
 *   filter (oneEuroFilter.ts), the pelvis then hung under the tracked head as always; for the
 *   spread view, every sample's pose of that frame apart (sampleLatest).
 * Either can put the head and wrists at their tracking last (kinematics/reach.ts).
 * The foot-contact estimates the foot stage plants feet with (kinematics/feet.ts) come from the causal
 * window ending at each frame, padded as online windows are, offline too: the stage runs frame by
 * frame and must not see a frame's future (contactsPerFrame, latestContact; inference.py's contact_estimates).
 * The diffusion model's noise belongs to frame numbers (export/bodiffusion/synthesis/inference.py says why):
 * online, frames are numbered from the first tracking frame (the padding gets −W … −1), so that
 * windows one frame apart share their noise where they overlap; offline, every window gets frame
 * numbers of its own, and the blend averages independent samples. A model that reads its noise (an
 * edm-model, its sidecar's fixed_noise: `fixedNoise`) gets one draw for every window: online each window's
 * frames numbered 0 … W − 1, offline (where every frame of a window is drawn) all of them frame 0's noise.
 */
import { condition, type CanonicalFrame, type TrackingFrame } from '../kinematics/features';
import { type Mat3, type Vec3, matrixTo6d, multiply, sixdToMatrix, transpose } from '../kinematics/rotations';
import { reachTracking } from '../kinematics/reach';
import { NUM_JOINTS, type Skeleton } from '../kinematics/skeleton';
import { POSE_DIM } from './ddim';
import { type OneEuro, OneEuroPoseFilter } from './oneEuroFilter';

export const OFFLINE_STRIDE = 20;
const COND_DIM = 54;

/** Conditions (B · W · 54) → motions (B · W · 132): 6D local rotations, the root's canonical. */
export interface MotionModel {
  readonly window: number;
  readonly fps: number;
  /** The model reads its noise: one draw for every window (models.ts, the sidecar's fixed_noise). */
  readonly fixedNoise?: boolean;
  /** Motions for `batch` windows whose frames are numbered `frames` (B · W: each window's in turn). */
  predict(cond: Float32Array, batch: number, frames: ArrayLike<number>): Promise<Float32Array>;
}

/** The frame numbers of windows whose first frames are numbered `starts`, or for a model that reads its
 * noise, one draw for every window: online frames 0 … W − 1 in each, offline frame 0 throughout. */
function numbered(model: MotionModel, starts: number[], offline = false): Int32Array {
  const w = model.window;
  const out = new Int32Array(starts.length * w);
  starts.forEach((s, b) => {
    for (let i = 0; i < w; i++) out[b * w + i] = model.fixedNoise ? (offline ? 0 : i) : s + i;
  });
  return out;
}

/** Conditions (B · W · 54) → the probability that the left and right ankle and toe are planted at each window's last frame (B · 4). */
export interface ContactEstimator {
  readonly window: number;
  readonly fps: number;
  predict(cond: Float32Array, batch: number): Promise<Float32Array>;
}

/** A frame's contact probabilities: left ankle, right ankle, left toe, right toe. */
export type Contact = [number, number, number, number];

export interface PoseFrame {
  localRot: Mat3[];
  rootPos: Vec3;
}

function padded(tracking: TrackingFrame[], pad: number): TrackingFrame[] {
  return [...Array(pad).fill(tracking[0]), ...tracking];
}

/** One window's conditions for the padded frames end − W … end. */
function windowCondition(frames: TrackingFrame[], end: number, window: number, fps: number) {
  return condition(frames.slice(end - window, end + 1), fps);
}

/** Frame `t` of a predicted window in world terms: 22 rotations as 6D, root out of the canonical frame. */
function worldSixd(motion: Float32Array, offset: number, frame: CanonicalFrame): number[][] {
  const out: number[][] = [];
  for (let j = 0; j < NUM_JOINTS; j++) {
    const m = sixdToMatrix(motion, offset + j * 6);
    out.push(matrixTo6d(j === 0 ? multiply(transpose(frame.rot), m) : m));
  }
  return out;
}

/** The pose of one frame: the pelvis hung under the tracked head; with `reach`, the head and wrists put at their tracking. */
function poseFromSixd(skeleton: Skeleton, sixd: number[][], tracking: TrackingFrame, reach = false): PoseFrame {
  const localRot = sixd.map((d) => sixdToMatrix(d));
  const { globalRot } = skeleton.forwardKinematics(localRot, [0, 0, 0]);
  const d = skeleton.headToPelvis(globalRot);
  const head = tracking.pos[0];
  const rootPos: Vec3 = [head[0] + d[0], head[1] + d[1], head[2] + d[2]];
  return { localRot: reach ? reachTracking(skeleton, localRot, rootPos, tracking) : localRot, rootPos };
}

/** Windows ending at `ends` of the padded `frames`; `start(k)`: the number of window k's first frame. */
async function predictWindows(model: MotionModel, frames: TrackingFrame[], ends: number[], batch: number,
  start: (k: number) => number, offline = false) {
  const w = model.window;
  const results: { motion: Float32Array; offset: number; frame: CanonicalFrame }[] = [];
  for (let first = 0; first < ends.length; first += batch) {
    const chunk = ends.slice(first, first + batch);
    const cond = new Float32Array(chunk.length * w * COND_DIM);
    const canon = chunk.map((end, b) => {
      const c = windowCondition(frames, end, w, model.fps);
      cond.set(c.cond, b * w * COND_DIM);
      return c.frame;
    });
    const motion = await model.predict(cond, chunk.length, numbered(model, chunk.map((_, b) => start(first + b)), offline));
    canon.forEach((frame, b) => results.push({ motion, offset: b * w * POSE_DIM, frame }));
  }
  return results;
}

/** Windows per model call, and whether the head and wrists are put at their tracking last (kinematics/reach.ts). */
export interface SynthesisOptions { batch?: number; reach?: boolean }

export async function synthesizeOffline(model: MotionModel, skeleton: Skeleton, tracking: TrackingFrame[],
  { batch = 16, reach = false }: SynthesisOptions = {}): Promise<PoseFrame[]> {
  const w = model.window;
  const frames = padded(tracking, w);
  const last = frames.length - 1;
  const ends: number[] = [];
  for (let e = Math.min(2 * w - 1, last); e <= last; e += OFFLINE_STRIDE) ends.push(e);
  if (ends[ends.length - 1] !== last) ends.push(last);
  const windows = await predictWindows(model, frames, ends, batch, (k) => k * w, true);  // apart: independent draws
  const acc = frames.map(() => Array.from({ length: NUM_JOINTS }, () => new Float64Array(6)));
  const weight = new Float64Array(frames.length);
  windows.forEach(({ motion, offset, frame }, k) => {
    for (let i = 0; i < w; i++) {
      const tent = Math.min(i + 1, w - i);
      const f = ends[k] - w + 1 + i;
      const six = worldSixd(motion, offset + i * POSE_DIM, frame);
      for (let j = 0; j < NUM_JOINTS; j++) for (let c = 0; c < 6; c++) acc[f][j][c] += tent * six[j][c];
      weight[f] += tent;
    }
  });
  return tracking.map((t, f) => poseFromSixd(skeleton, acc[f + w].map((d) => Array.from(d, (v) => v / weight[f + w])), t, reach));
}

/**
 * Online: the pose of the newest frame, number `newest` of its stream, from the window of W + 1
 * tracking frames ending there (`recent` holds at least that one).
 */
export async function synthesizeLatest(model: MotionModel, skeleton: Skeleton, recent: TrackingFrame[],
  newest = recent.length - 1, { smoother, reach = false }: { smoother?: OneEuroPoseFilter; reach?: boolean } = {}): Promise<PoseFrame> {
  const w = model.window;
  const frames = latestWindow(recent, w);
  const [{ motion, offset, frame }] = await predictWindows(model, frames, [w], 1, () => newest - w + 1);
  const sixd = worldSixd(motion, offset + (w - 1) * POSE_DIM, frame);
  return poseFromSixd(skeleton, smoother ? smoother.step(sixd, newest) : sixd, frames[w], reach);
}

/** A diffusion model that can give its samples one by one (DiffusionModel). */
export interface SampledModel extends MotionModel {
  predictSamples(cond: Float32Array, batch: number, frames: ArrayLike<number>): Promise<Float32Array[]>;
}

/**
 * Online, as synthesizeLatest, but every sample's pose of the newest frame rather than their mean:
 * the spread view's bodies. Neither smoothed nor put on the tracking: the model's own spread.
 */
export async function sampleLatest(model: SampledModel, skeleton: Skeleton, recent: TrackingFrame[],
  newest = recent.length - 1): Promise<PoseFrame[]> {
  const w = model.window;
  const frames = latestWindow(recent, w);
  // The window, condition and frame numbers synthesizeLatest gives the model; only the samples are kept apart.
  const { cond, frame } = windowCondition(frames, w, w, model.fps);
  const samples = await model.predictSamples(cond, 1, numbered(model, [newest - w + 1]));
  return samples.map((motion) => poseFromSixd(skeleton, worldSixd(motion, (w - 1) * POSE_DIM, frame), frames[w]));
}

/** The W + 1 tracking frames ending at the newest of `recent`, the first repeated where there are fewer. */
function latestWindow(recent: TrackingFrame[], w: number): TrackingFrame[] {
  return recent.length > w ? recent.slice(recent.length - w - 1) : padded(recent, w + 1 - recent.length);
}

/** Online over a whole recording, as live tracking would see it, batched for speed; `smoothing`: the 1€ filter. */
export async function synthesizeOnline(model: MotionModel, skeleton: Skeleton, tracking: TrackingFrame[],
  { batch = 16, smoothing, reach = false }: SynthesisOptions & { smoothing?: OneEuro } = {}): Promise<PoseFrame[]> {
  const w = model.window;
  const frames = padded(tracking, w);
  const ends = tracking.map((_, f) => f + w);
  const windows = await predictWindows(model, frames, ends, batch, (k) => k - w + 1);
  const smoother = smoothing && new OneEuroPoseFilter(model.fps, smoothing);
  return windows.map(({ motion, offset, frame }, f) => {
    const sixd = worldSixd(motion, offset + (w - 1) * POSE_DIM, frame);
    return poseFromSixd(skeleton, smoother ? smoother.step(sixd, f) : sixd, tracking[f], reach);
  });
}

/** Each frame's contact probabilities, from the causal window ending there (the first frame repeated in front), batched. */
export async function contactsPerFrame(model: ContactEstimator, tracking: TrackingFrame[], { batch = 128 } = {}): Promise<Contact[]> {
  const w = model.window;
  const frames = padded(tracking, w);
  const out: Contact[] = [];
  for (let first = 0; first < tracking.length; first += batch) {
    const ends = tracking.slice(first, first + batch).map((_, b) => first + b + w);
    const cond = new Float32Array(ends.length * w * COND_DIM);
    ends.forEach((end, b) => cond.set(windowCondition(frames, end, w, model.fps).cond, b * w * COND_DIM));
    const probabilities = await model.predict(cond, ends.length);
    ends.forEach((_, b) => out.push(Array.from(probabilities.subarray(4 * b, 4 * b + 4)) as Contact));
  }
  return out;
}

/** The newest frame's contact probabilities, from the window ending there (`recent` as synthesizeLatest takes it). */
export async function latestContact(model: ContactEstimator, recent: TrackingFrame[]): Promise<Contact> {
  const w = model.window;
  const { cond } = windowCondition(latestWindow(recent, w), w, w, model.fps);
  return Array.from(await model.predict(cond, 1)) as Contact;
}
