/**
 * How far a diffusion model's samples of one frame disagree, per joint: the norm of the per-coordinate
 * standard deviation of the joints' positions (cm in the HUD), as export/bodiffusion/evaluation/spread.py
 * measures it (there of head-relative positions; every sample's head is at the tracked head here, so
 * the same), so that the HUD's numbers compare with public/models/eval/spread/bodiffusion-int8.json.
 */
import type { Vec3 } from '../../lib/kinematics/rotations';
import type { Skeleton } from '../../lib/kinematics/skeleton';
import type { PoseFrame } from '../../lib/model/synthesis';
import { mean } from './liveMetrics';

/** Hips, knees, ankles, feet: evaluation/spread.py's lower body (the pelvis, pinned under the head, is not). */
export const LEGS = [1, 2, 4, 5, 7, 8, 10, 11];

/** Per joint (m): the norm of the standard deviation (over the samples, population) of its position. */
export function jointSpread(skeleton: Skeleton, poses: PoseFrame[]): number[] {
  if (poses.length < 2) throw new Error(`a spread needs at least 2 samples, got ${poses.length}`);
  const positions = poses.map((p) => skeleton.forwardKinematics(p.localRot, p.rootPos).globalPos);
  return positions[0].map((_, j) => {
    const centre = [0, 1, 2].map((i) => mean(positions.map((p) => p[j][i])));
    const variance = (i: number) => mean(positions.map((p: Vec3[]) => (p[j][i] - centre[i]) ** 2));
    return Math.sqrt(variance(0) + variance(1) + variance(2));
  });
}

/** The mean spread (m) of the legs and of the rest of the body (evaluation/spread.py's lower and upper body). */
export function spreadByPart(perJoint: number[]): { legs: number; upper: number } {
  const upper = perJoint.map((_, j) => j).filter((j) => !LEGS.includes(j));
  return { legs: mean(perJoint, LEGS), upper: mean(perJoint, upper) };
}
