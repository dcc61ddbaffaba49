/**
 * Where the shown body comes from, one display frame at a time. The page has four sources: the
 * recording played back (Playback), and the live ones on FullBody (LiveSource): the recording
 * replayed as a stream, the desktop puppet and WebXR. Each yields the frame's tracking and body;
 * the page draws them (BodyDisplay) and fills the HUD around the source's lines.
 */
import type { TrackingFrame } from '../../lib/kinematics/features';
import type { TrackingWindow } from '../../lib/live/LiveSession';
import type { PoseFrame } from '../../lib/model/synthesis';
import type { HudValues } from '../app/Hud';

/** The HUD's lines that come from the source (the page adds the render rate, backend, model and pose note). */
export type SourceHud = Omit<HudValues, 'renderFps' | 'backend' | 'model' | 'poseNote'>;

export interface SourceFrame {
  /** The tracking the markers show. */
  tracking: TrackingFrame | null;
  /** How visible each marker is (1 tracked … 0 given up); all 1 where absent. */
  confidence?: ArrayLike<number>;
  /** The body to draw, never non-finite (PoseGuard); null before there is one. */
  pose: PoseFrame | null;
  /** Drawn beside the body: the recording's ground truth, or the body synthesised when it was recorded. */
  ghost: PoseFrame | null;
  /** In XR, where the browser has body tracking: the platform's own body, drawn as a second ghost. */
  platform?: PoseFrame | null;
  /** Each joint's error against the ground truth (the error colours); null: plain colours; absent
   * (a recording without ground truth): the colours as they are. */
  errors?: number[] | null;
  hud: SourceHud;
  /** A frame of the recording not shown before: the HUD's error plot takes it. */
  newFrame: boolean;
}

export interface Source {
  /** This display frame: `now` in ms on the frame clock, `dt` the seconds since the last, the XR
   * frame inside a session; null when there is nothing to show (no recording yet). */
  frame(now: number, dt: number, xrFrame?: XRFrame): SourceFrame | null;
  /** The window ending at the frame shown (the spread view samples it); null before there is one. */
  trackingWindow(): TrackingWindow | null;
}
