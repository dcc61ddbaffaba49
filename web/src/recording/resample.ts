/**
 * A recording at the model's rate: every track (tracking, ground truth, synthesis) sampled at `fps`
 * over the same span from its first frame, positions by lerp and rotations by slerp, with the frame
 * convention of export/bodiffusion/data/resample.py (which resamples mocap for training). The page gives
 * the model every recording this way, whatever its rate; recordingStream.ts replays one as live
 * readings with the same interpolation.
 */
import type { TrackingFrame } from '../../lib/kinematics/features';
import { lerp, slerp } from '../../lib/kinematics/rotations';
import { type BodyTrack, type Recording, RecordingError } from './recording';

/** The shipped models' rate (their sidecars' fps), at which the page synthesises, compares and exports. */
export const MODEL_FPS = 30;

/** Frame i and the fraction u toward frame i + 1, `t` frames in (the last frame held from there on). */
function between(t: number, frames: number): { i: number; u: number } {
  const i = Math.min(frames - 2, Math.floor(t));
  return { i, u: Math.min(1, t - i) };
}

/** The tracking `t` (fractional) frames in. */
export function trackingAt(tracking: TrackingFrame[], t: number): TrackingFrame {
  const { i, u } = between(t, tracking.length);
  const [a, b] = [tracking[i], tracking[i + 1]];
  return {
    rot: a.rot.map((m, k) => slerp(m, b.rot[k], u)) as TrackingFrame['rot'],
    pos: a.pos.map((p, k) => lerp(p, b.pos[k], u)) as TrackingFrame['pos'],
  };
}

function bodyAt(body: BodyTrack, times: number[]): BodyTrack {
  const at = times.map((t) => between(t, body.rootPos.length));
  return {
    rootPos: at.map(({ i, u }) => lerp(body.rootPos[i], body.rootPos[i + 1], u)),
    localRot: at.map(({ i, u }) => body.localRot[i].map((m, j) => slerp(m, body.localRot[i + 1][j], u))),
  };
}

/** `rec` at `fps` (itself when it is at that rate already). */
export function resampleRecording(rec: Recording, fps = MODEL_FPS): Recording {
  if (Math.abs(rec.fps - fps) < 1e-6) return rec;
  const span = (rec.frames - 1) / rec.fps;
  const frames = Math.floor(span * fps + 1e-9) + 1;
  if (frames < 2) throw new RecordingError(`${rec.frames} frames at ${rec.fps} Hz last ${(1000 * span).toPrecision(3)} ms, less than the 2 frames at ${fps} Hz the model needs`);
  const times = Array.from({ length: frames }, (_, f) => (f / fps) * rec.fps);
  return {
    ...rec, fps, frames,
    tracking: times.map((t) => trackingAt(rec.tracking, t)),
    groundTruth: rec.groundTruth && bodyAt(rec.groundTruth, times),
    synthesis: rec.synthesis && bodyAt(rec.synthesis, times),
  };
}
