/**
 * The 54-D 3-point condition and the canonical window frame, the TypeScript twin of
 * export/bodiffusion/core/features.py: per frame and tracked joint (head, left wrist, right wrist)
 * [position, rotation 6D, linear velocity m/s, angular velocity 6D of R[t-1]ᵀR[t]], in the frame
 * where the head at the window's last frame is at x = z = 0 and faces +Z.
 * A window of W frames is computed from W + 1 tracking frames; the first only gives velocities.
 * The canonical frame is mirror-equivariant: the conditions and motions of a tracking's mirror image are
 * the original's mirrored in it (mirrorCondition, mirrorMotion), as in Python.
 */
import { type Mat3, type Vec3, apply, matrixTo6d, multiply, sixdToMatrix, transpose, yawRotation } from './rotations';
import { type Skeleton, MIRROR_JOINTS, NUM_JOINTS, TRACKED } from './skeleton';

export const FEATURES_PER_JOINT = 18;
export const CONDITION_DIM = 54;
// Reflected in the x = 0 plane a vector's x changes sign and a rotation is conjugated, which changes the
// sign of these of its 6D entries ([m00, m10, m20, m01, m11, m21]); the tracked joints swap hands.
const FLIP_X = [-1, 1, 1];
const FLIP_6D = [1, -1, -1, -1, 1, 1];
const FLIP_FEATURES = [...FLIP_X, ...FLIP_6D, ...FLIP_X, ...FLIP_6D];  // position, rotation, velocity, angular velocity
const MIRROR_TRACKED = TRACKED.map((j) => (TRACKED as readonly number[]).indexOf(MIRROR_JOINTS[j]));

/** Conditions (… · 54 a frame) → those of the tracking's mirror image (left and right swapped). */
export function mirrorCondition(cond: Float32Array): Float32Array {
  return mirrored(cond, MIRROR_TRACKED, FLIP_FEATURES);
}

/** Motions (… · 132 a frame: 6D local rotations, the root's canonical) → their mirror image's. */
export function mirrorMotion(motion: Float32Array): Float32Array {
  return mirrored(motion, MIRROR_JOINTS, FLIP_6D);
}

/** Each frame's parts (of `flip.length` numbers) taken from part `from[p]`, their signs flipped by `flip`. */
function mirrored(values: Float32Array, from: number[], flip: number[]): Float32Array {
  const size = flip.length;
  const perFrame = from.length * size;
  const out = new Float32Array(values.length);
  for (let f = 0; f < values.length; f += perFrame) {
    from.forEach((src, p) => {
      for (let k = 0; k < size; k++) out[f + p * size + k] = values[f + src * size + k] * flip[k];
    });
  }
  return out;
}

/** Tracking of one frame: world rotation and position of head, left wrist, right wrist. */
export interface TrackingFrame {
  rot: [Mat3, Mat3, Mat3];
  pos: [Vec3, Vec3, Vec3];
}

export interface CanonicalFrame {
  rot: Mat3;
  trans: Vec3;
}

/** Yaw (radians about +Y, 0 = facing +Z) of the head; stays defined looking straight up or down. */
export function heading(headRot: Mat3): number {
  const z = [headRot[2], headRot[5], headRot[8]];
  const y = [headRot[1], headRot[4], headRot[7]];
  const fx = z[0] - z[1] * y[0];
  const fz = z[2] - z[1] * y[2];
  return Math.atan2(fx, fz);
}

export function canonicalFrame(headRot: Mat3, headPos: Vec3): CanonicalFrame {
  return { rot: yawRotation(-heading(headRot)), trans: [headPos[0], 0, headPos[2]] };
}

/** W + 1 tracking frames → W × 54 condition (row-major Float32Array) and the canonical frame. */
export function condition(frames: TrackingFrame[], fps: number): { cond: Float32Array; frame: CanonicalFrame } {
  const last = frames[frames.length - 1];
  const frame = canonicalFrame(last.rot[0], last.pos[0]);
  const w = frames.length - 1;
  const cond = new Float32Array(w * CONDITION_DIM);
  const toCanon = (p: Vec3): Vec3 => apply(frame.rot, [p[0] - frame.trans[0], p[1] - frame.trans[1], p[2] - frame.trans[2]]);
  for (let t = 1; t <= w; t++) {
    for (let k = 0; k < 3; k++) {
      const pos = toCanon(frames[t].pos[k]);
      const prev = toCanon(frames[t - 1].pos[k]);
      const rot = multiply(frame.rot, frames[t].rot[k]);
      const prevRot = multiply(frame.rot, frames[t - 1].rot[k]);
      const ang = multiply(transpose(prevRot), rot);
      const values = [...pos, ...matrixTo6d(rot), ...[0, 1, 2].map((i) => (pos[i] - prev[i]) * fps), ...matrixTo6d(ang)];
      cond.set(values, (t - 1) * CONDITION_DIM + k * FEATURES_PER_JOINT);
    }
  }
  return { cond, frame };
}

/**
 * One predicted frame back in the world: 22 × 6 numbers (6D local rotations, the root's in the
 * canonical frame) → local rotations and the root position hung under the tracked head.
 */
export function poseFromPrediction(skeleton: Skeleton, target6d: ArrayLike<number>, headPos: Vec3,
  frame: CanonicalFrame): { localRot: Mat3[]; rootPos: Vec3 } {
  const localRot: Mat3[] = [];
  for (let j = 0; j < NUM_JOINTS; j++) localRot.push(sixdToMatrix(target6d, j * 6));
  localRot[0] = multiply(transpose(frame.rot), localRot[0]);
  const { globalRot } = skeleton.forwardKinematics(localRot, [0, 0, 0]);
  const d = skeleton.headToPelvis(globalRot);
  return { localRot, rootPos: [headPos[0] + d[0], headPos[1] + d[1], headPos[2] + d[2]] };
}
