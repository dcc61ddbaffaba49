/** Live error of the shown pose against the recording's ground truth (REFERENCE §4 definitions). */
import type { Vec3 } from '../../lib/kinematics/rotations';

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

/** The ankles and toes. */
export const FOOT_JOINTS = [7, 8, 10, 11];
/** m/s: a true foot joint slower than this is planted (export/bodiffusion/evaluation/metrics.py's CONTACT_SPEED_M_S). */
export const CONTACT_SPEED_M_S = 0.3;
// Frames: shown frames further apart are no pair (a scrub, a loop, a slow page's stall).
const MAX_PAIR_GAP = 3;

const horizontal = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[2] - b[2]);
const depth = (positions: Vec3[]) => FOOT_JOINTS.reduce((sum, j) => sum + Math.max(0, -positions[j][1]), 0);

/**
 * Foot skating and floor penetration of a shown body and of its ground truth, over the frames shown
 * so far (metrics.py's definitions): skating, the mean horizontal speed of the ankles and toes
 * between frames where the true joint moves slower than CONTACT_SPEED_M_S; penetration, their mean
 * depth under the floor (y = 0). A slow page shows every second or third frame: such a pair counts,
 * its speeds over its own interval, for both bodies alike.
 */
export class FootMetrics {
  private last: { frame: number; shown: Vec3[]; truth: Vec3[] } | null = null;
  private readonly skate = [0, 0];
  private planted = 0;
  private readonly under = [0, 0];
  private frames = 0;

  /** The newest frame pushed, or -1. */
  get newest(): number {
    return this.last?.frame ?? -1;
  }

  /** Frame `frame`'s joint positions, shown and true (a frame pushed again in a row counts once). */
  push(frame: number, shown: Vec3[], truth: Vec3[], fps: number): void {
    const last = this.last;
    if (last?.frame === frame) return;
    this.under[0] += depth(shown);
    this.under[1] += depth(truth);
    this.frames++;
    if (last && frame > last.frame && frame - last.frame <= MAX_PAIR_GAP) {
      const seconds = (frame - last.frame) / fps;
      for (const j of FOOT_JOINTS) {
        const t = truth[j], t0 = last.truth[j];
        if (Math.hypot(t[0] - t0[0], t[1] - t0[1], t[2] - t0[2]) / seconds >= CONTACT_SPEED_M_S) continue;
        this.skate[0] += horizontal(shown[j], last.shown[j]) / seconds;
        this.skate[1] += horizontal(t, t0) / seconds;
        this.planted++;
      }
    }
    this.last = { frame, shown, truth };
  }

  /** cm/s and cm, each [shown, truth]; NaN before there is anything to average. */
  values(): { skatingCmS: [number, number]; floorCm: [number, number] } {
    const per = (sum: number, n: number) => (n ? (100 * sum) / n : NaN);
    return { skatingCmS: [per(this.skate[0], this.planted), per(this.skate[1], this.planted)],
      floorCm: [per(this.under[0], 4 * this.frames), per(this.under[1], 4 * this.frames)] };
  }

  clear(): void {
    this.last = null;
    this.skate.fill(0);
    this.under.fill(0);
    this.planted = this.frames = 0;
  }
}
