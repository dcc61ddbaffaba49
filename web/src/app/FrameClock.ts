/** The display frames' clock: the step since the last frame, the render rate and the frame intervals. */
import { RollingStats } from '../../lib/live/RollingStats';

export class FrameClock {
  /** Frames per second, smoothed (the HUD's). */
  fps = 0;
  /** Milliseconds between frames (the tests' and `npm run bench:xr`'s render rate: their median). */
  readonly intervals = new RollingStats(16384);
  private last = performance.now();

  /** Seconds since the last frame (at most 0.1: a stalled tab does not jump the playback). */
  tick(now: number): number {
    const dt = Math.min(0.1, (now - this.last) / 1000);
    this.intervals.add(now - this.last);
    this.last = now;
    this.fps = this.fps ? 0.95 * this.fps + 0.05 / Math.max(dt, 1e-3) : 1 / Math.max(dt, 1e-3);
    return dt;
  }
}
