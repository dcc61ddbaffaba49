/**
 * The recording played back (play, pause, speed, scrub) through the model: offline, the whole
 * clip's poses at once (stride-20 windows, blended); streaming, the shown frame's pose from the
 * causal window ending there, one request at a time. Beside it the ghost (the ground truth, or the
 * body synthesised when it was recorded live), and against the ground truth the live metrics.
 */
import type { Engine } from '../app/Engine';
import { JitterWindow, jointErrors, LOWER_BODY, mean } from '../app/liveMetrics';
import type { Settings } from '../app/settings';
import type { StatusLine } from '../app/StatusLine';
import type { Vec3 } from '../kinematics/rotations';
import { defaultSkeleton as skeleton } from '../kinematics/skeleton';
import type { PoseGuard } from '../model/poseGuard';
import type { PoseFrame } from '../model/synthesis';
import type { Recording } from '../recording/recording';
import type { Sampling, Timing } from '../worker/protocol';
import type { Source, SourceFrame, TrackingWindow } from './Source';

/** What playback reads of the page. */
export interface PlaybackPage {
  readonly settings: Settings;
  readonly modelReady: boolean;
  readonly status: StatusLine;
  sampling(): Sampling;
  modelLabel(): string;
}

export class Playback implements Source {
  /** The recording played (the replayed stream and the emulated headset follow it too). */
  recording: Recording | null = null;
  /** The newest synthesis's timings. */
  timing: Timing | null = null;
  private offlinePoses: PoseFrame[] | null = null;
  private streamPose: { frame: number; pose: PoseFrame } | null = null;
  private streamBusy = false;
  private streamCollected: PoseFrame[] = [];  // every streamed pose shown (the BVH export of streaming)
  private computeToken = 0;
  private readonly jitterWindow = new JitterWindow();
  private lastShownFrame = -1;

  constructor(private readonly engine: Engine, private readonly page: PlaybackPage, private readonly guard: PoseGuard) {}

  /** Plays `recording` from its start; `recompute` synthesises its poses. */
  load(recording: Recording): void {
    this.recording = recording;
    this.page.settings.time = 0;
    this.streamCollected = [];
  }

  /** The poses synthesised so far in `mode`: offline the whole clip's, streaming those shown. */
  poses(mode: Settings['mode']): PoseFrame[] | null {
    return mode === 'offline' ? this.offlinePoses : this.streamCollected;
  }

  /** The recording's frame at the clock's time, or -1 without a recording. */
  frameAt(): number {
    const rec = this.recording;
    return rec ? Math.min(rec.frames - 1, Math.floor(this.page.settings.time * rec.fps)) : -1;
  }

  /** The clock was moved by hand: the streamed pose of the time before is not shown at the new one. */
  timeChanged(): void {
    this.streamPose = null;
  }

  /** Forgets the poses; offline, synthesises the whole recording anew with the settings. */
  async recompute(): Promise<void> {
    this.offlinePoses = null;
    this.streamPose = null;
    this.streamCollected = [];
    this.jitterWindow.clear();
    const { settings, status } = this.page;
    if (!this.recording || !this.page.modelReady || settings.mode !== 'offline') return;
    const token = ++this.computeToken;
    const rec = this.recording;
    status.say(`Synthesising ${rec.frames} frames offline (${this.page.modelLabel()})…`);
    try {
      const result = await this.engine.offline(settings.model, this.page.sampling(), rec.tracking, settings.reach);
      if (token !== this.computeToken || rec !== this.recording) return;
      this.offlinePoses = result.poses;
      this.timing = result.timing;
      status.sayNotice();  // what the page chose or ignored stays said
    } catch (err) {
      if (token === this.computeToken) status.say(`Synthesis failed: ${(err as Error).message}`, 'error');
    }
  }

  frame(_now: number, dt: number): SourceFrame | null {
    const rec = this.recording;
    if (!rec) return null;
    const { settings } = this.page;
    if (settings.playing) settings.time = (settings.time + dt * settings.speed) % (rec.frames / rec.fps);
    const frame = this.frameAt();
    const gt = rec.groundTruth;
    // Beside the new synthesis: the ground truth, or else the body synthesised when it was recorded live.
    const beside = gt ?? rec.synthesis;
    const pose = this.guard.pass(this.shownPose(frame));
    const newFrame = frame !== this.lastShownFrame;
    this.lastShownFrame = frame;
    let metrics = { mpjpeCm: NaN, lowerPeCm: NaN, jitter: NaN };
    let errors: number[] | undefined;
    if (pose) {
      const pred = skeleton.forwardKinematics(pose.localRot, pose.rootPos).globalPos;
      if (gt) {
        errors = jointErrors(pred, skeleton.forwardKinematics(gt.localRot[frame], gt.rootPos[frame]).globalPos);
        metrics = { mpjpeCm: 100 * mean(errors), lowerPeCm: 100 * mean(errors, LOWER_BODY), jitter: this.jitter(frame, pred, rec.fps) };
      }
    }
    return {
      tracking: rec.tracking[frame], pose, errors, newFrame,
      ghost: beside ? { localRot: beside.localRot[frame], rootPos: beside.rootPos[frame] } : null,
      hud: { msPerForward: this.timing?.msPerForward ?? NaN, msPerWindow: this.timing?.msPerWindow ?? NaN, ...metrics },
    };
  }

  /** The shown synthesis's jitter at `frame` (shown at `positions`): offline over the clip's own
   * frames before it, streaming over the streamed frames when shown in a row. */
  private jitter(frame: number, positions: Vec3[], fps: number): number {
    const offline = this.page.settings.mode === 'offline' ? this.offlinePoses : null;
    if (!offline) return this.jitterWindow.push(this.streamPose?.frame ?? frame, positions, fps);
    if (this.jitterWindow.newest !== frame - 1 && this.jitterWindow.newest !== frame) {
      this.jitterWindow.clear();
      for (let k = Math.max(0, frame - 3); k < frame; k++) {
        this.jitterWindow.push(k, skeleton.forwardKinematics(offline[k].localRot, offline[k].rootPos).globalPos, fps);
      }
    }
    return this.jitterWindow.push(frame, positions, fps);
  }

  trackingWindow(): TrackingWindow | null {
    const frame = this.frameAt();
    return frame < 0 ? null : { recent: this.windowAt(frame), newest: frame };
  }

  /** The causal window ending at `frame`: the model's W + 1 = 42 frames where the recording has them. */
  private windowAt(frame: number) {
    return this.recording!.tracking.slice(Math.max(0, frame - 41), frame + 1);
  }

  private shownPose(frame: number): PoseFrame | null {
    if (this.page.settings.mode === 'offline') return this.offlinePoses?.[frame] ?? null;
    this.requestStreamFrame(frame);
    return this.streamPose?.pose ?? null;
  }

  private requestStreamFrame(frame: number): void {
    const rec = this.recording;
    if (!rec || !this.page.modelReady || this.streamBusy || this.streamPose?.frame === frame) return;
    this.streamBusy = true;
    const { settings } = this.page;
    this.engine.online(settings.model, this.page.sampling(), this.windowAt(frame), frame, settings.smoothing, settings.reach).then((result) => {
      if (rec === this.recording && settings.mode === 'streaming') {
        this.streamPose = { frame, pose: result.poses[0] };
        this.streamCollected.push(result.poses[0]);
        this.timing = result.timing;
      }
    }).catch((err: Error) => this.page.status.say(`Streaming failed: ${err.message}`, 'error')).finally(() => { this.streamBusy = false; });
  }
}
