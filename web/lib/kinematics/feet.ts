/**
 * Feet that stay on the floor: a planted foot held where it was put down, and no foot under the
 * floor, by two-bone IK on the legs of a shown pose. The twin of export/bodiffusion/synthesis/feet.py,
 * which says why and how; tests/fixtures/feet.json pins both.
 * It runs last (after the 1€ filter and the arms' IK), one shown frame at a time and causally, so
 * that the live path runs it at the display rate and playback at the recording's.
 */
import { type Mat3, type Quat, type Vec3, apply, matrixToQuat, multiply, quatSlerp, quatToMatrix, rotationBetween, transpose } from './rotations';
import type { Skeleton } from './skeleton';
import { add, clamp, norm, reachable, sub, twoBone, unit } from './twoBone';

/** Hip, knee, ankle, toe, and the knee's hinge in its own frame for a straight leg (bending about it swings the shin back). */
const LEGS: [number, number, number, number, Vec3][] = [[1, 4, 7, 10, [-1, 0, 0]], [2, 5, 8, 11, [-1, 0, 0]]];
/** Metres: a planted ankle is put between these heights; no ankle is shown under the first. */
export const ANKLE_FLOOR = 0.06;
export const ANKLE_PLANTED = 0.11;
/** Metres: no toe is shown under this (where the rest foot puts it with the ankle on its floor). */
export const TOE_FLOOR = 0.015;
/** Metres: a leg never quite straight, so that the knee's plane stays defined. */
export const REACH_MARGIN = 1e-3;
/** Metres beyond the straight leg at which an anchor is pulled towards the hip rather than stretching the leg. */
export const OVERREACH = 0.02;
/** The knee's hinge's share of the plane a leg bends in (feet.py says why). */
export const KNEE_HINGE_WEIGHT = 0.26;

export interface FootSettings {
  /** Contact probability that plants a free foot. */
  plantAbove: number;
  /** … under which a planted one lets go. */
  releaseBelow: number;
  /** Seconds over which a foot comes to rest (its anchor is where it is: no jump). */
  plantS: number;
  /** Seconds over which a foot let go returns to the pose's own. */
  releaseS: number;
  /** Metres: a planted anchor is never further than this from the pose's own ankle (horizontally): pulled along. */
  leashM: number;
  /** Seconds: the time constant over which a planted anchor creeps towards the pose's own ankle; 0: held. */
  followS: number;
  /** Seconds: a stream's first, while the body models' window holds padding (their poses a guess moving onto the tracking) … */
  warmupS: number;
  /** … over which the anchor creeps instead. */
  warmupFollowS: number;
}

/** Python's FootSettings() defaults; feet.test.ts holds them equal to tests/fixtures/feet.json's. */
export const DEFAULT_FOOT_SETTINGS: FootSettings = { plantAbove: 0.5, releaseBelow: 0.15, plantS: 0, releaseS: 0.2, leashM: 0.2, followS: 10, warmupS: 40 / 30, warmupFollowS: 2 };

/** A leg's state: whether its foot is planted, and how far (0 … 1) its ankle is carried to the anchor. */
export interface LegState { planted: boolean; weight: number }


function ramp(weight: number, goal: number, dt: number, seconds: number): number {
  if (seconds <= 0) return goal;
  const step = dt / seconds;
  return goal > weight ? Math.min(goal, weight + step) : Math.max(goal, weight - step);
}

export class FootLock {
  /** Left leg, right leg. */
  readonly legs: [LegState, LegState] = [{ planted: false, weight: 0 }, { planted: false, weight: 0 }];
  private readonly anchor: [Vec3, Vec3] = [[0, 0, 0], [0, 0, 0]];
  private readonly anchorTurn: [Quat, Quat] = [[0, 0, 0, 1], [0, 0, 0, 1]];  // each planted foot's world rotation
  private readonly shown: [Vec3 | null, Vec3 | null] = [null, null];  // each ankle where it was last drawn
  private readonly shownTurn: [Quat, Quat] = [[0, 0, 0, 1], [0, 0, 0, 1]];  // … and turned
  private age = 0;  // seconds of the stream so far, this frame's included

  constructor(private readonly skeleton: Skeleton, readonly settings: FootSettings = DEFAULT_FOOT_SETTINGS) {
    const { plantAbove, releaseBelow, plantS, releaseS, leashM, followS, warmupS, warmupFollowS } = settings;
    if (!(releaseBelow >= 0 && releaseBelow <= plantAbove && plantAbove <= 1 && plantS >= 0 && releaseS >= 0 && leashM > 0 && followS >= 0
      && warmupS >= 0 && warmupFollowS >= 0)) {
      throw new Error(`foot stage: need 0 ≤ releaseBelow ≤ plantAbove ≤ 1, non-negative times and a positive leash, got ${JSON.stringify(settings)}`);
    }
  }

  /** Forgets every plant: the next frame starts afresh (a scrub, a loop, a new clip). */
  reset(): void {
    for (const leg of this.legs) Object.assign(leg, { planted: false, weight: 0 });
    this.anchor[0] = [0, 0, 0];
    this.anchor[1] = [0, 0, 0];
    this.shown[0] = this.shown[1] = null;
    this.age = 0;
  }

  /**
   * Local rotations at `rootPos`, contact probabilities of the left and right ankle and toe (null: no
   * estimate, the floor only), `dt` seconds since the last frame → the pose's local rotations with
   * its legs placed (the pelvis and the upper body as they were).
   */
  step(localRot: Mat3[], rootPos: Vec3, contact: ArrayLike<number> | null, dt: number): Mat3[] {
    const local = [...localRot];
    const { globalRot, globalPos } = this.skeleton.forwardKinematics(local, rootPos);
    const { targets, turns, weights } = this.targets(globalPos, globalRot, contact, dt);
    placeLegs(this.skeleton, local, globalRot, globalPos, targets, turns, weights);
    return local;
  }

  /** A frame's joint positions and world rotations, its contact probabilities and `dt` → where each
   * ankle goes, how it is turned and how far each leg is eased from the pose's own towards them; the
   * state moves on to this frame. */
  targets(pos: Vec3[], glob: Mat3[], contact: ArrayLike<number> | null, dt: number): { targets: [Vec3, Vec3]; turns: [Mat3, Mat3]; weights: [number, number] } {
    const s = this.settings;
    const turns: Mat3[] = [];
    const weights: number[] = [];
    this.age += dt;
    const follow = this.age < s.warmupS ? s.warmupFollowS : s.followS;
    const targets = LEGS.map(([hip, knee, ankle], leg) => {
      const state = this.legs[leg];
      const p = contact === null ? 0 : Math.max(contact[leg], contact[leg + 2]);
      const [upper, lower] = boneLengths(this.skeleton, knee, ankle);
      const where = this.shown[leg];
      if (!state.planted && p > s.plantAbove && where !== null) {
        state.planted = true;
        this.anchor[leg] = [where[0], clamp(where[1], ANKLE_FLOOR, ANKLE_PLANTED), where[2]];
        this.anchorTurn[leg] = this.shownTurn[leg];
      } else if (state.planted && p < s.releaseBelow) {
        state.planted = false;
      }
      const ownTurn = matrixToQuat(glob[ankle]);
      if (state.planted) {
        if (follow > 0) {  // the anchor creeps towards the pose's own ankle, its height within the planted band
          const creep = 1 - Math.exp(-dt / follow);
          const own: Vec3 = [pos[ankle][0], clamp(pos[ankle][1], ANKLE_FLOOR, ANKLE_PLANTED), pos[ankle][2]];
          for (const i of [0, 1, 2]) this.anchor[leg][i] += creep * (own[i] - this.anchor[leg][i]);
          this.anchorTurn[leg] = quatSlerp(this.anchorTurn[leg], ownTurn, creep);
        }
        // On its leash (horizontally), then within the leg's reach, never under the floor.
        const anchor = within(within(this.anchor[leg], pos[ankle], s.leashM, [0, 2]), pos[hip], upper + lower + OVERREACH, [0, 1, 2]);
        this.anchor[leg] = [anchor[0], Math.max(anchor[1], ANKLE_FLOOR), anchor[2]];
      }
      state.weight = ramp(state.weight, state.planted ? 1 : 0, dt, state.planted ? s.plantS : s.releaseS);
      const w = state.weight;
      const eased = w * w * (3 - 2 * w);  // smoothstep: no kick at either end
      weights[leg] = eased;
      const a = pos[ankle];
      const anchor = this.anchor[leg];
      // A planted foot keeps its turn as well as its place (else its toe pivots about the ankle).
      turns[leg] = eased === 0 ? glob[ankle] : quatToMatrix(this.anchorTurn[leg]);
      // About where the eased leg puts it (on the ray from the hip, as far as it reaches; on the floor), and
      // how it turns it: the next anchor.
      const drawn: Vec3 = [0, 1, 2].map((i) => a[i] + eased * (anchor[i] - a[i])) as Vec3;
      drawn[1] = Math.max(drawn[1], ANKLE_FLOOR);
      const to = sub(drawn, pos[hip]);
      this.shown[leg] = add(pos[hip], scale(unit(to), reachable(norm(to), ...boneLengths(this.skeleton, knee, ankle), REACH_MARGIN)));
      this.shownTurn[leg] = quatSlerp(ownTurn, this.anchorTurn[leg], eased);
      return eased === 0 ? a : [...anchor] as Vec3;
    }) as [Vec3, Vec3];
    return { targets, turns: turns as [Mat3, Mat3], weights: weights as [number, number] };
  }
}

const scale = (a: Vec3, k: number): Vec3 => [a[0] * k, a[1] * k, a[2] * k];

/** `point`, where it is within `radius` of `centre` over `axes`, else pulled towards it to that distance. */
function within(point: Vec3, centre: Vec3, radius: number, axes: number[]): Vec3 {
  const far = Math.hypot(...axes.map((i) => point[i] - centre[i]));
  if (far <= radius) return point;
  const out: Vec3 = [...point];
  for (const i of axes) out[i] = centre[i] + (point[i] - centre[i]) * (radius / far);
  return out;
}

function boneLengths(skeleton: Skeleton, knee: number, ankle: number): [number, number] {
  return [norm(skeleton.offsets[knee]), norm(skeleton.offsets[ankle])];
}


/**
 * A frame's local rotations, in place: each leg's rotations eased by `weights` from the pose's own to
 * those that put its ankle onto its target by two-bone IK (or as near as the leg reaches), turned to its
 * world rotation in `turns`; an ankle that leaves under ANKLE_FLOOR put on it; then its toe lifted onto
 * TOE_FLOOR where it would be under it; `glob`, `pos` the frame's forward kinematics before.
 */
export function placeLegs(skeleton: Skeleton, local: Mat3[], glob: Mat3[], pos: Vec3[], targets: [Vec3, Vec3], turns: [Mat3, Mat3],
  weights: [number, number]): void {
  LEGS.forEach(([hip, knee, ankle, toe, hinge], leg) => {
    const w = weights[leg];
    const h = pos[hip];
    const parent = glob[skeleton.parents[hip]];
    const [upper, lower] = boneLengths(skeleton, knee, ankle);
    let [hipGlob, kneeGlob, ankleGlob, anklePos] = [glob[hip], glob[knee], glob[ankle], pos[ankle]];
    if (w > 0) {
      const { bend, swing } = twoBone(h, pos[knee], pos[ankle], glob[knee], hinge, targets[leg], upper, lower, REACH_MARGIN, KNEE_HINGE_WEIGHT);
      const hipOn = multiply(swing, glob[hip]);
      const kneeOn = multiply(swing, multiply(bend, glob[knee]));
      hipGlob = multiply(parent, slerped(local[hip], multiply(transpose(parent), hipOn), w));
      kneeGlob = multiply(hipGlob, slerped(local[knee], multiply(transpose(hipOn), kneeOn), w));
      ankleGlob = multiply(kneeGlob, slerped(local[ankle], multiply(transpose(kneeOn), turns[leg]), w));
      anklePos = add(add(h, apply(hipGlob, skeleton.offsets[knee])), apply(kneeGlob, skeleton.offsets[ankle]));
    }
    const under = anklePos[1] < ANKLE_FLOOR;  // a crouch, a landing, or a leg eased there from a pose whose ankle was
    if (under) {
      const floor: Vec3 = [anklePos[0], ANKLE_FLOOR, anklePos[2]];
      const kneePos = add(h, apply(hipGlob, skeleton.offsets[knee]));
      // (in the knee's plane as it is: the hinge's weight would turn that plane at once where an ankle reaches the floor)
      const { bend, swing } = twoBone(h, kneePos, anklePos, kneeGlob, hinge, floor, upper, lower, REACH_MARGIN);
      hipGlob = multiply(swing, hipGlob);
      kneeGlob = multiply(swing, multiply(bend, kneeGlob));
      anklePos = add(h, scale(unit(sub(floor, h)), reachable(norm(sub(floor, h)), upper, lower, REACH_MARGIN)));
    }
    const lifted = liftedToe(ankleGlob, anklePos, skeleton.offsets[toe]);
    if (w > 0 || under) {
      local[hip] = multiply(transpose(parent), hipGlob);
      local[knee] = multiply(transpose(hipGlob), kneeGlob);
    }
    // The rest keeps its rotations exactly.
    if (w > 0 || under || lifted !== glob[ankle]) local[ankle] = multiply(transpose(kneeGlob), lifted);
  });
}

/** Rotations `w` of the way from `own` to `placed` (spherically); each end exactly. */
function slerped(own: Mat3, placed: Mat3, w: number): Mat3 {
  if (w >= 1) return placed;
  return quatToMatrix(quatSlerp(matrixToQuat(own), matrixToQuat(placed), w));
}

/** The ankle's world rotation, pitched up about the ankle at `anklePos` (the smallest turn, keeping the
 * foot's heading) where its toe would be under TOE_FLOOR; as it is (the same object) elsewhere. */
function liftedToe(ankleGlob: Mat3, anklePos: Vec3, toeOffset: Vec3): Mat3 {
  const foot = apply(ankleGlob, toeOffset);
  if (anklePos[1] + foot[1] >= TOE_FLOOR) return ankleGlob;
  const drop = TOE_FLOOR - anklePos[1];  // the toe's height under the ankle once lifted (negative: the ankle is above)
  let flat: Vec3 = [foot[0], 0, foot[2]];
  if (norm(flat) < 1e-6) flat = [ankleGlob[2], 0, ankleGlob[8]];  // pointing straight down: lift it towards the foot's +Z
  const along = scale(unit(flat), Math.sqrt(Math.max(norm(toeOffset) ** 2 - drop ** 2, 0)));
  return multiply(rotationBetween(foot, [along[0], along[1] + drop, along[2]]), ankleGlob);
}
