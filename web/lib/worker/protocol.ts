/** Messages between the page and the inference worker, and the flat layouts they carry. */
import type { TrackingFrame } from '../kinematics/features';
import type { Mat3, Vec3 } from '../kinematics/rotations';
import { NUM_JOINTS } from '../kinematics/skeleton';
import type { Contact, PoseFrame } from '../model/synthesis';

export type Backend = 'webgpu' | 'wasm';

/** onnxruntime-web's runtime: the URL of the folder with its .mjs and .wasm, or of each file (where a bundler renamed them). */
export type Runtime = string | { mjs: string; wasm: string };

/** What a failed start is about: the backend asked for, onnxruntime's runtime files, or the model's files. */
export type StartPart = 'backend' | 'runtime' | 'model';

/** A start that failed, and which part of it failed (the page's message names that part, not always the model). */
export class StartError extends Error {
  constructor(message: string, readonly part: StartPart) {
    super(message);
  }
}

export const ALIVE_EVERY_MS = 1000;
export type ModelName = 'diffusion' | 'regression';

/** `int8: false`: on WASM too, the float32 model rather than the sidecar's int8 `wasm_variant`. */
export interface ModelFiles { onnx: string; json: string; int8?: boolean }

/** The diffusion sampler's settings: DDIM steps, and how many samples each window's motion averages. */
/** DDIM steps and samples averaged a window (diffusion models); `mirror`: each window also read mirrored, and the two
 * motions averaged (model/MirrorAveraged.ts; any model: twice its forwards). */
export interface Sampling { steps: number; samples: number; mirror: boolean }

export type Request =
  /** `runtime`: where onnxruntime-web's .mjs and .wasm are; model URLs are absolute; `fallback`: WASM where
   * the backend asked for cannot run (else the start fails, saying why). */
  | { type: 'init'; backend: Backend | 'auto'; models: Partial<Record<ModelName, ModelFiles>>; runtime: Runtime; fallback: boolean }
  /** `reach`: the head and wrists put at their tracking (kinematics/reach.ts). */
  | { type: 'offline'; id: number; model: ModelName; sampling: Sampling; tracking: Float32Array; frames: number; reach: boolean }
  /**
   * `newest`: the stream's number of the last tracking frame (the noise belongs to frame numbers);
   * `smooth`: through the 1€ filter, which the worker keeps per model and restarts where numbers go back;
   * `contacts`: with the newest frame's contact estimates (the foot stage's; offline they always come).
   */
  | { type: 'online'; id: number; model: ModelName; sampling: Sampling; tracking: Float32Array; frames: number; newest: number; smooth: boolean; reach: boolean;
    contacts: boolean }
  /** As 'online', but each of `sampling.samples` samples' pose (at `sampling.steps`), neither smoothed nor on the tracking. */
  | { type: 'samples'; id: number; model: ModelName; sampling: Sampling; tracking: Float32Array; frames: number; newest: number };

/** `msContacts`: what the contact estimates took on top (the whole request's), where they came. */
export interface Timing { msPerForward: number; msPerWindow: number; windows: number; msContacts?: number }

export type Reply =
  | { type: 'progress'; file: string; loaded: number; total: number }
  /** `window`: the frames of tracking (before the newest) a live request must carry: the longest of the models' and their contact models'. */
  | { type: 'ready'; backend: Backend; note: string; window: number; fps: number; defaultSampling: Sampling; models: ModelName[] }
  /** `contacts`: each pose's foot-contact probabilities (4 a frame, kinematics/feet.ts's order), from the
   * causal window ending at its frame; null where the model's description names no contact model (and for samples). */
  | { type: 'result'; id: number; poses: Float32Array; frames: number; contacts: Float32Array | null; timing: Timing }
  /** `part`: what a failed start (no `id`) was about, where it is known. */
  | { type: 'error'; id?: number; message: string; part?: StartPart }
  /** Every second, so that the page can tell a busy worker from a dead one. */
  | { type: 'alive' };

const TRACK_FLOATS = 36;
export const POSE_FLOATS = NUM_JOINTS * 9 + 3;

export function packTracking(frames: TrackingFrame[]): Float32Array {
  const out = new Float32Array(frames.length * TRACK_FLOATS);
  frames.forEach((f, i) => {
    for (let k = 0; k < 3; k++) {
      out.set(f.rot[k], i * TRACK_FLOATS + k * 12);
      out.set(f.pos[k], i * TRACK_FLOATS + k * 12 + 9);
    }
  });
  return out;
}

export function unpackTracking(data: Float32Array, frames: number): TrackingFrame[] {
  const out: TrackingFrame[] = [];
  for (let i = 0; i < frames; i++) {
    const at = (k: number) => i * TRACK_FLOATS + k * 12;
    out.push({
      rot: [0, 1, 2].map((k) => Float64Array.from(data.subarray(at(k), at(k) + 9))) as [Mat3, Mat3, Mat3],
      pos: [0, 1, 2].map((k) => Array.from(data.subarray(at(k) + 9, at(k) + 12))) as [Vec3, Vec3, Vec3],
    });
  }
  return out;
}

export function packPoses(poses: PoseFrame[]): Float32Array {
  const out = new Float32Array(poses.length * POSE_FLOATS);
  poses.forEach((p, i) => {
    p.localRot.forEach((m, j) => out.set(m, i * POSE_FLOATS + j * 9));
    out.set(p.rootPos, i * POSE_FLOATS + NUM_JOINTS * 9);
  });
  return out;
}

export function unpackPoses(data: Float32Array, frames: number): PoseFrame[] {
  const out: PoseFrame[] = [];
  for (let i = 0; i < frames; i++) {
    const base = i * POSE_FLOATS;
    const localRot = Array.from({ length: NUM_JOINTS }, (_, j) => Float64Array.from(data.subarray(base + j * 9, base + j * 9 + 9)));
    const r = data.subarray(base + NUM_JOINTS * 9, base + POSE_FLOATS);
    out.push({ localRot, rootPos: [r[0], r[1], r[2]] });
  }
  return out;
}

export function packContacts(contacts: Contact[]): Float32Array {
  return Float32Array.from(contacts.flat());
}

export function unpackContacts(data: Float32Array, frames: number): Contact[] {
  return Array.from({ length: frames }, (_, i) => Array.from(data.subarray(4 * i, 4 * i + 4)) as Contact);
}
