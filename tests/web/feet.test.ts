// The foot stage in TypeScript against Python's (tests/fixtures/feet.json), and what it must do
// (the twin of tests/python/test_feet.py).
import { describe, expect, it } from 'vitest';
import {
  ANKLE_FLOOR, ANKLE_PLANTED, DEFAULT_FOOT_SETTINGS, FootLock, type FootSettings, KNEE_HINGE_WEIGHT, OVERREACH, REACH_MARGIN, TOE_FLOOR,
} from '../../web/lib/kinematics/feet';
import { axisRotation, fromRows, identity, type Mat3, type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton as skeleton } from '../../web/lib/kinematics/skeleton';
import features from '../fixtures/features.json';
import feet from '../fixtures/feet.json';

const FPS = 30;
const ANKLES = [7, 8];
const FEET = [7, 8, 10, 11];  // ankles and toes
const LEFT_LEG = [1, 4, 7];  // hip, knee, ankle
const HELD: FootSettings = { ...DEFAULT_FOOT_SETTINGS, followS: 0, warmupS: 0 };  // an anchor that never creeps, warm-up or not

const positions = (local: Mat3[], root: Vec3) => skeleton.forwardKinematics(local, root).globalPos;
const flat = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[2] - b[2]);  // horizontal distance
const distance = (a: ArrayLike<number>, b: ArrayLike<number>) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
const worstDiff = (a: Mat3[], b: Mat3[]) => Math.max(...a.flatMap((m, j) => Array.from(m, (v, i) => Math.abs(v - b[j][i]))));

/** Consecutive frames through a fresh FootLock at FPS. */
function placeFeet(local: Mat3[][], root: Vec3[], contact: number[][] | null, settings?: FootSettings): Mat3[][] {
  const lock = new FootLock(skeleton, settings);
  return local.map((l, f) => lock.step(l, root[f], contact && contact[f], 1 / FPS));
}

/** A T-pose standing at `height` (its ankles 6.7 cm above the floor, toes 2.2 cm). */
function standing(frames: number, height = 0.975): { local: Mat3[][]; root: Vec3[] } {
  return { local: Array.from({ length: frames }, () => Array.from({ length: 22 }, () => identity())), root: Array.from({ length: frames }, () => [0, height, 0]) };
}

const camel = (s: object) => Object.fromEntries(Object.entries(s).map(([k, v]) => [k.replace(/_(.)/g, (_, c) => c.toUpperCase()), v]));

describe('the foot stage against Python', () => {
  it('gives the poses Python gives, frame by frame at uneven steps, with a frame without an estimate', () => {
    const lock = new FootLock(skeleton, camel(feet.lock_settings) as unknown as FootSettings);  // its warm-up ends halfway
    let worst = 0;
    feet.local_rot.forEach((rows, f) => {
      const out = lock.step(rows.map((m) => fromRows(m)), feet.root_pos[f] as Vec3, f === feet.no_contact_frame ? null : feet.contact[f], feet.dt[f]);
      worst = Math.max(worst, worstDiff(out, feet.output[f].map((m) => fromRows(m))));
    });
    console.log(`foot stage: worst difference from Python ${worst.toExponential(2)} over ${feet.dt.length} frames`);
    // The vectors hold 9 decimals; the planted foot's turn (quaternion slerps) carries that rounding to ~1e-8.
    expect(worst).toBeLessThan(5e-8);
  });

  it('has the settings and floors Python has (a retune there fails here until this side follows)', () => {
    expect(DEFAULT_FOOT_SETTINGS).toEqual(camel(feet.settings));
    expect({ ANKLE_FLOOR, ANKLE_PLANTED, TOE_FLOOR, REACH_MARGIN, OVERREACH, KNEE_HINGE_WEIGHT }).toEqual(feet.constants);
  });
});

describe('the foot stage', () => {
  it('keeps a planted foot turned as it was put down, so that its toe does not pivot', () => {
    const frames = 30;
    const { local, root } = standing(frames);
    local.forEach((l, f) => { l[7] = axisRotation('Y', ((40 * Math.PI) / 180) * (f / (frames - 1))); });  // the pose's left foot turns 40°
    const toes = (contact: number[]) => placeFeet(local, root, local.map(() => contact), HELD)
      .map((l, f) => positions(l, root[f])[10]);
    const free = toes([0, 0, 0, 0]);
    expect(flat(free[frames - 1], free[0])).toBeGreaterThan(0.05);  // the pose's own toe swings round
    const held = toes([1, 0, 1, 0]);
    for (const toe of held) expect(flat(toe, held[0])).toBeLessThan(0.005);  // the planted one stays
  });

  it('creeps a long plant to the pose\'s own height, so that the knee is not left bent', () => {
    const frames = 60 * FPS;  // a minute standing, the left foot planted throughout
    const { local, root } = standing(frames, 0.975 + 0.03);
    local.forEach((l) => { l[4] = axisRotation('X', (10 * Math.PI) / 180); });  // the left knee a little bent, as a standing leg is
    root.forEach((r, f) => { if (f > 0) r[1] -= 0.02; });  // then the pelvis 2 cm lower, the leg as it was
    const out = placeFeet(local, root, local.map(() => [1, 0, 1, 0]));
    const p = out.map((l, f) => positions(l, root[f]));
    const own = local.map((l, f) => positions(l, root[f]));
    expect(Math.abs(p[2][7][1] - own[0][7][1])).toBeLessThan(0.002);  // held where it was put down at first
    expect(distance(p[2][4], own[2][4])).toBeGreaterThan(0.05);  // so the knee bends to keep it there
    expect(Math.abs(p[frames - 1][7][1] - own[frames - 1][7][1])).toBeLessThan(5e-4);  // then its height follows the pose's own
    expect(distance(p[frames - 1][4], own[frames - 1][4])).toBeLessThan(0.005);  // and the knee is the pose's again
  });

  it('lets a stance guessed at a stream\'s start follow the pose over the warm-up, then holds it', () => {
    // The body models' first poses are a guess (their window is padding): the pose's left foot goes 15 cm
    // sideways over its first 0.5 s and stays there, planted throughout.
    const frames = 4 * FPS;
    const { local, root } = standing(frames);
    root.forEach((r, f) => { r[0] = 0.15 * Math.min(1, f / (0.5 * FPS)); });
    const planted = local.map(() => [1, 0, 1, 0]);
    const own = local.map((l, f) => positions(l, root[f])[7]);
    const s = DEFAULT_FOOT_SETTINGS;
    const start = Math.ceil(s.warmupS * FPS);  // the warm-up's frames
    const left = (settings: FootSettings) => placeFeet(local, root, planted, settings).map((l, f) => positions(l, root[f])[7]);
    const warm = left(s);
    const cold = left({ ...s, warmupS: 0 });
    const expected = 0.15 * Math.exp(-(s.warmupS - 0.5) / s.warmupFollowS);  // followed over warmupFollowS, not followS …
    expect(flat(warm[start - 1], own[start - 1])).toBeLessThan(expected + 0.01);
    expect(flat(cold[start - 1], own[start - 1])).toBeGreaterThan(0.12);  // (10 s: 0.133)
    const moved = Math.max(...warm.slice(start + 1).map((p, f) => flat(p, warm[start + f]))) * FPS;
    expect(moved).toBeLessThan(flat(warm[start], own[start]) / s.followS + 1e-3);  // … then held, creeping over followS
  });

  it('holds a planted foot while the body slides, and lets go without a jump', () => {
    const frames = 60;
    const { local, root } = standing(frames);
    root.forEach((r, f) => { r[0] = (0.15 * f) / (frames - 1); });  // the model's body slides 15 cm sideways, feet along
    const contact = Array.from({ length: frames }, (_, f) => (f < 40 ? [1, 0, 1, 0] : [0, 0, 0, 0]));  // the left foot planted 40 frames
    const held = placeFeet(local, root, contact, HELD).map((l, f) => positions(l, root[f])[7]);
    for (let f = 0; f < 40; f++) expect(Math.hypot(held[f][0] - held[0][0], held[f][2] - held[0][2])).toBeLessThan(0.01);  // held within 1 cm
    const out = placeFeet(local, root, contact);  // by default the anchor creeps after the pose's own ankle
    const left = out.map((l, f) => positions(l, root[f])[7]);
    const own = local.map((l, f) => positions(l, root[f])[7]);
    expect(Math.hypot(left[39][0] - left[0][0], left[39][2] - left[0][2])).toBeLessThan(0.5 * 0.099);  // half of the 9.9 cm the pose's own went
    const steps = left.slice(1).map((p, f) => distance(p, left[f]));
    const ownStep = Math.max(...own.slice(1).map((p, f) => distance(p, own[f])));
    expect(Math.max(...steps)).toBeLessThan(ownStep + 0.15 / (0.2 * FPS) + 1e-6);  // eased back over 0.2 s: no jump
    expect(distance(left[frames - 1], own[frames - 1])).toBeLessThan(1e-6);  // back on the pose's own ankle
    const untouched = Array.from({ length: 22 }, (_, j) => j).filter((j) => !LEFT_LEG.includes(j));  // the right leg and the rest
    out.forEach((l, f) => expect(worstDiff(untouched.map((j) => l[j]), untouched.map((j) => local[f][j]))).toBeLessThan(1e-12));
  });

  it('never puts an ankle under ANKLE_FLOOR or a toe under TOE_FLOOR in a 40 cm crouch on straight legs', () => {
    const frames = 40;
    const { local, root } = standing(frames);
    root.forEach((r, f) => { r[1] = f < 10 ? 0.975 : f < 20 ? 0.975 - (0.4 * (f - 10)) / 9 : 0.575; });
    for (const contact of [null, Array.from({ length: frames }, () => [1, 1, 1, 1])]) {
      const p = placeFeet(local, root, contact).map((l, f) => positions(l, root[f]));
      expect(Math.min(...p.flatMap((q) => FEET.map((j) => q[j][1])))).toBeGreaterThanOrEqual(TOE_FLOOR - 1e-9);
      expect(Math.min(...p.flatMap((q) => ANKLES.map((j) => q[j][1])))).toBeGreaterThanOrEqual(ANKLE_FLOOR - 1e-9);
      // The legs bent (FK keeps thigh and shin lengths): the ankles came up to their floor.
      expect(Math.abs(p[frames - 1][7][1] - ANKLE_FLOOR)).toBeLessThan(0.02);
    }
  });

  it('pulls a planted foot the pose has moved away along on its leash', () => {
    const frames = 30;
    const { local, root } = standing(frames);
    local.forEach((l, f) => {  // the pose's left leg swings forward 36 cm while "planted"
      const a = ((25 * Math.PI) / 180) * (f / (frames - 1));
      l[1] = axisRotation('X', a);
    });
    const planted = Array.from({ length: frames }, () => [1, 0, 1, 0]);
    const own = local.map((l, f) => positions(l, root[f])[7]);
    expect(flat(own[frames - 1], own[0])).toBeGreaterThan(0.3);
    const leashed = placeFeet(local, root, planted, HELD).map((l, f) => positions(l, root[f])[7]);
    const behind = leashed.map((p, f) => flat(p, own[f]));  // within 1 cm: the straight leg falls just short of its anchor
    expect(Math.max(...behind)).toBeLessThanOrEqual(DEFAULT_FOOT_SETTINGS.leashM + 0.01);
    expect(Math.abs(behind[frames - 1] - DEFAULT_FOOT_SETTINGS.leashM)).toBeLessThan(0.01);
    const held = placeFeet(local, root, planted, { ...HELD, leashM: 1 }).map((l, f) => positions(l, root[f])[7]);
    for (const p of held) expect(flat(p, held[0])).toBeLessThan(0.01);  // a long leash holds it
  });

  it('pulls an anchor out of reach along rather than stretching the leg', () => {
    const frames = 30;
    const { local, root } = standing(frames);
    root.forEach((r, f) => { r[0] = (1.2 * f) / (frames - 1); });  // the body walks off 1.2 m while the estimate says planted
    const p = placeFeet(local, root, Array.from({ length: frames }, () => [1, 1, 1, 1])).map((l, f) => positions(l, root[f]));
    const leg = Math.hypot(...skeleton.offsets[4]) + Math.hypot(...skeleton.offsets[7]);
    for (const q of p) expect(distance(q[7], q[1])).toBeLessThanOrEqual(leg + 1e-6);
    expect(Math.hypot(p[frames - 1][7][0] - p[0][7][0], p[frames - 1][7][2] - p[0][7][2])).toBeGreaterThan(0.5);  // it followed the body
  });

  it('leaves a pose with its feet above the floors and no contact as it is', () => {
    const local = features.local_rot.map((rows) => rows.map((m) => fromRows(m)));
    const lowest = Math.min(...local.flatMap((l, f) => FEET.map((j) => positions(l, features.root_pos[f] as Vec3)[j][1])));
    const root = features.root_pos.map((r) => [r[0], r[1] - (lowest - ANKLE_FLOOR), r[2]] as Vec3);
    const out = placeFeet(local, root, local.map(() => [0, 0, 0, 0]));
    out.forEach((l, f) => expect(worstDiff(l, local[f])).toBeLessThan(1e-9));
  });

  it('pitches a toe under the floor up about the ankle', () => {
    const { local, root } = standing(1);
    local[0][7] = axisRotation('X', 0.6);  // the toe pointing down into the floor
    const out = new FootLock(skeleton).step(local[0], root[0], null, 1 / FPS);
    const [p, before] = [positions(out, root[0]), positions(local[0], root[0])];
    expect(before[10][1]).toBeLessThan(0);
    expect(Math.abs(p[10][1] - TOE_FLOOR)).toBeLessThan(1e-9);
    expect(distance(p[7], before[7])).toBeLessThan(1e-12);
    expect(Math.abs(distance(p[10], p[7]) - distance(before[10], before[7]))).toBeLessThan(1e-12);
  });

  it('says which feet are planted, and forgets them on reset', () => {
    const { local, root } = standing(3);
    const lock = new FootLock(skeleton);
    lock.step(local[0], root[0], [1, 0, 0, 0], 1 / FPS);  // nothing shown yet: no anchor to plant at
    expect(lock.legs.map((l) => l.planted)).toEqual([false, false]);
    lock.step(local[1], root[1], [0, 0, 0, 1], 1 / FPS);  // a toe's estimate plants its foot too
    expect(lock.legs).toEqual([{ planted: false, weight: 0 }, { planted: true, weight: 1 }]);
    lock.reset();
    expect(lock.legs.map((l) => l.planted)).toEqual([false, false]);
    lock.step(local[2], root[2], [0, 0, 0, 1], 1 / FPS);
    expect(lock.legs[1].planted).toBe(false);
  });

  it('refuses settings that are no foot stage, saying why', () => {
    expect(() => new FootLock(skeleton, { ...DEFAULT_FOOT_SETTINGS, plantAbove: 0.3, releaseBelow: 0.6 })).toThrow(/foot stage: need 0 ≤ releaseBelow ≤ plantAbove ≤ 1/);
    expect(() => new FootLock(skeleton, { ...DEFAULT_FOOT_SETTINGS, releaseS: -1 })).toThrow(/non-negative times/);
    expect(() => new FootLock(skeleton, { ...DEFAULT_FOOT_SETTINGS, plantAbove: NaN })).toThrow(/foot stage/);
  });
});
