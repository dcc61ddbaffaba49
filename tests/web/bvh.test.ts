// The BVH export re-read with the BVH conventions (ZXY Euler, centimetres) gives the motion back.
import { describe, expect, it } from 'vitest';
import { eulerToMatrix, fromRows } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import { matrixToEulerZXY, writeBvh } from '../../web/src/export/bvh';
import features from '../fixtures/features.json';

describe('BVH export', () => {
  const poses = features.local_rot.map((frame, f) => ({ localRot: frame.map((m) => fromRows(m)), rootPos: features.root_pos[f] as [number, number, number] }));

  it('Euler ZXY decomposition inverts eulerToMatrix', () => {
    for (const pose of poses.slice(0, 5)) {
      for (const m of pose.localRot) {
        const back = eulerToMatrix(matrixToEulerZXY(m), 'ZXY');
        // The fixture's matrices are rounded to 9 decimals (orthonormal to about 1e-9).
        back.forEach((v, i) => expect(Math.abs(v - m[i])).toBeLessThan(1e-8));
      }
    }
  });

  it('writes a hierarchy and one row of channels per frame that decode to the poses', () => {
    const text = writeBvh(defaultSkeleton, poses, 30);
    const lines = text.trim().split('\n');
    expect(lines[0]).toBe('HIERARCHY');
    expect(text).toMatch(/Frames: 42\nFrame Time: 0\.03333333/);
    const order = [...text.matchAll(/(?:ROOT|JOINT) (\w+)/g)].map((m) => defaultSkeleton.names.indexOf(m[1]));
    expect(order.length).toBe(22);
    const rows = lines.slice(lines.indexOf('Frame Time: 0.03333333') + 1);
    expect(rows.length).toBe(42);
    rows.forEach((row, f) => {
      const v = row.split(' ').map(Number);
      expect(v.length).toBe(3 + 22 * 3);
      v.slice(0, 3).forEach((x, i) => expect(Math.abs(x / 100 - poses[f].rootPos[i])).toBeLessThan(1e-6));
      order.forEach((j, k) => {
        const m = eulerToMatrix(v.slice(3 + 3 * k, 6 + 3 * k), 'ZXY');
        m.forEach((x, i) => expect(Math.abs(x - poses[f].localRot[j][i])).toBeLessThan(1e-6));
      });
    });
  });
});
