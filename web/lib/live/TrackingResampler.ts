/**
 * Live tracking → the model's fixed rate. Samples arrive irregularly (XR frames at 72–120 Hz, a
 * mouse, a replayed file); frames come out at exactly `fps` by interpolation (lerp for positions,
 * slerp for rotations). A joint that is lost (null, or not finite) is held for `holdSeconds`, then
 * eased to a neutral pose under the head (arm hanging at the side) over `easeSeconds`; when it
 * returns it is blended back over `recoverSeconds`. No output value is ever NaN.
 */
import type { TrackingFrame } from '../kinematics/features';
import { type Mat3, type Quat, type Vec3, apply, lerp, matrixToQuat, multiply, quatSlerp, quatToMatrix, yawRotation } from '../kinematics/rotations';
import { heading } from '../kinematics/features';
import { eulerToMatrix } from '../kinematics/rotations';

export interface JointSample {
  rot: Mat3;
  pos: Vec3;
}

/** One live reading: head, left wrist, right wrist; null where that joint is not tracked. */
export interface LiveSample {
  time: number;
  joints: [JointSample | null, JointSample | null, JointSample | null];
}

export type JointState = 'tracked' | 'holding' | 'neutral' | 'recovering';

export interface ResamplerOptions {
  fps: number;
  holdSeconds: number;
  easeSeconds: number;
  recoverSeconds: number;
}

const DEFAULTS: ResamplerOptions = { fps: 30, holdSeconds: 0.5, easeSeconds: 0.5, recoverSeconds: 0.25 };
// A hanging arm, in the head's heading frame: the wrist beside the hip, the hand pointing down.
const NEUTRAL_WRIST = [[0.2, -0.72, 0.02], [-0.2, -0.72, 0.02]];
const NEUTRAL_WRIST_ROT = [eulerToMatrix([0, 0, -80], 'XYZ'), eulerToMatrix([0, 0, 80], 'XYZ')];

interface Pose { q: Quat; p: Vec3 }

function valid(s: JointSample | null): s is JointSample {
  return !!s && s.pos.every(Number.isFinite) && Array.from(s.rot).every(Number.isFinite);
}

function toPose(s: JointSample): Pose {
  return { q: matrixToQuat(s.rot), p: [s.pos[0], s.pos[1], s.pos[2]] };
}

// On the quaternions the resampler keeps (slerp on matrices would convert them back and forth).
const mix = (a: Pose, b: Pose, t: number): Pose => ({ q: quatSlerp(a.q, b.q, t), p: lerp(a.p, b.p, t) });

const smooth = (t: number) => t * t * (3 - 2 * t);

export class TrackingResampler {
  private readonly opts: ResamplerOptions;
  private prev: { time: number; poses: (Pose | null)[] } | null = null;
  private nextTime = 0;
  private readonly last: (Pose | null)[] = [null, null, null];
  private readonly lostSince: (number | null)[] = [null, null, null];
  private readonly foundAt: (number | null)[] = [null, null, null];
  private readonly lostFrom: (Pose | null)[] = [null, null, null];
  readonly state: JointState[] = ['tracked', 'tracked', 'tracked'];
  /** Per joint, how visible its marker should be (1 tracked … 0 given up). */
  readonly confidence = [1, 1, 1];

  constructor(options: Partial<ResamplerOptions> = {}) {
    this.opts = { ...DEFAULTS, ...options };
  }

  /** Takes one reading; returns the frames at the model rate that it completes (often none or one). */
  push(sample: LiveSample): TrackingFrame[] {
    const poses = sample.joints.map((s) => (valid(s) ? toPose(s) : null));
    const dt = 1 / this.opts.fps;
    if (!this.prev) {
      if (!poses[0]) return [];  // nothing to stand on until the head is seen once
      this.prev = { time: sample.time, poses };
      this.nextTime = sample.time + dt;
      return [this.frameAt(sample.time, poses, poses, 0)];
    }
    if (!(sample.time > this.prev.time)) return [];  // repeated or out-of-order reading
    const out: TrackingFrame[] = [];
    for (; this.nextTime <= sample.time + 1e-9; this.nextTime += dt) {
      const u = (this.nextTime - this.prev.time) / (sample.time - this.prev.time);
      out.push(this.frameAt(this.nextTime, this.prev.poses, poses, Math.min(1, Math.max(0, u))));
    }
    this.prev = { time: sample.time, poses };
    return out;
  }

  /** The time of the newest reading taken (seconds); null before the first. */
  get readingTime(): number | null {
    return this.prev?.time ?? null;
  }

  /**
   * `frames` (the newest 30 Hz frames made, oldest first) moved forward to the newest reading, still
   * a frame apart: each but the last interpolated towards the one after it by the part of a frame
   * the reading is past the newest, the last at the reading (newestReading). The model's window then
   * ends at the reading rather than at the frame before it (up to a frame of 30 Hz older).
   */
  atNewestReading(frames: TrackingFrame[]): TrackingFrame[] {
    const dt = 1 / this.opts.fps;
    const u = this.prev ? Math.min(1, Math.max(0, (this.prev.time - (this.nextTime - dt)) / dt)) : 0;
    if (!frames.length || u === 0) return [...frames];
    const at = (f: TrackingFrame, k: number): Pose => ({ q: matrixToQuat(f.rot[k]), p: f.pos[k] });
    const moved = frames.slice(0, -1).map((f, i) => {
      const joints = [0, 1, 2].map((k) => mix(at(f, k), at(frames[i + 1], k), u));
      return { rot: joints.map((j) => quatToMatrix(j.q)), pos: joints.map((j) => j.p) } as TrackingFrame;
    });
    return [...moved, this.newestReading(frames[frames.length - 1])];
  }

  /** The newest 30 Hz frame with each joint that is tracked at the newest reading put where that
   * reading has it (up to a frame of 30 Hz fresher); a lost or recovering joint keeps its stand-in. */
  newestReading(frame: TrackingFrame): TrackingFrame {
    const rot = [...frame.rot] as TrackingFrame['rot'];
    const pos = [...frame.pos] as TrackingFrame['pos'];
    this.prev?.poses.forEach((pose, k) => {
      if (!pose || this.state[k] !== 'tracked') return;
      rot[k] = quatToMatrix(pose.q);
      pos[k] = pose.p;
    });
    return { rot, pos };
  }

  private frameAt(time: number, a: (Pose | null)[], b: (Pose | null)[], u: number): TrackingFrame {
    const live = [0, 1, 2].map((k) => (a[k] && b[k] ? mix(a[k]!, b[k]!, u) : (u < 0.5 ? a[k] : b[k]) ?? null));
    const head = live[0] ?? this.last[0]!;
    const frame: Pose[] = [0, 1, 2].map((k) => this.resolve(k, time, live[k], head));
    return {
      rot: frame.map((f) => quatToMatrix(f.q)) as TrackingFrame['rot'],
      pos: frame.map((f) => f.p) as TrackingFrame['pos'],
    };
  }

  /** The pose to use for joint k at `time`, given its live reading (or null) and the head's pose. */
  private resolve(k: number, time: number, reading: Pose | null, head: Pose): Pose {
    const { holdSeconds, easeSeconds, recoverSeconds } = this.opts;
    let pose: Pose;
    if (reading) {
      if (this.lostSince[k] !== null) {  // it is back: blend from where the stand-in was
        this.lostFrom[k] = this.last[k];
        this.foundAt[k] = time;
        this.lostSince[k] = null;
      }
      const since = this.foundAt[k] === null ? Infinity : time - this.foundAt[k]!;
      pose = since < recoverSeconds && this.lostFrom[k] ? mix(this.lostFrom[k]!, reading, smooth(since / recoverSeconds)) : reading;
      this.state[k] = since < recoverSeconds ? 'recovering' : 'tracked';
      this.confidence[k] = 1;
    } else {
      if (this.lostSince[k] === null) {
        this.lostSince[k] = time;
        this.lostFrom[k] = this.last[k];
      }
      const lost = time - this.lostSince[k]!;
      const held = this.lostFrom[k] ?? this.neutral(k, head);
      if (k === 0 || lost <= holdSeconds) {
        pose = held;  // the head has nothing to fall back on: it is held
        this.state[k] = 'holding';
        this.confidence[k] = k === 0 ? 0.5 : 1 - 0.5 * (lost / holdSeconds);
      } else {
        const t = Math.min(1, (lost - holdSeconds) / easeSeconds);
        pose = mix(held, this.neutral(k, head), smooth(t));
        this.state[k] = t < 1 ? 'holding' : 'neutral';
        this.confidence[k] = 0.5 * (1 - t);
      }
    }
    this.last[k] = pose;
    return pose;
  }

  private neutral(k: number, head: Pose): Pose {
    const yaw = yawRotation(heading(quatToMatrix(head.q)));
    const o = apply(yaw, NEUTRAL_WRIST[k - 1]);
    return { q: matrixToQuat(multiply(yaw, NEUTRAL_WRIST_ROT[k - 1])), p: [head.p[0] + o[0], head.p[1] + o[1], head.p[2] + o[2]] };
  }
}
