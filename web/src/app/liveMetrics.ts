/** Live error of the shown pose against the recording's ground truth (REFERENCE §4 definitions). */
import type { Vec3 } from '../kinematics/rotations';

export const LOWER_BODY = [0, 1, 2, 4, 5, 7, 8, 10, 11];

export function jointErrors(pred: Vec3[], gt: Vec3[]): number[] {
  return pred.map((p, j) => Math.hypot(p[0] - gt[j][0], p[1] - gt[j][1], p[2] - gt[j][2]));
}

export function mean(values: number[], subset?: number[]): number {
  const idx = subset ?? values.map((_, i) => i);
  return idx.reduce((s, i) => s + values[i], 0) / idx.length;
}

/**
 * The jitter of a synthesis shown frame by frame: jerk needs four *consecutive* frames, and a slow
 * page shows every second or fourth, a loop or a scrub jumps, and a streamed pose can be shown
 * twice — each of which, taken as consecutive, reads as a jerk of thousands.
 */
export class JitterWindow {
  private readonly frames: { frame: number; positions: Vec3[] }[] = [];

  /** The newest frame held, or -1. */
  get newest(): number {
    return this.frames.at(-1)?.frame ?? -1;
  }

  /** Takes frame `frame`'s positions (a frame already held is ignored; a gap starts anew); the
   * jitter of the last four, or NaN until four consecutive frames are held. */
  push(frame: number, positions: Vec3[], fps: number): number {
    if (frame !== this.newest) {
      if (frame !== this.newest + 1) this.frames.length = 0;
      this.frames.push({ frame, positions });
      if (this.frames.length > 4) this.frames.shift();
    }
    return jitter(this.frames.map((f) => f.positions), fps);
  }

  clear(): void {
    this.frames.length = 0;
  }
}

/** Mean jerk (m/s³) over the joints of the last four frames of positions, oldest first. */
export function jitter(last4: Vec3[][], fps: number): number {
  if (last4.length < 4) return NaN;
  const [a, b, c, d] = last4;
  let sum = 0;
  for (let j = 0; j < a.length; j++) {
    const v = [0, 1, 2].map((i) => (d[j][i] - 3 * c[j][i] + 3 * b[j][i] - a[j][i]) * fps ** 3);
    sum += Math.hypot(v[0], v[1], v[2]);
  }
  return sum / a.length;
}
