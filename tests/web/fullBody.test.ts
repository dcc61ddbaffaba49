// The library's class on the live path with a stand-in worker, on a clock of the test's own
// (performance.now()): WebXR's poses carried to the model's joints, bad readings and other clocks
// refused by name, a non-finite model pose never given out, each pose's time, latency and reach,
// the head on the tracked head, calibration (measured or from a height, and the arms from a T-pose)
// scaling tracking in and the body back out, and which feet are planted.
import { readFileSync } from 'node:fs';
import * as THREE from 'three';
import { afterEach, beforeEach, describe, expect, it, vi } from 'vitest';
import type { Engine } from '../../web/lib/Engine';
import { type BodyPose, FullBody, type TrackingReading, type XrTransform } from '../../web/lib/FullBody';
import { ANKLE_FLOOR } from '../../web/lib/kinematics/feet';
import { matrixToQuat, quatToMatrix, type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import type { JointSample, LiveSample } from '../../web/lib/live/TrackingResampler';
import { PoseGuard } from '../../web/lib/model/poseGuard';
import type { PoseFrame } from '../../web/lib/model/synthesis';
import { modelArms } from '../../web/lib/xr/armCalibration';
import { BodyView } from '../../web/lib/xr/BodyView';
import { CalibrationError, standingHeadHeight } from '../../web/lib/xr/calibration';
import { GRIP_TO_WRIST, HAND_WRIST_TO_WRIST, type RigidOffset, toSource, VIEWER_TO_HEAD } from '../../web/lib/xr/xrPoses';
import { parseRecording } from '../../web/src/recording/recording';
import { tPose } from './tPose';

const walk = parseRecording(readFileSync('public/recordings/walk.json', 'utf8'));
const gt = walk.groundTruth!;
const STANDING: PoseFrame = { localRot: gt.localRot[0], rootPos: gt.rootPos[0] };
const NAN_POSE: PoseFrame = { localRot: STANDING.localRot, rootPos: [NaN, 1, 0] };

/** A worker that answers every request with the next of `poses` (the last one for good). */
function engineGiving(...poses: PoseFrame[]): Engine {
  let n = 0;
  return { online: async () => ({ poses: [poses[Math.min(n++, poses.length - 1)]], timing: { msPerForward: 1, msPerWindow: 1, windows: 1 } }) } as unknown as Engine;
}

function body(engine = engineGiving(STANDING), guard = new PoseGuard()): FullBody {
  const view = new BodyView(new THREE.Group());
  view.mode = 'first-person';
  return FullBody.attach(engine, view, () => ({ model: 'diffusion', sampling: { steps: 5, samples: 1, mirror: false }, window: 41, smooth: false, reach: true, feet: true }), guard);
}

// The test's clock: performance.now(), which FullBody and its live path read, moved by the test.
let clock = 0;
beforeEach(() => {
  clock = 10_000;
  vi.spyOn(performance, 'now').mockImplementation(() => clock);
});
afterEach(() => { vi.restoreAllMocks(); });

const F0 = walk.tracking[0];
/** The recording's first frame's joint k, positions `size` times the model's, `moved` (metres) after. */
const joint = (k: number, size = 1, moved: Vec3 = [0, 0, 0]): JointSample => ({ rot: F0.rot[k], pos: F0.pos[k].map((v, c) => v * size + moved[c]) as Vec3 });

/** Where WebXR's pose must be for the model's joint to be at `j`, as WebXR gives it. */
function xrPose(j: JointSample, offset: RigidOffset): XrTransform {
  const { rot, pos } = toSource(j, offset);
  const [x, y, z, w] = matrixToQuat(rot);
  return { position: { x: pos[0], y: pos[1], z: pos[2] }, orientation: { x, y, z, w } };
}

/** The recording's first frame as WebXR would read it (viewer and grips), at `time` ms; the head and right wrist `moved`. */
function reading(time: number, size = 1, moved: { head?: Vec3; right?: Vec3 } = {}): TrackingReading {
  return { time, viewer: xrPose(joint(0, size, moved.head), VIEWER_TO_HEAD), left: { grip: xrPose(joint(1, size), GRIP_TO_WRIST.left) },
    right: { grip: xrPose(joint(2, size, moved.right), GRIP_TO_WRIST.right) } };
}

/** Readings at 90 Hz for `seconds` of the test's clock, each display frame's pose drawn, the worker's answers let in between. */
async function stand(b: FullBody, seconds: number, size = 1, moved: { head?: Vec3; right?: Vec3 } = {}): Promise<void> {
  for (let i = 0; i < seconds * 90; i++) {
    clock += 1000 / 90;
    b.push(reading(clock, size, moved));
    b.update();
    await new Promise((r) => setTimeout(r, 0));
  }
}

const distance = (a: number[], b: number[]) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

const near = (a: ArrayLike<number>, b: ArrayLike<number>, tol = 1e-6) => distance(Array.from(a), Array.from(b)) < tol;

describe('FullBody.push', () => {
  it('takes WebXR\'s viewer and grip poses and gives the model its head and wrist joints', async () => {
    const b = body();
    b.push(reading(clock));
    const frame = b.session.newestTracking()!;
    for (const k of [0, 1, 2]) {
      expect(near(frame.pos[k], F0.pos[k])).toBe(true);
      expect(near(frame.rot[k], F0.rot[k])).toBe(true);
    }
  });

  it('takes a tracked hand\'s wrist joint, and three.js\'s Vector3 and Quaternion, as well', async () => {
    const b = body();
    const three = (t: XrTransform) => ({ position: new THREE.Vector3(t.position.x, t.position.y, t.position.z),
      orientation: new THREE.Quaternion(t.orientation.x, t.orientation.y, t.orientation.z, t.orientation.w) });
    b.push({ ...reading(clock), left: { wrist: three(xrPose(joint(1), HAND_WRIST_TO_WRIST.left)) } });
    const frame = b.session.newestTracking()!;
    expect(near(frame.pos[1], F0.pos[1])).toBe(true);
    expect(near(frame.rot[1], F0.rot[1])).toBe(true);
  });

  it('refuses a bad reading, saying what is wrong, and goes on with good ones', async () => {
    const b = body();
    const good = reading(clock);
    const grip = (good.left as { grip: XrTransform }).grip;
    expect(() => b.push({ ...good, left: { grip: { ...grip, position: { x: 0, y: NaN, z: 1 } } } })).toThrow(
      new TypeError('FullBody.push: left.grip.position must be { x, y, z } of finite numbers (metres), got {"x":0,"y":"NaN","z":1}'));
    expect(() => b.push({ ...good, viewer: { ...good.viewer!, orientation: { x: 0, y: 0, z: 0, w: 0 } } })).toThrow(
      /viewer\.orientation must be a quaternion \[x, y, z, w\] of 4 finite numbers, not all 0; got \{"x":0,"y":0,"z":0,"w":0\}/);
    expect(() => b.push({ ...good, right: undefined } as unknown as TrackingReading)).toThrow(
      /right is missing; it must be \{ grip \} \(the controller's grip pose\) or \{ wrist \} \(the tracked hand's wrist joint's\), or null where it is not tracked/);
    expect(() => b.push({ ...good, right: grip } as unknown as TrackingReading)).toThrow(/FullBody\.push: right is \{"position".*; it must be \{ grip \}/);
    expect(() => b.push({ ...good, time: Infinity })).toThrow('FullBody.push: time must be a finite number of milliseconds, got Infinity');
    expect(() => b.push(null as unknown as TrackingReading)).toThrow(/a reading is \{ time, viewer, left, right \}, got null/);
    await stand(b, 0.5);
    expect(b.update()!.positions.flat().every(Number.isFinite)).toBe(true);
  });

  it('refuses a time on another clock than performance.now()\'s milliseconds, saying which it looks like', () => {
    const b = body();
    expect(() => b.push(reading(clock / 1000))).toThrow(new RangeError('FullBody.push: time is 10, 10.0 s before performance.now() (10000); '
      + 'times are milliseconds on performance.now()\'s clock, as an XRFrame\'s and requestAnimationFrame\'s are: seconds?'));
    expect(() => b.push(reading(Date.now()))).toThrow(/after performance\.now\(\) \(10000\); .*: Date\.now\(\)\?$/);
    expect(() => b.update(clock / 1000)).toThrow(/^FullBody\.update: now is 10, 10\.0 s before performance\.now\(\)/);
    expect(() => b.push(reading(clock - 900))).not.toThrow();  // a late reading is still this clock's
    expect(() => b.update(clock - 2500)).not.toThrow();  // … and a stalled page's frame time, seconds late
  });

  it('takes null for a pose the browser does not give', async () => {
    const b = body();
    await stand(b, 0.2);
    clock += 100;
    b.push({ ...reading(clock), left: null });
    await new Promise((r) => setTimeout(r, 0));
    expect(b.session.resampler.state[1]).toBe('holding');
    const pose = b.update()!;
    expect(pose.positions.flat().every(Number.isFinite)).toBe(true);
    expect(pose.reach.leftWrist).toBeNull();
  });

  it('still takes the model\'s own joints where one has them (pushJoints, the bench\'s)', async () => {
    const b = body();
    const j = (k: number) => ({ position: [...F0.pos[k]] as Vec3, rotation: matrixToQuat(F0.rot[k]) });
    b.pushJoints({ time: clock, head: j(0), leftWrist: j(1), rightWrist: j(2) });
    expect(near(b.session.newestTracking()!.pos[2], F0.pos[2])).toBe(true);
    expect(() => b.pushJoints({ time: clock, head: j(0), leftWrist: { ...j(1), position: [0, NaN, 1] }, rightWrist: j(2) })).toThrow(
      new TypeError('FullBody.push: leftWrist.position must be 3 finite numbers (metres), got [0, NaN, 1]'));
  });
});

describe('FullBody.update', () => {
  it('never gives out a non-finite pose: none before a good one, then the last good one held', async () => {
    const never = body(engineGiving(NAN_POSE));
    await stand(never, 0.3);
    expect(never.update()).toBeNull();
    const guard = new PoseGuard();
    const b = body(engineGiving(STANDING, NAN_POSE), guard);
    await stand(b, 0.3);
    const pose = b.update()!;
    expect(guard.held).toBeGreaterThan(0);
    expect(pose.positions.flat().every(Number.isFinite)).toBe(true);
    expect(pose.rotations.every((m) => m.every(Number.isFinite))).toBe(true);
  });

  it('puts the head and wrists at the readings (reach), says so in pose.reach, and applyTo poses an avatar with it', async () => {
    const b = body();
    await stand(b, 0.5);
    const pose = b.update()!;
    expect(distance(pose.positions[15], walk.tracking[0].pos[0])).toBeLessThan(1e-6);
    expect(distance(pose.positions[20], walk.tracking[0].pos[1])).toBeLessThan(1e-6);
    expect(distance(pose.positions[21], walk.tracking[0].pos[2])).toBeLessThan(1e-6);
    for (const d of Object.values(pose.reach)) expect(d).toBeLessThan(1e-6);
    const drawn: { rootPos?: Vec3 } = {};
    b.applyTo({ setPose: (_localRot, rootPos) => { drawn.rootPos = rootPos; } });
    expect(drawn.rootPos).toEqual(pose.positions[0]);
    expect(() => b.applyTo({} as never)).toThrow('FullBody.applyTo needs an avatar: a Mannequin, or one from FullBody.loadAvatar');
  });

  it('puts the head on a crouched head the model has not caught up with, the legs bent to the floor', async () => {
    const b = body();  // the stand-in model stands, whatever the tracking
    await stand(b, 0.3, 1, { head: [0, -0.35, 0.05] });
    const pose = b.update()!;
    expect(distance(pose.positions[15], joint(0, 1, [0, -0.35, 0.05]).pos)).toBeLessThan(1e-6);
    expect(pose.reach.head).toBeLessThan(1e-6);
    for (const ankle of [7, 8]) expect(pose.positions[ankle][1]).toBeGreaterThanOrEqual(ANKLE_FLOOR - 1e-6);
  });

  it('says how far a hand out of the arm\'s reach is from its tracking', async () => {
    const b = body();
    await stand(b, 0.3, 1, { right: [0.6, 0, 0.4] });  // 72 cm out from where the arm hangs
    const { positions, reach } = b.update()!;
    const gap = distance(positions[21], joint(2, 1, [0.6, 0, 0.4]).pos);
    console.log('a hand out of reach: drawn', gap.toFixed(3), 'm from its tracking');
    expect(gap).toBeGreaterThan(0.1);
    expect(reach.rightWrist).toBeCloseTo(gap, 9);
    expect(reach.leftWrist).toBeLessThan(1e-6);
  });

  it('gives each pose its reading\'s time and latency, and tells onPose of each new pose of the model once', async () => {
    const told: BodyPose[] = [];
    const b = body(engineGiving(STANDING, { ...STANDING }, { ...STANDING }));
    b.onPose = (pose) => told.push(pose);
    const first = clock + 1000 / 90;
    await stand(b, 0.1);
    expect(told.length).toBeGreaterThanOrEqual(3);
    expect(told.length).toBeLessThanOrEqual(4);  // the stand-in's three poses, the last one once more: its next answer is the same object
    expect(told[0].time).toBeCloseTo(first, 6);  // the first reading: the first pose's window ends there
    for (const pose of told) expect(pose.latency).toBeGreaterThanOrEqual(0);
    clock += 50;
    const later = b.update()!;
    expect(later.time).toBe(b.session.latestReadAt());
    expect(later.latency).toBeCloseTo(clock - later.time, 9);
    expect(told.length).toBeLessThanOrEqual(4);  // no new pose, no word
  });
});

describe('FullBody.feet', () => {
  it('says which feet the foot stage holds planted, from the model\'s contact estimates', async () => {
    const timing = { msPerForward: 1, msPerWindow: 1, windows: 1 };
    const b = body({ online: async () => ({ poses: [STANDING], contacts: [[0.9, 0.1, 0.2, 0.3]], timing }) } as unknown as Engine);
    expect(b.feet).toEqual({ left: false, right: false });
    await stand(b, 0.3);
    expect(b.feet).toEqual({ left: true, right: false });
    const { positions } = b.update()!;
    for (const j of [7, 8]) expect(positions[j][1]).toBeGreaterThanOrEqual(ANKLE_FLOOR - 1e-9);
  });
});

describe('FullBody.calibrate', () => {
  it('says why it cannot calibrate, and changes nothing', async () => {
    const b = body();
    expect(() => b.calibrate()).toThrow(new CalibrationError('the headset is not tracked; calibrate while it is'));
    await stand(b, 0.1, 0.4);  // a head 0.6 m up: sitting on the floor
    expect(() => b.calibrate()).toThrow(/^head measured 0\.\d\d m above the floor; stand up straight/);
    expect(() => b.calibrate({ height: NaN })).toThrow(new TypeError('FullBody.calibrate: height must be a finite number of metres, got NaN'));
    expect(() => b.calibrate({ height: '1.8' as unknown as number })).toThrow(TypeError);
    expect(() => b.calibrate({ height: 180 })).toThrow(new RangeError(
      'FullBody.calibrate: height must be the user\'s standing height in metres, from 1.2 and 2.3; got 180 (centimetres?)'.replace(' and ', ' to ')));
    expect(() => b.calibrate({ height: 0.5 })).toThrow(RangeError);
    expect(() => b.calibrate(5 as never)).toThrow('FullBody.calibrate takes { height, pose } or nothing, got 5');
    expect(() => b.calibrate({ pose: 'A' as 'T' })).toThrow(new TypeError('FullBody.calibrate: pose must be \'T\' (arms out to the sides) or left out, got A'));
    expect(b.scale).toBe(1);
  });

  it('scales a taller person\'s tracking to the model, and draws the body back at their size', async () => {
    const b = body();
    await stand(b, 0.2, 1.1);
    const scale = b.calibrate();
    expect(scale).toBeCloseTo(standingHeadHeight(defaultSkeleton) / (walk.tracking[0].pos[0][1] * 1.1), 12);
    expect(b.root.matrix.elements[0]).toBeCloseTo(1 / scale, 12);
    await stand(b, 0.5, 1.1);
    const pose = b.update()!;
    // The model was given the head at its own standing height …
    expect(b.session.newestTracking()!.pos[0][1]).toBeCloseTo(standingHeadHeight(defaultSkeleton), 12);
    // … and the pose comes back at the person's size: the head on its reading, the wrists on theirs
    // (within 1 cm: the head lifted to the rest pose's height leaves a hanging arm a few mm short),
    // and reach says how far, in their metres.
    expect(distance(pose.positions[15], joint(0, 1.1).pos)).toBeLessThan(1e-6);
    expect(pose.reach.head).toBeLessThan(1e-6);
    for (const [j, k, key] of [[20, 1, 'leftWrist'], [21, 2, 'rightWrist']] as const) {
      const off = distance(pose.positions[j], joint(k, 1.1).pos);
      expect(off).toBeLessThan(0.01);
      expect(pose.reach[key]).toBeCloseTo(off, 9);
    }
  });

  it('takes the user\'s height from an app that knows it, with nothing tracked', () => {
    const b = body();
    const scale = b.calibrate({ height: 1.8 });
    // Eyes at 0.936 of the height (Drillis & Contini), the head joint 10 cm under them.
    expect(scale).toBeCloseTo(standingHeadHeight(defaultSkeleton) / (0.936 * 1.8 - 0.1), 12);
    expect(b.scale).toBe(scale);
    expect(b.root.matrix.elements[0]).toBeCloseTo(1 / scale, 12);
    // The model's own body, by that rule, is its height's.
    const modelHeight = (standingHeadHeight(defaultSkeleton) + 0.1) / 0.936;
    expect(body().calibrate({ height: modelHeight })).toBeCloseTo(1, 12);
  });
});

describe('FullBody.calibrate({ pose: \'T\' })', () => {
  /** The model's joints `joints` as WebXR would read them (viewer and grips), at `time` ms. */
  const readingOf = (time: number, [head, left, right]: LiveSample['joints']): TrackingReading => ({
    time, viewer: head && xrPose(head, VIEWER_TO_HEAD), left: left && { grip: xrPose(left, GRIP_TO_WRIST.left) }, right: right && { grip: xrPose(right, GRIP_TO_WRIST.right) } });
  async function hold(b: FullBody, joints: LiveSample['joints'], seconds: number): Promise<void> {
    for (let i = 0; i < seconds * 90; i++) {
      clock += 1000 / 90;
      b.push(readingOf(clock, joints));
      b.update();
      await new Promise((r) => setTimeout(r, 0));
    }
  }

  it('measures a long-armed person\'s span, and gives the model their hands where its own arms reach', async () => {
    const b = body();
    const person = tPose(1.1, 0.05);  // 1.1 × the model with each arm 5 cm longer
    await hold(b, person, 0.2);
    const scale = b.calibrate({ pose: 'T' });
    const { arm, span } = modelArms(defaultSkeleton);
    expect(scale).toBeCloseTo(standingHeadHeight(defaultSkeleton) / person[0]!.pos[1], 12);
    expect(b.calibration).toEqual({ scale, armScale: expect.closeTo(arm / (arm + 0.05), 12), headHeight: person[0]!.pos[1],
      span: expect.closeTo((span + 0.1) * 1.1, 9) });
    await hold(b, person, 0.5);
    // The model is given its own T-pose: head and hands where its skeleton has them.
    const given = b.session.newestTracking()!.pos;
    tPose().forEach((j, k) => expect(distance(given[k], j!.pos)).toBeLessThan(1e-9));
    // Reach is measured to those places, at the person's size.
    const pose = b.update()!;
    expect(pose.reach.leftWrist).toBeCloseTo(distance(pose.positions[20], tPose(1 / scale)[1]!.pos), 9);
    // A calibration by height alone leaves the arms the model's again.
    b.calibrate();
    expect(b.calibration).toMatchObject({ armScale: 1, span: null });
  });

  it('says why a T-pose is not one, and changes nothing', async () => {
    const b = body();
    await stand(b, 0.2, 1.1);  // standing, arms down
    b.calibrate();
    const before = b.calibration;
    expect(() => b.calibrate({ pose: 'T' })).toThrow(CalibrationError);
    expect(() => b.calibrate({ pose: 'T' })).toThrow(/^not a T-pose: the left hand is 0\.\d\d m below its shoulder; hold both arms straight out/);
    await hold(b, tPose(1.1, -0.2), 0.1);  // elbows bent
    expect(() => b.calibrate({ pose: 'T' })).toThrow(/^arm span 0\.\d\d m is not a T-pose's for this height/);
    await hold(b, tPose(1.1).map((j, k) => (k === 2 ? null : j)) as LiveSample['joints'], 0.1);
    expect(() => b.calibrate({ pose: 'T' })).toThrow('the right hand is not tracked; hold your arms out (a T-pose) while head and both hands are');
    expect(b.calibration).toEqual(before);
  });

  it('takes the arms from a T-pose beside a height told by the app', async () => {
    const b = body();
    await hold(b, tPose(), 0.1);
    b.calibrate({ height: 1.8, pose: 'T' });
    const { arm, span } = modelArms(defaultSkeleton);
    const { scale, armScale } = b.calibration;
    expect(scale).toBeCloseTo(standingHeadHeight(defaultSkeleton) / (0.936 * 1.8 - 0.1), 12);
    expect(armScale).toBeCloseTo(arm / (arm + (span * scale - span) / 2), 12);
  });
});

describe('FullBody.dispose', () => {
  it('refuses to be used afterwards', () => {
    const b = body();
    b.dispose();
    expect(() => b.push(reading(clock))).toThrow('FullBody.push: this body has been disposed');
    expect(() => b.update()).toThrow('FullBody.update: this body has been disposed');
  });
});
