// The library's class on the live path with a stand-in worker: bad readings are refused by name,
// a non-finite model pose never comes out, calibration scales tracking in and the body back out,
// and it says which feet are planted.
import { readFileSync } from 'node:fs';
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import type { Engine } from '../../web/src/app/Engine';
import { FullBody, type TrackingReading } from '../../web/src/FullBody';
import { matrixToQuat, type Vec3 } from '../../web/src/kinematics/rotations';
import { defaultSkeleton } from '../../web/src/kinematics/skeleton';
import type { PoseFrame } from '../../web/src/model/synthesis';
import { PoseGuard } from '../../web/src/model/poseGuard';
import { parseRecording } from '../../web/src/recording/recording';
import { BodyView } from '../../web/src/xr/BodyView';
import { standingHeadHeight } from '../../web/src/xr/calibration';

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
  return FullBody.attach(engine, view, () => ({ model: 'diffusion', sampling: { steps: 5, samples: 1 }, window: 41, smooth: false, reach: true, feet: true }), guard);
}

/** The recording's first frame as a reading, positions `size` times the model's. */
function reading(time: number, size = 1): TrackingReading {
  const f = walk.tracking[0];
  const joint = (k: number) => ({ position: f.pos[k].map((v) => v * size) as Vec3, rotation: matrixToQuat(f.rot[k]) });
  return { time, head: joint(0), leftWrist: joint(1), rightWrist: joint(2) };
}

/** Readings at 90 Hz for `seconds`, each display frame's pose drawn, the worker's answers let in between. */
async function stand(b: FullBody, seconds: number, size = 1): Promise<void> {
  for (let i = 0; i <= seconds * 90; i++) {
    b.push(reading(i / 90, size));
    b.update();
    await new Promise((r) => setTimeout(r, 0));
  }
}

const distance = (a: number[], b: number[]) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

describe('FullBody.push', () => {
  it('refuses a bad reading, saying what is wrong, and goes on with good ones', async () => {
    const b = body();
    const good = reading(0);
    expect(() => b.push({ ...good, leftWrist: { ...good.leftWrist!, position: [0, NaN, 1] } })).toThrow(
      new TypeError('FullBody.push: leftWrist.position must be 3 finite numbers (metres), got [0, NaN, 1]'));
    expect(() => b.push({ ...good, head: { ...good.head!, rotation: [0, 0, 0, 0] } })).toThrow(/head\.rotation must be a quaternion \[x, y, z, w\] of 4 finite numbers, not all 0; got \[0, 0, 0, 0\]/);
    expect(() => b.push({ ...good, rightWrist: undefined } as unknown as TrackingReading)).toThrow(/rightWrist is missing; it must be \{ position, rotation \}, or null where it is not tracked/);
    expect(() => b.push({ ...good, time: Infinity })).toThrow('FullBody.push: time must be a finite number of seconds, got Infinity');
    expect(() => b.push(null as unknown as TrackingReading)).toThrow(/a reading is \{ time, head, leftWrist, rightWrist \}, got null/);
    await stand(b, 0.5);
    expect(b.update()!.positions.flat().every(Number.isFinite)).toBe(true);
  });

  it('takes null for a joint that is not tracked', async () => {
    const b = body();
    await stand(b, 0.2);
    b.push({ ...reading(1), leftWrist: null });
    await new Promise((r) => setTimeout(r, 0));
    expect(b.session.resampler.state[1]).toBe('holding');
    expect(b.update()!.positions.flat().every(Number.isFinite)).toBe(true);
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

  it('puts the wrists at the readings (reach), and applyTo poses an avatar with it', async () => {
    const b = body();
    await stand(b, 0.5);
    const pose = b.update()!;
    expect(distance(pose.positions[20], walk.tracking[0].pos[1])).toBeLessThan(1e-6);
    expect(distance(pose.positions[21], walk.tracking[0].pos[2])).toBeLessThan(1e-6);
    const drawn: { rootPos?: Vec3 } = {};
    b.applyTo({ setPose: (_localRot, rootPos) => { drawn.rootPos = rootPos; } });
    expect(drawn.rootPos).toEqual(pose.positions[0]);
    expect(() => b.applyTo({} as never)).toThrow('FullBody.applyTo needs an avatar: a Mannequin, or one from FullBody.loadAvatar');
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
    for (const j of [7, 8]) expect(positions[j][1]).toBeGreaterThanOrEqual(0.06 - 1e-9);  // ANKLE_FLOOR
  });
});

describe('FullBody.calibrate', () => {
  it('says why it cannot calibrate, and changes nothing', async () => {
    const b = body();
    expect(() => b.calibrate()).toThrow('the headset is not tracked; calibrate while it is');
    await stand(b, 0.1, 0.4);  // a head 0.6 m up: sitting on the floor
    expect(() => b.calibrate()).toThrow(/^head measured 0\.\d\d m above the floor; stand up straight/);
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
    // … and the pose comes back at the person's size: the wrists on their readings.
    expect(distance(pose.positions[20], reading(0, 1.1).leftWrist!.position)).toBeLessThan(1e-6);
    expect(distance(pose.positions[21], reading(0, 1.1).rightWrist!.position)).toBeLessThan(1e-6);
  });
});

describe('FullBody.dispose', () => {
  it('refuses to be used afterwards', () => {
    const b = body();
    b.dispose();
    expect(() => b.push(reading(0))).toThrow('FullBody.push: this body has been disposed');
    expect(() => b.update()).toThrow('FullBody.update: this body has been disposed');
  });
});
