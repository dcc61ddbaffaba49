/**
 * What the live sources share: their readings go into FullBody (the library's live path: resampled
 * to 30 Hz, the causal model in the worker, the newest pose eased in, the head and wrists put at
 * the newest reading, the feet on the floor), and each display frame yields its pose, the newest
 * 30 Hz tracking for the markers (faded where lost) and the HUD's live lines: the lost joints, the
 * latency and which feet are locked.
 */
import type { FullBody } from '../../lib/FullBody';
import type { LiveSession, TrackingWindow } from '../../lib/live/LiveSession';
import type { PoseFrame } from '../../lib/model/synthesis';
import type { Source, SourceFrame } from './Source';

const JOINT_NAMES = ['head', 'left hand', 'right hand'];

export abstract class LiveSource implements Source {
  /** `body` is the source's own: a new source, a new body (its window starts empty). */
  constructor(readonly body: FullBody) {}

  /** Gives the body this display frame's reading and updates its pose. */
  protected abstract read(now: number, xrFrame?: XRFrame): void;

  frame(now: number, _dt: number, xrFrame?: XRFrame): SourceFrame {
    this.read(now, xrFrame);
    const { session } = this.body;  // after the reading: calibrating starts a new session
    const lost = session.resampler.state.map((s, k) => (s === 'tracked' ? '' : `${JOINT_NAMES[k]} ${s}`)).filter(Boolean);
    return {
      tracking: session.newestTracking(), confidence: session.resampler.confidence, pose: drawnPose(this.body),
      ghost: null, errors: null, newFrame: false,  // live: no ground truth
      hud: { msPerForward: session.timing?.msPerForward ?? NaN, msPerWindow: session.timing?.msPerWindow ?? NaN, msContacts: session.timing?.msContacts,
        mpjpeCm: NaN, lowerPeCm: NaN, jitter: NaN, tracking: lost.length ? `LOST: ${lost.join(', ')}` : 'all tracked', feet: feetLine(session),
        latencyMs: [session.latency.percentile(50), session.latency.percentile(95)] },
    };
  }

  trackingWindow(): TrackingWindow | null {
    return this.body.session.trackingWindow();
  }

  dispose(): void {
    this.body.dispose();
  }
}

/** The HUD's feet line: which feet the foot stage holds planted. */
function feetLine(session: LiveSession): string {
  const planted = session.plantedFeet();
  if (!planted) return 'free (the model\'s legs)';
  if (!session.hasContacts()) return 'above the floor (no contact model: none planted)';
  const locked = [planted.left && 'left', planted.right && 'right'].filter(Boolean);
  return locked.length ? `locked: ${locked.join(', ')}` : 'none planted';
}

/** The pose the body draws (applyTo gives it to any avatar; the page draws it on its own). */
function drawnPose(body: FullBody): PoseFrame | null {
  let pose: PoseFrame | null = null;
  body.applyTo({ setPose: (localRot, rootPos) => { pose = { localRot, rootPos }; } });
  return pose;
}
