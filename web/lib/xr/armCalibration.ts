/**
 * The arms' calibration, after the height's: in a T-pose (standing straight, arms straight out level
 * to the sides) the distance between the wrists, the arm span, at the model's size (times the
 * height's scale) against the model's own span says how much longer or shorter the user's arms are
 * than the model's (the shoulders taken as the model's). Each hand is then carried along the line
 * from its shoulder by the model's arm length over the user's, so that a long-armed person's hands
 * land where the model's arms can reach (and a short-armed one's are not left short). The shoulders
 * are estimated from the tracked head through the model's rest head → shoulder offsets, turned with
 * the head: on the validation clips that estimate is off by 12 cm on average, which moves a hand by
 * that times (1 − arm scale), well under the arm length's own difference.
 */
import { apply, type Vec3 } from '../kinematics/rotations';
import { HEAD, type Skeleton } from '../kinematics/skeleton';
import type { JointSample, LiveSample } from '../live/TrackingResampler';
import { CalibrationError } from './calibration';

const SHOULDERS = [16, 17] as const;
const ELBOWS = [18, 19] as const;
const WRISTS = [20, 21] as const;
const SIDES = ['left', 'right'] as const;
// Model metres: a wrist further than this above or below its shoulder is not held out level.
const LEVEL_TOLERANCE_M = 0.15;
// Each arm (shoulder to wrist, on the floor plane) must be within this angle of straight out to its side (not forward).
const SIDEWAYS_MAX_DEG = 30;
/** Arm scales (the model's arm over the user's) outside this range are no adult's arms against their height: bent elbows, or no T-pose. */
export const PLAUSIBLE_ARM_SCALE = [0.75, 1.33] as const;

/** The model's arm length (shoulder → elbow → wrist, the two arms' mean) and its T-pose's span (wrist to wrist). */
export function modelArms(skeleton: Skeleton): { arm: number; span: number } {
  const rest = skeleton.restPositions();
  const length = (j: number) => Math.hypot(...skeleton.offsets[j]);
  const arm = (length(ELBOWS[0]) + length(WRISTS[0]) + length(ELBOWS[1]) + length(WRISTS[1])) / 2;
  return { arm, span: distance(rest[WRISTS[0]], rest[WRISTS[1]]) };
}

/** Where the shoulders are estimated to be for a head joint at `head`: the rest pose's head → shoulder offsets, turned with the head. */
export function shouldersOf(head: JointSample, skeleton: Skeleton): [Vec3, Vec3] {
  const rest = skeleton.restPositions();
  return SHOULDERS.map((s) => {
    const o = apply(head.rot, [0, 1, 2].map((c) => rest[s][c] - rest[HEAD][c]));
    return [head.pos[0] + o[0], head.pos[1] + o[1], head.pos[2] + o[2]] as Vec3;
  }) as [Vec3, Vec3];
}

export interface ArmMeasure {
  /** Wrist to wrist, in the user's metres. */
  span: number;
  /** The model's arm length over the user's (both at the model's size): what each hand's offset from its shoulder is multiplied by. */
  armScale: number;
}

/**
 * The arm scale from a T-pose: `joints` (head, left wrist, right wrist) as read, in the user's metres;
 * `scale` the height's calibration. Throws a CalibrationError saying what is not a T-pose: a joint not
 * tracked, a hand not out level with its shoulder, the hands not out to the sides, or a span no person
 * of this height has (arms bent).
 */
export function measureTPose(joints: LiveSample['joints'], scale: number, skeleton: Skeleton): ArmMeasure {
  const [head, ...hands] = joints;
  const names = ['headset', 'left hand', 'right hand'];
  joints.forEach((j, k) => {
    if (!j?.pos.every(Number.isFinite)) throw new CalibrationError(`the ${names[k]} is not tracked; hold your arms out (a T-pose) while head and both hands are`);
  });
  const scaled = (j: JointSample): JointSample => ({ rot: j.rot, pos: j.pos.map((v) => v * scale) as Vec3 });
  const shoulders = shouldersOf(scaled(head!), skeleton);
  const wrists = hands.map((h) => scaled(h!).pos);
  SIDES.forEach((side, i) => {
    const above = wrists[i][1] - shoulders[i][1];
    if (Math.abs(above) > LEVEL_TOLERANCE_M) {
      throw new CalibrationError(`not a T-pose: the ${side} hand is ${(Math.abs(above) / scale).toFixed(2)} m ${above > 0 ? 'above' : 'below'} its shoulder; `
        + 'hold both arms straight out to the sides, level with the shoulders');
    }
  });
  // Each arm out to its side on the floor plane: along the head's left (+X) for the left hand, its right for the right.
  const across = [head!.rot[0], head!.rot[6]];
  SIDES.forEach((side, i) => {
    const out = [wrists[i][0] - shoulders[i][0], wrists[i][2] - shoulders[i][2]].map((v) => (i ? -v : v));
    const cos = (out[0] * across[0] + out[1] * across[1]) / (Math.hypot(out[0], out[1]) * Math.hypot(across[0], across[1]) || 1);
    if (!(cos >= Math.cos((SIDEWAYS_MAX_DEG * Math.PI) / 180))) {
      const angle = (Math.acos(Math.max(-1, Math.min(1, cos))) * 180) / Math.PI;
      throw new CalibrationError(`not a T-pose: the ${side} arm points ${angle.toFixed(0)}° off straight out to the side${angle > 120 ? ' (crossed?)' : ''}; `
        + 'hold both arms straight out to the sides');
    }
  });
  const span = distance(hands[0]!.pos, hands[1]!.pos);
  const model = modelArms(skeleton);
  // The span beyond the model's is all arm: the user's shoulders are taken as the model's.
  const userArm = model.arm + (span * scale - model.span) / 2;
  const armScale = model.arm / userArm;
  const [low, high] = PLAUSIBLE_ARM_SCALE;
  if (!(userArm > 0 && armScale >= low && armScale <= high)) {
    const expected = (s: number) => ((model.span + 2 * model.arm * (1 / s - 1)) / scale).toFixed(2);
    throw new CalibrationError(`arm span ${span.toFixed(2)} m is not a T-pose's for this height (from ${expected(high)} to ${expected(low)} m); `
      + 'hold both arms straight out to the sides');
  }
  return { span, armScale };
}

/** `joints` (at the model's size) with each hand carried along the line from its shoulder by `armScale`;
 * the shoulders from `head` (the reading's own head, or the last one tracked). Rotations as they are. */
export function armScaled(joints: LiveSample['joints'], head: JointSample | null, armScale: number, skeleton: Skeleton): LiveSample['joints'] {
  if (armScale === 1 || !head) return joints;
  const shoulders = shouldersOf(head, skeleton);
  const hand = (j: JointSample | null, i: number): JointSample | null => j && {
    rot: j.rot, pos: [0, 1, 2].map((c) => shoulders[i][c] + (j.pos[c] - shoulders[i][c]) * armScale) as Vec3,
  };
  return [joints[0], hand(joints[1], 0), hand(joints[2], 1)];
}

const distance = (a: ArrayLike<number>, b: ArrayLike<number>) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
