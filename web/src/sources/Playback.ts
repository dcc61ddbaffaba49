/**
 * The recording played back (play, pause, speed, scrub) through the model: offline, the whole
 * clip's poses at once (stride-20 windows, blended); streaming, the shown frame's pose from the
 * causal window ending there, one request at a time. With the foot stage on (kinematics/feet.ts),
 * the feet are placed last, frame by frame in the recording's time: offline once over the whole
 * clip, streaming on each newly streamed pose. Beside it the ghost (the ground truth, or the body
 * synthesised when it was recorded live), and against the ground truth the live metrics.
 */
import { type Engine, type Synthesised, WorkerLostError } from '../../lib/Engine';
import { FootLock } from '../../lib/kinematics/feet';
import type { Vec3 } from '../../lib/kinematics/rotations';
import type { TrackingWindow } from '../../lib/live/LiveSession';
import { defaultSkeleton as skeleton } from '../../lib/kinematics/skeleton';
import type { PoseGuard } from '../../lib/model/poseGuard';
import type { Contact, PoseFrame } from '../../lib/model/synthesis';
import type { Sampling, Timing } from '../../lib/worker/protocol';
import { FootMetrics, JitterWindow, jointErrors, LOWER_BODY, mean } from '../app/liveMetrics';
import type { Settings } from '../app/settings';
import type { StatusLine } from '../app/StatusLine';
import type { Recording } from '../recording/recording';
import type { Source, SourceFrame } from './Source';

// Frames: offline, a slow page's skipped frames up to this many count in the foot metrics (further: a scrub).
const MAX_FILLED_FRAMES = 10;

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
  private offlineSynthesis: Synthesised | null = null;  // the model's, before the foot stage
  private offlinePoses: PoseFrame[] | null = null;  // those shown
  private streamPose: { frame: number; pose: PoseFrame } | null = null;
  private readonly streamFeet = new FootLock(skeleton);
  private streamFeetFrame = -1;  // the streamed frame the foot stage placed last; -1: it starts afresh
  private streamBusy = false;
  private streamCollected: PoseFrame[] = [];  // every streamed pose shown (the BVH export of streaming)
  private computeToken = 0;
  private readonly jitterWindow = new JitterWindow();
  private readonly footMetrics = new FootMetrics();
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
    this.streamFeetFrame = -1;
  }

  /** The foot stage was turned on or off: offline, the clip's poses placed anew from the model's;
   * streaming, the streamed poses forgotten. Its metrics start again. */
  feetChanged(): void {
    this.streamPose = null;
    this.streamCollected = [];
    this.streamFeetFrame = -1;
    this.jitterWindow.clear();
    this.footMetrics.clear();
    if (this.offlineSynthesis && this.recording) this.offlinePoses = this.placedOffline(this.offlineSynthesis, this.recording.fps);
  }

  /** Forgets the poses; offline, synthesises the whole recording anew with the settings. */
  async recompute(): Promise<void> {
    this.offlineSynthesis = null;
    this.offlinePoses = null;
    this.streamPose = null;
    this.streamCollected = [];
    this.streamFeetFrame = -1;
    this.jitterWindow.clear();
    this.footMetrics.clear();
    const { settings, status } = this.page;
    if (!this.recording || !this.page.modelReady || settings.mode !== 'offline') return;
    const token = ++this.computeToken;
    const rec = this.recording;
    status.say(`Synthesising ${rec.frames} frames offline (${this.page.modelLabel()})…`);
    try {
      const result = await this.engine.offline(settings.model, this.page.sampling(), rec.tracking, settings.reach);
      if (token !== this.computeToken || rec !== this.recording) return;
      this.offlineSynthesis = result;
      this.offlinePoses = this.placedOffline(result, rec.fps);
      this.timing = result.timing;
      status.sayNotice();  // what the page chose or ignored stays said
    } catch (err) {
      // A worker that died is said by the page, which synthesises again once the new one is ready.
      if (token === this.computeToken && !(err instanceof WorkerLostError)) status.say(`Synthesis failed: ${(err as Error).message}`, 'error');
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
    let metrics: Pick<SourceFrame['hud'], 'mpjpeCm' | 'lowerPeCm' | 'jitter' | 'footSkatingCmS' | 'floorCm'> = { mpjpeCm: NaN, lowerPeCm: NaN, jitter: NaN };
    let errors: number[] | undefined;
    if (pose) {
      const pred = skeleton.forwardKinematics(pose.localRot, pose.rootPos).globalPos;
      if (gt) {
        errors = jointErrors(pred, skeleton.forwardKinematics(gt.localRot[frame], gt.rootPos[frame]).globalPos);
        const { skatingCmS, floorCm } = this.feetMetrics(frame, pred, rec);
        metrics = { mpjpeCm: 100 * mean(errors), lowerPeCm: 100 * mean(errors, LOWER_BODY), jitter: this.jitter(frame, pred, rec.fps),
          footSkatingCmS: skatingCmS, floorCm };
      }
    }
    return {
      tracking: rec.tracking[frame], pose, errors, newFrame,
      ghost: beside ? { localRot: beside.localRot[frame], rootPos: beside.rootPos[frame] } : null,
      hud: { msPerForward: this.timing?.msPerForward ?? NaN, msPerWindow: this.timing?.msPerWindow ?? NaN, msContacts: this.timing?.msContacts, ...metrics },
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

  /** The foot metrics over the frames shown so far, with `frame` shown at `positions`: offline with the
   * clip's own frames that a slow page skipped since the last shown; streaming at the streamed frames. */
  private feetMetrics(frame: number, positions: Vec3[], rec: Recording) {
    const gt = rec.groundTruth!;
    const truth = (f: number) => skeleton.forwardKinematics(gt.localRot[f], gt.rootPos[f]).globalPos;
    const offline = this.page.settings.mode === 'offline' ? this.offlinePoses : null;
    if (!offline) {
      const streamed = this.streamPose?.frame ?? frame;
      this.footMetrics.push(streamed, positions, truth(streamed), rec.fps);
      return this.footMetrics.values();
    }
    const before = this.footMetrics.newest;
    if (before >= 0 && before < frame && frame - before <= MAX_FILLED_FRAMES) {
      for (let f = before + 1; f < frame; f++) {
        this.footMetrics.push(f, skeleton.forwardKinematics(offline[f].localRot, offline[f].rootPos).globalPos, truth(f), rec.fps);
      }
    }
    this.footMetrics.push(frame, positions, truth(frame), rec.fps);
    return this.footMetrics.values();
  }

  /** The clip's poses through a fresh foot stage at its rate with each frame's contacts, or as the model gave them (the stage off). */
  private placedOffline({ poses, contacts }: Synthesised, fps: number): PoseFrame[] {
    if (!this.page.settings.feet) return poses;
    const lock = new FootLock(skeleton);
    return poses.map((p, f) => ({ localRot: lock.step(p.localRot, p.rootPos, contacts?.[f] ?? null, 1 / fps), rootPos: p.rootPos }));
  }

  /** A newly streamed pose of `frame` through the streaming foot stage (afresh after a scrub or a loop), or as it is (the stage off). */
  private placedStreamed(frame: number, pose: PoseFrame, contact: Contact | null, fps: number): PoseFrame {
    if (!this.page.settings.feet) return pose;
    const previous = this.streamFeetFrame;
    if (previous < 0 || frame <= previous) this.streamFeet.reset();
    const dt = previous < 0 || frame <= previous ? 0 : (frame - previous) / fps;
    this.streamFeetFrame = frame;
    return { localRot: this.streamFeet.step(pose.localRot, pose.rootPos, contact, dt), rootPos: pose.rootPos };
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
    this.engine.online(settings.model, this.page.sampling(), this.windowAt(frame), frame, settings.smoothing, settings.reach, settings.feet).then((result) => {
      if (rec === this.recording && settings.mode === 'streaming') {
        const pose = this.placedStreamed(frame, result.poses[0], result.contacts?.[0] ?? null, rec.fps);
        this.streamPose = { frame, pose };
        this.streamCollected.push(pose);
        this.timing = result.timing;
      }
    }).catch((err: Error) => this.page.status.say(`Streaming failed: ${err.message}`, 'error')).finally(() => { this.streamBusy = false; });
  }
}
