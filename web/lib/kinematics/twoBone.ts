/**
 * Two-bone IK, the arms' (reach.ts) and the legs' (feet.ts): the turns that put a chain's end onto a
 * target. The twin of export/bodiffusion/synthesis/two_bone.py, which says how.
 */
import { type Mat3, type Vec3, apply, cross, rotationBetween } from './rotations';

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
 * swing · bend · R_middle. `hinge`, in the middle joint's frame, bends a straight chain; `hingeWeight` is
 * its share of the bending plane's normal beside the chain's own (whose length is the sine of its bend). */
export function twoBone(root: Vec3, middle: Vec3, end: Vec3, middleRot: Mat3, hinge: Vec3, target: Vec3,
  upper: number, lower: number, margin: number, hingeWeight = 0): { bend: Mat3; swing: Mat3 } {
  const reach = reachable(norm(sub(target, root)), upper, lower, margin);
  const toRoot = unit(sub(root, middle));
  const toEnd = unit(sub(end, middle));
  const wanted = Math.acos(clamp((upper ** 2 + lower ** 2 - reach ** 2) / (2 * upper * lower), -1, 1));
  const axis = apply(middleRot, hinge);
  let normal = add(cross(toRoot, toEnd), [hingeWeight * axis[0], hingeWeight * axis[1], hingeWeight * axis[2]]);
  if (norm(normal) < 1e-6) normal = axis;
  // The lower bone's new direction: `wanted` from the upper one, in the plane through it normal to `normal`.
  const side = unit(cross(unit(normal), toRoot));
  const bentDir: Vec3 = [0, 1, 2].map((i) => Math.cos(wanted) * toRoot[i] + Math.sin(wanted) * side[i]) as Vec3;
  const bend = rotationBetween(toEnd, bentDir);
  const bentEnd = add(middle, apply(bend, sub(end, middle)));
  return { bend, swing: rotationBetween(sub(bentEnd, root), sub(target, root)) };
}
