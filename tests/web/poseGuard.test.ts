// Nothing non-finite reaches the avatar: a model that returns NaN, through the real synthesis.
import { describe, expect, it } from 'vitest';
import type { TrackingFrame } from '../../web/lib/kinematics/features';
import { fromRows } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import { isFinitePose, PoseGuard } from '../../web/lib/model/poseGuard';
import { type MotionModel, synthesizeLatest } from '../../web/lib/model/synthesis';
import features from '../fixtures/features.json';

const tracking: TrackingFrame[] = features.track_rot.map((rot, f) => ({
  rot: rot.map((m) => fromRows(m)) as TrackingFrame['rot'],
  pos: features.track_pos[f] as TrackingFrame['pos'],
}));

/** Identity rotations everywhere, except where told to return NaN. */
function model(nanFrom: number): MotionModel & { calls: number } {
  const identity6d = [1, 0, 0, 0, 1, 0];
  return {
    window: 41, fps: 30, calls: 0,
    async predict(_cond, batch) {
      this.calls++;
      const out = new Float32Array(batch * 41 * 132).map((_, i) => identity6d[i % 6]);
      return this.calls >= nanFrom ? out.fill(NaN) : out;
    },
  };
}

describe('pose guard', () => {
  it('holds the last good pose when the model returns NaN, and says so', async () => {
    const guard = new PoseGuard();
    const nan = model(3);
    const shown = [];
    for (let f = 0; f < 5; f++) {
      const pose = await synthesizeLatest(nan, defaultSkeleton, tracking.slice(0, f + 2), f + 1, { reach: true });
      expect(isFinitePose(pose)).toBe(f < 2);  // the model's NaN reaches the pose, IK and all
      shown.push(guard.pass(pose));
    }
    expect(shown.every((p) => p !== null && isFinitePose(p))).toBe(true);
    expect(shown[4]).toBe(shown[1]);  // the last good pose, held
    expect(guard.held).toBe(3);
    expect(guard.passed).toBe(shown.length - 3);
    expect(guard.note()).toBe('held the last good pose for 3 frames (non-finite output)');
  });

  it('shows nothing rather than a non-finite first pose, and has nothing to say while poses are finite', async () => {
    const guard = new PoseGuard();
    expect(guard.note()).toBe('');
    const pose = await synthesizeLatest(model(1), defaultSkeleton, tracking.slice(0, 2));
    expect(guard.pass(pose)).toBeNull();
    expect(guard.pass(null)).toBeNull();
    expect(guard.held).toBe(1);
  });
});
