/**
 * The tracked joints where they are tracked: the head's rotation and each wrist's rotation and
 * position, by two-bone IK on the arms. The twin of export/bodiffusion/synthesis/reach.py, which says how;
 * tests/fixtures/synthesis.json pins both.
 */
import type { TrackingFrame } from './features';
import { type Mat3, type Vec3, multiply, transpose } from './rotations';
import { HEAD, type Skeleton } from './skeleton';
import { norm, twoBone } from './twoBone';

/** Shoulder, elbow, wrist, the wrist's index in the tracking, and the elbow's hinge for a straight arm. */
const ARMS: [number, number, number, number, Vec3][] = [[16, 18, 20, 1, [0, 1, 0]], [17, 19, 21, 2, [0, -1, 0]]];
const REACH_MARGIN = 1e-4;

/** Local rotations of a pose at `rootPos` → the same with the head and wrists at `tracking`. */
export function reachTracking(skeleton: Skeleton, localRot: Mat3[], rootPos: Vec3, tracking: TrackingFrame): Mat3[] {
  const local = [...localRot];
  const { globalRot: glob, globalPos: pos } = skeleton.forwardKinematics(localRot, rootPos);
  const parentOf = (j: number) => skeleton.parents[j];
  local[HEAD] = multiply(transpose(glob[parentOf(HEAD)]), tracking.rot[0]);
  for (const [shoulder, elbow, wrist, k, hinge] of ARMS) {
    const upper = norm(skeleton.offsets[elbow]);
    const fore = norm(skeleton.offsets[wrist]);
    const { bend, swing } = twoBone(pos[shoulder], pos[elbow], pos[wrist], glob[elbow], hinge, tracking.pos[k] as Vec3, upper, fore, REACH_MARGIN);
    const elbowGlob = multiply(swing, multiply(bend, glob[elbow]));
    local[shoulder] = multiply(transpose(glob[parentOf(shoulder)]), multiply(swing, glob[shoulder]));
    local[elbow] = multiply(transpose(glob[shoulder]), multiply(bend, glob[elbow]));
    local[wrist] = multiply(transpose(elbowGlob), tracking.rot[k]);
  }
  return local;
}
