/**
 * The live path: readings at any rate → 30 Hz frames (TrackingResampler) → the causal model in the
 * worker, one request at a time for the newest frame → the latest poses, interpolated at the
 * display rate. Every live source (desktop puppet, replayed stream, later WebXR) goes through it.
 */
import type { Engine } from '../app/Engine';
import type { TrackingFrame } from '../kinematics/features';
import { type Mat3, matrixToQuat, quatSlerp, quatToMatrix } from '../kinematics/rotations';
import type { PoseFrame } from '../model/synthesis';
import type { ModelName, Timing } from '../worker/protocol';
import { type LiveSample, TrackingResampler } from './TrackingResampler';

export interface LiveSettings {
  model: ModelName;
  steps: number;
  window: number;
}

function blend(a: PoseFrame, b: PoseFrame, u: number): PoseFrame {
  const localRot: Mat3[] = a.localRot.map((m, j) => quatToMatrix(quatSlerp(matrixToQuat(m), matrixToQuat(b.localRot[j]), u)));
  return { localRot, rootPos: [0, 1, 2].map((i) => a.rootPos[i] + (b.rootPos[i] - a.rootPos[i]) * u) as PoseFrame['rootPos'] };
}

export class LiveSession {
  readonly resampler = new TrackingResampler();
  private readonly frames: TrackingFrame[] = [];
  private busy = false;
  private frameCount = 0;
  private requested = -1;
  private previous: { pose: PoseFrame; at: number } | null = null;
  private latest: { pose: PoseFrame; at: number } | null = null;
  /** The tracking frame the newest pose was synthesised for. */
  latestTracking: TrackingFrame | null = null;
  timing: Timing | null = null;
  onError: (message: string) => void = () => {};

  constructor(private readonly engine: Engine, private readonly settings: () => LiveSettings) {}

  push(sample: LiveSample): void {
    for (const frame of this.resampler.push(sample)) {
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

  /** The newest synthesised pose, as the model gave it. */
  latestPose(): PoseFrame | null {
    return this.latest?.pose ?? null;
  }

  /** The pose to draw now: the newest result, eased in from the one before over their interval. */
  pose(now: number): PoseFrame | null {
    if (!this.latest) return null;
    if (!this.previous) return this.latest.pose;
    const span = Math.max(1, this.latest.at - this.previous.at);
    return blend(this.previous.pose, this.latest.pose, Math.min(1, (now - this.latest.at) / span));
  }

  private request(): void {
    if (this.busy || !this.frames.length) return;
    const wanted = this.frameCount;
    if (this.requested === wanted) return;
    this.requested = wanted;
    this.busy = true;
    const { model, steps } = this.settings();
    const window = [...this.frames];
    this.engine.online(model, steps, window, wanted).then((result) => {
      this.latestTracking = window[window.length - 1];
      this.previous = this.latest ? { pose: this.pose(performance.now()) ?? this.latest.pose, at: this.latest.at } : null;
      this.latest = { pose: result.poses[0], at: performance.now() };
      this.timing = result.timing;
    }).catch((err: Error) => this.onError(err.message)).finally(() => {
      this.busy = false;
      this.request();
    });
  }
}
