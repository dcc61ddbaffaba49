/**
 * The live path: readings at any rate → 30 Hz frames (TrackingResampler) → the causal model in the
 * worker, one request at a time for the newest frame (the window moved forward to the newest
 * reading: TrackingResampler.atNewestReading) → the latest poses, interpolated at the display rate. Every live source (WebXR, the desktop puppet, a replayed stream) goes through it.
 * With `reach`, the drawn pose's head and wrists are put at the newest reading at every display
 * frame (reach.ts, on this thread), so the hands stay on the controllers however long the model
 * takes; the body is carried with the head (the head on the tracked head), its spine and legs stay the model's.
 * `handOffsetCm` measures what is left: each drawn wrist's distance from its newest reading.
 * With `feet`, the foot stage (kinematics/feet.ts) runs last at every display frame, with the
 * newest pose's contact estimates: a planted foot stays where it was put down, none goes under the floor.
 * Latency is measured from the newest reading a pose's window ends at to the display frame that
 * first draws that pose (both on the page's frame clock).
 */
import { type Engine, WorkerLostError } from '../Engine';
import type { TrackingFrame } from '../kinematics/features';
import { FootLock } from '../kinematics/feet';
import { reachTracking } from '../kinematics/reach';
import { lerp, slerp, type Vec3 } from '../kinematics/rotations';
import { defaultSkeleton, HEAD, TRACKED } from '../kinematics/skeleton';
import type { Contact, PoseFrame } from '../model/synthesis';
import type { ModelName, Sampling, Timing } from '../worker/protocol';
import { RollingStats } from './RollingStats';
import { type LiveSample, TrackingResampler } from './TrackingResampler';

export interface LiveSettings {
  model: ModelName;
  sampling: Sampling;
  window: number;
  /** The 1€ filter on the poses. */
  smooth: boolean;
  /** The head and wrists put at their tracking. */
  reach: boolean;
  /** The foot stage: planted feet held, none under the floor. */
  feet: boolean;
}

/** A causal window of tracking: up to W + 1 frames, the last numbered `newest` in its stream (the diffusion noise's frame numbers). */
export interface TrackingWindow {
  recent: TrackingFrame[];
  newest: number;
}

/** Which feet the foot stage holds planted. */
export interface PlantedFeet { left: boolean; right: boolean }

/** One pose's way through the live path, on performance.now()'s clock (ms): the newest reading its window
 * ends at, the request to the worker, the result's arrival, and the worker's timings. */
export interface PoseTiming { readAt: number; sentAt: number; at: number; timing: Timing }

const MAX_EASE_MS = 1000 / 30;
// Seconds: the foot stage's step at most, so that a stalled tab does not ease a foot in one frame.
const MAX_FEET_DT = 0.1;
const distance = (a: ArrayLike<number>, b: ArrayLike<number>) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

const blend = (a: PoseFrame, b: PoseFrame, u: number): PoseFrame =>
  ({ localRot: a.localRot.map((m, j) => slerp(m, b.localRot[j], u)), rootPos: lerp(a.rootPos, b.rootPos, u) });

export class LiveSession {
  readonly resampler = new TrackingResampler();
  private readonly frames: TrackingFrame[] = [];
  private busy = false;
  private frameCount = 0;
  private requested = -1;
  private previous: { pose: PoseFrame; at: number } | null = null;
  private latest: { pose: PoseFrame; contact: Contact | null; at: number; readAt: number; shown: boolean } | null = null;
  private readonly feet = new FootLock(defaultSkeleton);
  private feetAt: number | null = null;  // the display time of the foot stage's last step; null: off
  /** Milliseconds from the tracking reading to the first display of the pose made from it. */
  readonly latency = new RollingStats();
  /** Milliseconds from the tracking reading to the pose's arrival from the worker (before any display wait). */
  readonly readyLatency = new RollingStats();
  /** Centimetres from each drawn wrist to the wrist of the newest reading (tracked wrists, reach on). */
  readonly handOffsetCm = new RollingStats(16384);
  /** Every 30 Hz tracking frame as it is made (the session recorder listens here). */
  onTrackingFrame: (frame: TrackingFrame) => void = () => {};
  /** The tracking frame the newest pose was synthesised for. */
  latestTracking: TrackingFrame | null = null;
  timing: Timing | null = null;
  /** Each pose as it arrives, after it became the newest (npm run bench:latency splits the latency so). */
  onPoseTiming: (pose: PoseTiming) => void = () => {};
  onError: (message: string) => void = () => {};

  constructor(private readonly engine: Engine, private readonly settings: () => LiveSettings) {}

  /** One reading; `sample.time` is on the page's frame clock, in seconds. */
  push(sample: LiveSample): void {
    for (const frame of this.resampler.push(sample)) {
      this.onTrackingFrame(frame);
      this.frames.push(frame);
      this.frameCount++;
      if (this.frames.length > this.settings().window + 1) this.frames.shift();
    }
    this.request();
  }

  /** The newest 30 Hz tracking frame (for the markers). */
  newestTracking(): TrackingFrame | null {
    return this.frames[this.frames.length - 1] ?? null;
  }

  /** The newest window of tracking the model is given (the spread view samples it too); null before the first frame. */
  trackingWindow(): TrackingWindow | null {
    return this.frames.length ? { recent: [...this.frames], newest: this.frameCount - 1 } : null;
  }

  /** The newest synthesised pose, as the model gave it. */
  latestPose(): PoseFrame | null {
    return this.latest?.pose ?? null;
  }

  /** The time (ms) of the newest reading the newest pose's window ends at; null before the first pose. */
  latestReadAt(): number | null {
    return this.latest?.readAt ?? null;
  }

  /** Which feet the foot stage holds planted at the last drawn frame; null while it is off. */
  plantedFeet(): PlantedFeet | null {
    return this.settings().feet ? { left: this.feet.legs[0].planted, right: this.feet.legs[1].planted } : null;
  }

  /** Whether the newest pose came with contact estimates (without, the foot stage keeps feet above the floor only). */
  hasContacts(): boolean {
    return !!this.latest?.contact;
  }

  /** The pose to draw at display time `now` (ms): the newest result, eased in from the one before over
   * their interval (at most 33 ms); with `reach`, its head and wrists at the newest reading; with `feet`, its legs placed. */
  pose(now: number): PoseFrame | null {
    if (!this.latest) return null;
    if (!this.latest.shown) {
      this.latest.shown = true;
      this.latency.add(now - this.latest.readAt);
    }
    const blended = this.blendAt(now);
    const newest = this.newestTracking();
    const { reach, feet } = this.settings();
    const pose = blended && newest && reach ? this.reached(blended, newest) : blended;
    if (!feet) this.feetAt = null;  // off: it starts afresh when turned on
    if (!pose || !feet) return pose;
    const dt = this.feetAt === null ? 0 : Math.min(MAX_FEET_DT, Math.max(0, (now - this.feetAt) / 1000));
    if (this.feetAt === null) this.feet.reset();
    this.feetAt = now;
    return { localRot: this.feet.step(pose.localRot, pose.rootPos, this.latest.contact, dt), rootPos: pose.rootPos };
  }

  /** `pose` with its head and wrists at the newest reading of the tracking frame `newest`. */
  private reached(pose: PoseFrame, newest: TrackingFrame): PoseFrame {
    const reading = this.resampler.newestReading(newest);
    // The model's body is for tracking of a while ago: carried to where the head is now (the model
    // hangs the pelvis under the tracked head), so that the head is on the headset's and the hands
    // are within reach of the controllers; the foot stage then bends the legs to the floor (a crouch
    // the model has not caught up with yet) or holds a planted foot.
    const head = defaultSkeleton.forwardKinematics(pose.localRot, pose.rootPos).globalPos[HEAD];
    const rootPos = pose.rootPos.map((v, c) => v + reading.pos[0][c] - head[c]) as Vec3;
    const drawn = { localRot: reachTracking(defaultSkeleton, pose.localRot, rootPos, reading), rootPos };
    const { globalPos } = defaultSkeleton.forwardKinematics(drawn.localRot, drawn.rootPos);
    TRACKED.slice(1).forEach((joint, i) => {
      if (this.resampler.state[i + 1] === 'tracked') this.handOffsetCm.add(100 * distance(globalPos[joint], reading.pos[i + 1]));
    });
    return drawn;
  }

  private blendAt(now: number): PoseFrame | null {
    if (!this.latest) return null;
    if (!this.previous) return this.latest.pose;
    // Eased in over the results' interval, but never longer than one 30 Hz frame: a slow machine
    // must not show each pose a whole (long) interval late.
    const span = Math.min(MAX_EASE_MS, Math.max(1, this.latest.at - this.previous.at));
    return blend(this.previous.pose, this.latest.pose, Math.min(1, (now - this.latest.at) / span));
  }

  private request(): void {
    if (this.busy || !this.frames.length) return;
    const wanted = this.frameCount;
    if (this.requested === wanted) return;
    this.requested = wanted;
    this.busy = true;
    const { model, sampling, smooth, reach, feet } = this.settings();
    // Made at the newest reading: the worker is often free only some way into a 30 Hz frame.
    const window = this.resampler.atNewestReading(this.frames);
    const readAt = this.resampler.readingTime! * 1000;
    const sentAt = performance.now();
    this.engine.online(model, sampling, window, wanted - 1, smooth, reach, feet).then((result) => {
      this.latestTracking = window[window.length - 1];
      this.previous = this.latest ? { pose: this.blendAt(performance.now()) ?? this.latest.pose, at: this.latest.at } : null;
      this.latest = { pose: result.poses[0], contact: result.contacts?.[0] ?? null, at: performance.now(), readAt, shown: false };
      this.readyLatency.add(this.latest.at - readAt);
      this.timing = result.timing;
      this.onPoseTiming({ readAt, sentAt, at: this.latest.at, timing: result.timing });
    }).catch((err: Error) => {
      if (!(err instanceof WorkerLostError)) this.onError(err.message);  // a worker's death is told by its onLost, once
    }).finally(() => {
      this.busy = false;
      this.request();
    });
  }
}
