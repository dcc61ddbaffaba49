// The TypeScript kinematics against the vectors Python wrote (tests/fixtures), to 1e-5.
import { describe, expect, it } from 'vitest';
import { condition, heading, mirrorCondition, mirrorMotion, poseFromPrediction, type TrackingFrame } from '../../web/lib/kinematics/features';
import {
  type Mat3, axisAngleToMatrix, eulerToMatrix, fromRows, lerp, matrixTo6d, matrixToAxisAngle, matrixToQuat, multiply, quatSlerp,
  quatToMatrix, rotationBetween, sixdToMatrix, slerp, yawRotation,
} from '../../web/lib/kinematics/rotations';
import { TRACKED, defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import features from '../fixtures/features.json';
import fk from '../fixtures/fk.json';
import rotations from '../fixtures/rotations.json';

const TOL = 1e-5;

function expectClose(actual: ArrayLike<number>, expected: ArrayLike<number>, tol = TOL): void {
  expect(actual.length).toBe(expected.length);
  let worst = 0;
  for (let i = 0; i < actual.length; i++) worst = Math.max(worst, Math.abs(actual[i] - expected[i]));
  expect(worst).toBeLessThan(tol);
}

const mats = (rows: number[][][]): Mat3[] => rows.map((m) => fromRows(m));

describe('rotations', () => {
  it('Euler angles in every BVH order', () => {
    for (const c of rotations.euler) expectClose(eulerToMatrix(c.deg, c.order), fromRows(c.matrix).slice());
  });
  it('6D, quaternions, slerp and axis-angle', () => {
    const ms = mats(rotations.matrices);
    ms.forEach((m, i) => {
      expectClose(matrixTo6d(m), rotations.sixd[i]);
      expectClose(sixdToMatrix(rotations.noisy_sixd[i]), fromRows(rotations.noisy_sixd_matrix[i]));
      expectClose(matrixToQuat(m), rotations.quat[i]);
      expectClose(quatToMatrix(rotations.quat[i]), fromRows(rotations.quat_to_matrix[i]));
      expectClose(matrixToAxisAngle(m), rotations.axis_angle[i]);
      expectClose(axisAngleToMatrix(rotations.axis_angle[i]), fromRows(rotations.axis_angle_matrix[i]));
      // (the fixture matrices are rounded to 1e-9, so they are orthonormal only to that)
      expectClose(sixdToMatrix(matrixTo6d(m)), m, 1e-8);
    });
    const { u, v, matrix } = rotations.between;  // random pairs, then a parallel and an opposite one
    u.forEach((_, i) => expectClose(rotationBetween(u[i], v[i]), fromRows(matrix[i])));
    rotations.degenerate_sixd.forEach((d, i) => expectClose(sixdToMatrix(d), fromRows(rotations.degenerate_sixd_matrix[i])));
    const s = rotations.slerp;
    s.t.forEach((t, i) => expectClose(quatSlerp(s.q0[i], s.q1[i], t), s.out[i]));
  });
  it('slerp and lerp, the interpolation of the live path and recordings', () => {
    const [a, b] = [yawRotation(0.2), yawRotation(1.0)];
    expectClose(slerp(a, b, 0), a, 1e-12);
    expectClose(slerp(a, b, 1), b, 1e-12);
    expectClose(slerp(a, b, 0.25), yawRotation(0.4), 1e-12);
    expectClose(slerp(yawRotation(3), yawRotation(-3), 0.5), yawRotation(Math.PI), 1e-12);  // the shorter arc, across ±π
    expect(lerp([0, 1, 2], [4, 3, 2], 0.25)).toEqual([1, 1.5, 2]);
  });
});

describe('skeleton', () => {
  it('is the one Python uses', () => {
    defaultSkeleton.offsets.forEach((o, j) => expectClose(o, fk.offsets[j], 1e-9));
  });
  it('forward kinematics of hand-built poses', () => {
    for (const pose of fk.poses) {
      const { globalRot, globalPos } = defaultSkeleton.forwardKinematics(mats(pose.local_rot), pose.root_pos);
      globalRot.forEach((r, j) => expectClose(r, fromRows(pose.global_rot[j])));
      globalPos.forEach((p, j) => expectClose(p, pose.global_pos[j]));
      expectClose(defaultSkeleton.headToPelvis(globalRot), pose.head_to_pelvis);
    }
  });
});

describe('features of a real clip', () => {
  const frames: TrackingFrame[] = features.track_rot.map((rot, f) => ({
    rot: mats(rot) as TrackingFrame['rot'],
    pos: features.track_pos[f] as TrackingFrame['pos'],
  }));

  it('condition and canonical frame match Python', () => {
    const { cond, frame } = condition(frames, features.fps);
    expectClose(cond, features.condition.flat());
    expectClose(frame.rot, fromRows(features.canonical_rot));
    expectClose(frame.trans, features.canonical_trans);
    expect(Math.abs(heading(multiply(frame.rot, frames[frames.length - 1].rot[0])))).toBeLessThan(1e-9);
  });

  it('the mirror image\'s condition and targets are the original\'s mirrored, as in Python', () => {
    const cond = new Float32Array(features.condition.flat());
    const target = new Float32Array(features.target.flat(2));
    expectClose(mirrorCondition(cond), features.mirror_condition.flat(), 1e-5);
    expectClose(mirrorMotion(target), features.mirror_target.flat(2), 1e-6);
    expectClose(mirrorCondition(mirrorCondition(cond)), cond, 1e-12);
    expect(Math.max(...mirrorCondition(cond).map((v, i) => Math.abs(v - cond[i])))).toBeGreaterThan(0.1);
  });

  it('tracking from FK of the clip equals the fixture tracking', () => {
    features.local_rot.forEach((local, f) => {
      const { globalRot, globalPos } = defaultSkeleton.forwardKinematics(mats(local), features.root_pos[f]);
      TRACKED.forEach((j, k) => {
        expectClose(globalRot[j], fromRows(features.track_rot[f][k]));
        expectClose(globalPos[j], features.track_pos[f][k]);
      });
    });
  });

  it('the target rebuilds the captured pose under the tracked head', () => {
    const { frame } = condition(frames, features.fps);
    features.target.forEach((target, t) => {
      const headPos = features.track_pos[t + 1][0] as [number, number, number];
      const { localRot, rootPos } = poseFromPrediction(defaultSkeleton, target.flat(), headPos, frame);
      expectClose(rootPos, features.root_pos[t + 1]);
      localRot.forEach((r, j) => expectClose(r, fromRows(features.local_rot[t + 1][j])));
    });
  });
});
