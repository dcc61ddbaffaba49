/**
 * Records a live session as a recording (docs/recording-format.md): every 30 Hz tracking frame the
 * model was given, and beside it the body that was synthesised by then (the newest pose at that
 * frame, as the user saw it). Frames before the first synthesised pose are not kept: a recording's
 * synthesis covers all of its frames.
 */
import type { TrackingFrame } from '../../lib/kinematics/features';
import type { PoseFrame } from '../../lib/model/synthesis';
import { MAX_FRAMES, writeRecording } from '../recording/recording';

export class SessionRecorder {
  private tracking: TrackingFrame[] = [];
  private poses: PoseFrame[] = [];
  recording = false;

  constructor(private readonly fps: number) {}

  start(): void {
    this.tracking = [];
    this.poses = [];
    this.recording = true;
  }

  stop(): void {
    this.recording = false;
  }

  get frames(): number {
    return this.tracking.length;
  }

  /** One tracking frame and the newest synthesised pose (null before the first one). */
  add(frame: TrackingFrame, pose: PoseFrame | null): void {
    if (!this.recording || !pose) return;
    if (this.tracking.length >= MAX_FRAMES) {
      this.recording = false;  // an hour at 30 Hz: the format's limit
      return;
    }
    this.tracking.push(frame);
    this.poses.push(pose);
  }

  /** The recording's JSON text; `source` says what made it. */
  toJson(source: string): string {
    return writeRecording({
      fps: this.fps, source, licence: 'recorded by the user of bodiffusion-web', tracking: this.tracking,
      synthesis: { rootPos: this.poses.map((p) => p.rootPos), localRot: this.poses.map((p) => p.localRot) },
    });
  }
}
