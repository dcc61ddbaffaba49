/**
 * Two-bone IK, the arms' (reach.ts) and the legs' (feet.ts): the turns that put a chain's end onto a
 * target. The twin of export/bodiffusion/synthesis/two_bone.py, which says how.
 */
import { type Mat3, type Vec3, apply, axisAngleToMatrix, cross, rotationBetween } from './rotations';

export const sub = (a: Vec3, b: Vec3): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
export const add = (a: Vec3, b: Vec3): Vec3 => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
export const norm = (a: ArrayLike<number>) => Math.hypot(a[0], a[1], a[2]);
export const unit = (a: Vec3): Vec3 => { const n = Math.max(norm(a), 1e-12); return [a[0] / n, a[1] / n, a[2] / n]; };
export const clamp = (x: number, lo: number, hi: number) => Math.min(hi, Math.max(lo, x));

/** How far from its root the chain can put its end when asked for `distance` (never quite straight). */
export function reachable(distance: number, upper: number, lower: number, margin: number): number {
  return clamp(distance, Math.abs(upper - lower) + margin, upper + lower - margin);
}

/** The world turns `bend` (of the lower bone, about the middle joint) and `swing` (of the chain, about
 * its root) that put `end` onto `target`: the root's new world rotation is swing · R_root, the middle's
 * swing · bend · R_middle. `hinge`, in the middle joint's frame, bends a straight chain. */
export function twoBone(root: Vec3, middle: Vec3, end: Vec3, middleRot: Mat3, hinge: Vec3, target: Vec3,
  upper: number, lower: number, margin: number): { bend: Mat3; swing: Mat3 } {
  const reach = reachable(norm(sub(target, root)), upper, lower, margin);
  const toRoot = unit(sub(root, middle));
  const toEnd = unit(sub(end, middle));
  const now = Math.acos(clamp(toRoot[0] * toEnd[0] + toRoot[1] * toEnd[1] + toRoot[2] * toEnd[2], -1, 1));
  const wanted = Math.acos(clamp((upper ** 2 + lower ** 2 - reach ** 2) / (2 * upper * lower), -1, 1));
  let normal = cross(toRoot, toEnd);
  if (norm(normal) < 1e-6) normal = apply(middleRot, hinge);
  const n = unit(normal);
  const bend = axisAngleToMatrix([n[0] * (wanted - now), n[1] * (wanted - now), n[2] * (wanted - now)]);
  const bentEnd = add(middle, apply(bend, sub(end, middle)));
  return { bend, swing: rotationBetween(sub(bentEnd, root), sub(target, root)) };
}
