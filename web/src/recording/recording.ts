/**
 * Recorded tracking (docs/recording-format.md, version 1): reading it, with a specific message for
 * every way a file can be wrong, and writing it (live sessions). Recordings made from mocap are
 * written by export/bodiffusion/browser/recording.py.
 */
import type { TrackingFrame } from '../../lib/kinematics/features';
import { type Mat3, type Vec3, matrixToQuat, quatToMatrix } from '../../lib/kinematics/rotations';
import { NUM_JOINTS, defaultSkeleton } from '../../lib/kinematics/skeleton';

export const FORMAT_NAME = 'bodiffusion-recording';
export const FORMAT_VERSION = 1;
export const MAX_BYTES = 64 * 1024 * 1024;
export const MAX_FRAMES = 108_000;
const TRACKED = ['head', 'left_wrist', 'right_wrist'] as const;

/** A body over time: the 22 joints' local rotations (the pelvis's in the world) and the pelvis position. */
export interface BodyTrack {
  rootPos: Vec3[];
  localRot: Mat3[][];
}

export interface Recording {
  fps: number;
  frames: number;
  source: string;
  licence: string;
  tracking: TrackingFrame[];
  groundTruth?: BodyTrack;
  /** The body a model synthesised when the recording was made live (shown beside the new synthesis). */
  synthesis?: BodyTrack;
}

export class RecordingError extends Error {}

/** Rates a tracking or capture device can have: headsets run at 30–120 Hz, optical mocap up to ~500. */
export const FPS_RANGE = [1, 1000] as const;
/** An hour (MAX_FRAMES at 30 Hz): at a low rate, fewer frames than MAX_FRAMES would still resample to more. */
export const MAX_SECONDS = 3600;
/** Positions are metres in the room: anything farther than this from the origin is not a body in one. */
export const ROOM_RADIUS_M = 100;

function fail(message: string): never {
  throw new RecordingError(message);
}

/** A value as a message quotes it: short, whatever it is. */
function quote(value: unknown): string {
  if (Array.isArray(value)) return 'a list';
  if (typeof value === 'object' && value !== null) return 'an object';
  const text = typeof value === 'number' ? String(value) : JSON.stringify(value);
  return text.length > 40 ? `${text.slice(0, 40)}…` : text;
}

/** `value` (at `where`, '' for the whole file) as an object with every key of `required`, and no keys but those and `optional`. */
function object(value: unknown, where: string, required: readonly string[], optional: readonly string[] = []): Record<string, unknown> {
  if (typeof value !== 'object' || value === null || Array.isArray(value)) fail(`${where} must be an object, got ${quote(value)}`);
  const known = [...required, ...optional];
  const at = (key: string) => (where ? `${where}.${key}` : key);
  const unknown = Object.keys(value).find((key) => !known.includes(key));
  // A misspelt key would otherwise drop what it holds without a word.
  if (unknown !== undefined) fail(`unknown key ${at(unknown)} (${where || 'a recording'} has ${known.join(', ')})`);
  const missing = required.find((key) => !(key in value));
  if (missing !== undefined) fail(`${at(missing)} is missing`);
  return value as Record<string, unknown>;
}

/** A list of one entry per frame or per joint, as `unit` says. */
function list(value: unknown, count: number, unit: 'frames' | 'joints', where: string): unknown[] {
  if (!Array.isArray(value)) fail(`${where} must be a list, got ${quote(value)}`);
  if (value.length !== count) fail(`${where} has ${value.length} entries but there are ${count} ${unit}`);
  return value;
}

/** `count` vectors of `size` finite numbers. */
function vectors(value: unknown, count: number, unit: 'frames' | 'joints', size: number, where: string): number[][] {
  list(value, count, unit, where).forEach((v, f) => {
    if (!Array.isArray(v) || v.length !== size) fail(`${where}[${f}] must be ${size} numbers`);
    for (const n of v) if (typeof n !== 'number' || !Number.isFinite(n)) fail(`${where}[${f}] holds ${quote(n)}, not a finite number`);
  });
  return value as number[][];
}

function positions(value: unknown, frames: number, where: string): number[][] {
  const p = vectors(value, frames, 'frames', 3, where);
  const distances = p.map((v) => Math.hypot(v[0], v[1], v[2]));
  const far = distances.findIndex((d) => d > ROOM_RADIUS_M);
  if (far >= 0) fail(`${where}[${far}] is ${distances[far].toPrecision(3)} m from the origin; positions are metres within ${ROOM_RADIUS_M} m of it`);
  return p;
}

function rotation(q: number[], where: string): Mat3 {
  const norm = Math.hypot(q[0], q[1], q[2], q[3]);
  if (norm < 1e-8) fail(`${where} is a zero quaternion`);
  if (!Number.isFinite(norm)) fail(`${where} is too large to normalise`);
  return quatToMatrix(q);
}

function optionalText(value: unknown, where: string): string {
  if (value !== undefined && typeof value !== 'string') fail(`${where} must be text, got ${quote(value)}`);
  return value ?? '';
}

/** Parses and checks a recording; `byteLength` is the file's size (checked before parsing). */
export function parseRecording(text: string, byteLength = text.length): Recording {
  if (byteLength > MAX_BYTES) fail(`file is ${(byteLength / 2 ** 20).toFixed(1)} MiB; recordings are limited to ${MAX_BYTES / 2 ** 20} MiB`);
  let json: unknown;
  try {
    json = JSON.parse(text);
  } catch (err) {
    fail(`not valid JSON (the file may be truncated): ${(err as Error).message}`);
  }
  if (typeof json !== 'object' || json === null || Array.isArray(json)) fail('not a recording: expected a JSON object');
  if (!('format' in json)) fail(`not a recording: it has no format (expected "${FORMAT_NAME}")`);
  if (json.format !== FORMAT_NAME) fail(`not a recording: format is ${quote(json.format)}, expected "${FORMAT_NAME}"`);
  const data = object(json, '', ['format', 'version', 'fps', 'frames', 'tracking'], ['source', 'licence', 'ground_truth', 'synthesis']);
  if (data.version !== FORMAT_VERSION) fail(`recording version ${quote(data.version)} is not supported (this page reads version ${FORMAT_VERSION})`);
  const fps = data.fps;
  if (typeof fps !== 'number' || !(fps > 0)) fail(`fps must be a positive number, got ${quote(fps)}`);
  if (fps < FPS_RANGE[0] || fps > FPS_RANGE[1]) fail(`fps ${fps} is outside the ${FPS_RANGE[0]}–${FPS_RANGE[1]} Hz a tracking or capture device can have`);
  const frames = data.frames;
  if (!Number.isInteger(frames) || (frames as number) < 2) fail(`frames must be a whole number ≥ 2, got ${quote(frames)}`);
  const n = frames as number;
  if (n > MAX_FRAMES) fail(`${n} frames is over the limit of ${MAX_FRAMES}`);
  if (n / fps > MAX_SECONDS) fail(`${n} frames at ${fps} Hz last ${(n / fps / 3600).toFixed(1)} h, over the limit of ${MAX_SECONDS / 3600} h`);
  const tracking = object(data.tracking, 'tracking', TRACKED);
  const joints = TRACKED.map((name) => object(tracking[name], `tracking.${name}`, ['pos', 'quat']));
  const pos = joints.map((joint, k) => positions(joint.pos, n, `tracking.${TRACKED[k]}.pos`));
  const quat = joints.map((joint, k) => vectors(joint.quat, n, 'frames', 4, `tracking.${TRACKED[k]}.quat`));
  const frameList: TrackingFrame[] = [];
  for (let f = 0; f < n; f++) {
    frameList.push({
      rot: TRACKED.map((name, k) => rotation(quat[k][f], `tracking.${name}.quat[${f}]`)) as TrackingFrame['rot'],
      pos: pos.map((p) => [p[f][0], p[f][1], p[f][2]]) as TrackingFrame['pos'],
    });
  }
  return {
    fps, frames: n, tracking: frameList,
    source: optionalText(data.source, 'source'),
    licence: optionalText(data.licence, 'licence'),
    groundTruth: data.ground_truth === undefined ? undefined : bodyTrack(data.ground_truth, n, 'ground_truth'),
    synthesis: data.synthesis === undefined ? undefined : bodyTrack(data.synthesis, n, 'synthesis'),
  };
}

function bodyTrack(value: unknown, frames: number, key: string): BodyTrack {
  const body = object(value, key, ['joints', 'root_pos', 'local_quat']);
  if (JSON.stringify(body.joints) !== JSON.stringify(defaultSkeleton.names)) fail(`${key}.joints is not the 22-joint layout of skeleton.json`);
  const rootPos = positions(body.root_pos, frames, `${key}.root_pos`).map((p) => [p[0], p[1], p[2]] as Vec3);
  const localRot = list(body.local_quat, frames, 'frames', `${key}.local_quat`).map((joints, f) =>
    vectors(joints, NUM_JOINTS, 'joints', 4, `${key}.local_quat[${f}]`).map((q, j) => rotation(q, `${key}.local_quat[${f}][${j}]`)));
  return { rootPos, localRot };
}

const round = (v: number) => Math.round(v * 1e5) / 1e5;
const quat = (m: Mat3) => matrixToQuat(m).map(round);

function writeBody(body: BodyTrack) {
  return {
    joints: defaultSkeleton.names,
    root_pos: body.rootPos.map((p) => p.map(round)),
    local_quat: body.localRot.map((joints) => joints.map(quat)),
  };
}

/** The recording as the JSON text `parseRecording` reads back. */
export function writeRecording(rec: Omit<Recording, 'frames'>): string {
  if (rec.tracking.length < 2) throw new RecordingError(`a recording needs at least 2 frames, this one has ${rec.tracking.length}`);
  const tracking = Object.fromEntries(TRACKED.map((name, k) => [name, {
    pos: rec.tracking.map((f) => f.pos[k].map(round)),
    quat: rec.tracking.map((f) => quat(f.rot[k])),
  }]));
  return JSON.stringify({
    format: FORMAT_NAME, version: FORMAT_VERSION, fps: rec.fps, frames: rec.tracking.length,
    source: rec.source, licence: rec.licence, tracking,
    ...(rec.groundTruth ? { ground_truth: writeBody(rec.groundTruth) } : {}),
    ...(rec.synthesis ? { synthesis: writeBody(rec.synthesis) } : {}),
  });
}
