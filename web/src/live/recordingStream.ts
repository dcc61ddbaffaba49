/** A recording replayed as if it were live tracking: its frames interpolated at any reading time. */
import { matrixToQuat, quatSlerp, quatToMatrix, type Vec3 } from '../kinematics/rotations';
import type { Recording } from '../recording/recording';
import type { JointSample, LiveSample } from './TrackingResampler';

/** The reading at `time` seconds into the recording (looping); joints for which `lost(k)` holds are null. */
export function recordingSample(rec: Recording, time: number, lost: (k: number) => boolean = () => false): LiveSample {
  const t = ((time % (rec.frames / rec.fps)) + rec.frames / rec.fps) % (rec.frames / rec.fps) * rec.fps;
  const i = Math.min(rec.frames - 2, Math.floor(t));
  const u = Math.min(1, t - i);
  const a = rec.tracking[i];
  const b = rec.tracking[i + 1];
  const joint = (k: number): JointSample | null => (lost(k) ? null : {
    rot: quatToMatrix(quatSlerp(matrixToQuat(a.rot[k]), matrixToQuat(b.rot[k]), u)),
    pos: [0, 1, 2].map((c) => a.pos[k][c] + (b.pos[k][c] - a.pos[k][c]) * u) as Vec3,
  });
  return { time, joints: [joint(0), joint(1), joint(2)] };
}
