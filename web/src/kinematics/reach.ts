/**
 * The tracked joints where they are tracked: the head's rotation and each wrist's rotation and
 * position, by two-bone IK on the arms. The twin of export/bodiffusion/synthesis/reach.py, which says how;
 * tests/fixtures/synthesis.json pins both.
 */
import type { TrackingFrame } from './features';
import { type Mat3, type Vec3, apply, axisAngleToMatrix, cross, multiply, rotationBetween, transpose } from './rotations';
import { HEAD, type Skeleton } from './skeleton';

/** Shoulder, elbow, wrist, the wrist's index in the tracking, and the elbow's hinge for a straight arm. */
const ARMS: [number, number, number, number, Vec3][] = [[16, 18, 20, 1, [0, 1, 0]], [17, 19, 21, 2, [0, -1, 0]]];
const REACH_MARGIN = 1e-4;

const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const add = (a: Vec3, b: Vec3): Vec3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
const norm = (a: ArrayLike<number>) => Math.hypot(a[0], a[1], a[2]);
const unit = (a: Vec3): Vec3 => { const n = Math.max(norm(a), 1e-12); return [a[0] / n, a[1] / n, a[2] / n]; };
const clamp = (x: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, x));

/** Local rotations of a pose at `rootPos` → the same with the head and wrists at `tracking`. */
export function reachTracking(skeleton: Skeleton, localRot: Mat3[], rootPos: Vec3, tracking: TrackingFrame): Mat3[] {
  const local = [...localRot];
  const { globalRot: glob, globalPos: pos } = skeleton.forwardKinematics(localRot, rootPos);
  const parentOf = (j: number) => skeleton.parents[j];
  local[HEAD] = multiply(transpose(glob[parentOf(HEAD)]), tracking.rot[0]);
  for (const [shoulder, elbow, wrist, k, hinge] of ARMS) {
    const [s, e, w] = [pos[shoulder], pos[elbow], pos[wrist]];
    const target = tracking.pos[k] as Vec3;
    const upper = norm(skeleton.offsets[elbow]);
    const fore = norm(skeleton.offsets[wrist]);
    const reach = clamp(norm(sub(target, s)), Math.abs(upper - fore) + REACH_MARGIN, upper + fore - REACH_MARGIN);
    const toS = unit(sub(s, e));
    const toW = unit(sub(w, e));
    const now = Math.acos(clamp(toS[0] * toW[0] + toS[1] * toW[1] + toS[2] * toW[2], -1, 1));
    const wanted = Math.acos(clamp((upper ** 2 + fore ** 2 - reach ** 2) / (2 * upper * fore), -1, 1));
    let normal = cross(toS, toW);
    if (norm(normal) < 1e-6) normal = apply(glob[elbow], hinge);
    const n = unit(normal);
    const bend = axisAngleToMatrix([n[0] * (wanted - now), n[1] * (wanted - now), n[2] * (wanted - now)]);
    const bentWrist = add(e, apply(bend, sub(w, e)));
    const swing = rotationBetween(sub(bentWrist, s), sub(target, s));
    const elbowGlob = multiply(swing, multiply(bend, glob[elbow]));
    local[shoulder] = multiply(transpose(glob[parentOf(shoulder)]), multiply(swing, glob[shoulder]));
    local[elbow] = multiply(transpose(glob[shoulder]), multiply(bend, glob[elbow]));
    local[wrist] = multiply(transpose(elbowGlob), tracking.rot[k]);
  }
  return local;
}
