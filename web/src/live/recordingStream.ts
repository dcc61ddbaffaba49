/** A recording replayed as if it were live tracking: its frames interpolated at any reading time. */
import type { LiveSample } from '../../lib/live/TrackingResampler';
import type { Recording } from '../recording/recording';
import { trackingAt } from '../recording/resample';

/** The reading at `time` seconds into the recording (looping); joints for which `lost(k)` holds are null. */
export function recordingSample(rec: Recording, time: number, lost: (k: number) => boolean = () => false): LiveSample {
  const duration = rec.frames / rec.fps;
  const frame = trackingAt(rec.tracking, (((time % duration) + duration) % duration) * rec.fps);
  return { time, joints: [0, 1, 2].map((k) => (lost(k) ? null : { rot: frame.rot[k], pos: frame.pos[k] })) as LiveSample['joints'] };
}
