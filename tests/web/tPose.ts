/** A person standing in a T-pose on the floor, as the model's tracked joints: the model's rest pose
 * with each arm `longer` metres longer (wrists further out) and the whole body `size` times the model's. */
import { identity, type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton, TRACKED } from '../../web/lib/kinematics/skeleton';
import type { LiveSample } from '../../web/lib/live/TrackingResampler';

export function tPose(size = 1, longer = 0, moved: { left?: Vec3; right?: Vec3 } = {}): LiveSample['joints'] {
  const rest = defaultSkeleton.restPositions();
  const floor = Math.min(...rest.map((p) => p[1]));
  const at = (k: number, out: number, by: Vec3 = [0, 0, 0]) => {
    const p = rest[TRACKED[k]];
    return { rot: identity(), pos: [(p[0] + out) * size + by[0], (p[1] - floor) * size + by[1], p[2] * size + by[2]] as Vec3 };
  };
  return [at(0, 0), at(1, longer, moved.left), at(2, -longer, moved.right)];
}
