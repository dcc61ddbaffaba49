// The live path draws the head and wrists at the newest tracking, whatever pose the model last gave,
// and its feet on the floor (the foot stage at the display rate, with the newest pose's contacts).
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import type { Engine } from '../../web/lib/Engine';
import type { TrackingFrame } from '../../web/lib/kinematics/features';
import { ANKLE_FLOOR, TOE_FLOOR } from '../../web/lib/kinematics/feet';
import { type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import { LiveSession } from '../../web/lib/live/LiveSession';
import type { LiveSample } from '../../web/lib/live/TrackingResampler';
import type { Contact, PoseFrame } from '../../web/lib/model/synthesis';
import { parseRecording } from '../../web/src/recording/recording';

const walk = parseRecording(readFileSync('public/recordings/walk.json', 'utf8'));
const gt = walk.groundTruth!;
const modelPose = { localRot: gt.localRot[0], rootPos: gt.rootPos[0] };  // what the (stale) model gave
const RAISED: Vec3 = [0, 0.05, 0];  // the controllers since: both 5 cm higher

/** A worker that answers every request with the same pose. */
const engine = { online: async () => ({ poses: [modelPose], timing: { msPerForward: 1, msPerWindow: 5, windows: 1 } }) } as unknown as Engine;

/** Readings at 90 Hz with the controllers raised by RAISED, moving at `speed` (m/s) forwards up to there;
 * the last one at 31/90 s, between two 30 Hz frames. */
async function drawnWrists(reach: boolean, speed = 0) {
  const live = new LiveSession(engine, () => ({ model: 'diffusion', sampling: { steps: 5, samples: 1, mirror: false }, window: 41, smooth: false, reach, feet: false }));
  const frame = walk.tracking[0];
  let reading: Vec3[] = [];
  for (let i = 0; i <= 31; i++) {
    reading = frame.pos.slice(1).map((p) => p.map((v, c) => v + RAISED[c] + (c === 2 ? speed * (i - 31) / 90 : 0)) as Vec3);
    const joints = frame.rot.map((rot, k) => ({ rot, pos: k === 0 ? frame.pos[0] : reading[k - 1] }));
    live.push({ time: i / 90, joints: joints as LiveSample['joints'] });
    await new Promise((r) => setTimeout(r, 0));  // the worker's answers arrive
  }
  const pose = live.pose(performance.now())!;
  const { globalPos } = defaultSkeleton.forwardKinematics(pose.localRot, pose.rootPos);
  return { drawn: [globalPos[20], globalPos[21]] as Vec3[], reading, frame30: live.newestTracking()!.pos.slice(1) as Vec3[], live };
}

const distance = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

describe('live session', () => {
  it('puts the drawn wrists at the newest tracking at display time (reach on)', async () => {
    const { drawn, reading, live } = await drawnWrists(true);
    drawn.forEach((w, k) => expect(distance(w, reading[k])).toBeLessThan(0.005));
    expect(live.handOffsetCm.count).toBe(2);
    expect(live.handOffsetCm.percentile(100)).toBeLessThan(0.5);
  });

  it('puts them at the newest reading, not the 30 Hz frame before it, when the hands move', async () => {
    const { drawn, reading, frame30 } = await drawnWrists(true, 1.5);
    drawn.forEach((w, k) => {
      expect(distance(frame30[k], reading[k])).toBeGreaterThan(0.015);  // 1/90 s at 1.5 m/s: 1.7 cm
      expect(distance(w, reading[k])).toBeLessThan(0.005);
    });
  });

  it('carries the stale body with the head, the head on the headset\'s, so that the hands stay within reach', async () => {
    // The person walked 40 cm on and crouched 10 cm (head and controllers) since the pose the model last gave.
    const live = new LiveSession(engine, () => ({ model: 'diffusion', sampling: { steps: 5, samples: 1, mirror: false }, window: 41, smooth: false, reach: true, feet: false }));
    const frame = walk.tracking[0];
    const walked = (p: number[]) => [p[0], p[1] - 0.1, p[2] + 0.4] as Vec3;
    for (let i = 0; i <= 30; i++) {
      live.push({ time: i / 90, joints: frame.rot.map((rot, k) => ({ rot, pos: walked(frame.pos[k]) })) as LiveSample['joints'] });
      await new Promise((r) => setTimeout(r, 0));
    }
    const pose = live.pose(performance.now())!;
    const { globalPos } = defaultSkeleton.forwardKinematics(pose.localRot, pose.rootPos);
    const model = defaultSkeleton.forwardKinematics(modelPose.localRot, modelPose.rootPos).globalPos;
    const head = walked(frame.pos[0]);
    expect(distance(globalPos[15], head)).toBeLessThan(1e-9);  // on the tracked head, not at the model's head's height
    expect(model[15][1] - head[1]).toBeCloseTo(0.1, 4);
    [20, 21].forEach((j, k) => expect(distance(globalPos[j], walked(frame.pos[k + 1]))).toBeLessThan(0.005));
    expect(live.handOffsetCm.percentile(100)).toBeLessThan(0.5);
  });

  it('draws the model\'s own arms with reach off: 5 cm from the raised controllers', async () => {
    const { drawn, reading, live } = await drawnWrists(false);
    drawn.forEach((w, k) => expect(distance(w, reading[k])).toBeGreaterThan(0.04));
    expect(live.handOffsetCm.count).toBe(0);  // measured only where the hands are put on the controllers
  });
});

describe('live easing', () => {
  it('shows a slow worker\'s newest pose in full one 30 Hz frame after it arrives, not a result interval later', async () => {
    const poses = [modelPose, { localRot: gt.localRot[40], rootPos: gt.rootPos[40] }];
    let answered = 0;
    const slow = { online: () => new Promise((r) => setTimeout(() => r({ poses: [poses[Math.min(answered++, 1)]], timing: { msPerForward: 1, msPerWindow: 5, windows: 1 } }), 150)) } as unknown as Engine;
    const live = new LiveSession(slow, () => ({ model: 'diffusion', sampling: { steps: 5, samples: 1, mirror: false }, window: 41, smooth: false, reach: false, feet: false }));
    const frame = walk.tracking[0];
    const joints = frame.rot.map((rot, k) => ({ rot, pos: frame.pos[k] })) as LiveSample['joints'];
    for (let i = 0; i < 60 && answered < 2; i++) {
      live.push({ time: i / 30, joints });
      await new Promise((r) => setTimeout(r, 20));
    }
    while (live.latestPose() !== poses[1]) await new Promise((r) => setTimeout(r, 5));
    const shown = live.pose(performance.now() + 34)!;  // results came 150 ms apart
    shown.localRot.forEach((m, j) => m.forEach((v, i) => expect(v).toBeCloseTo(poses[1].localRot[j][i], 9)));
  });
});

describe('live requests', () => {
  it('give the worker, when it is free again, the window ending at the newest reading, not at the 30 Hz frame before it', async () => {
    const asked: TrackingFrame[][] = [];
    let answer = () => {};
    const held = { online: (_m: unknown, _s: unknown, recent: TrackingFrame[]) => {
      asked.push(recent);
      return new Promise((r) => { answer = () => r({ poses: [modelPose], contacts: null, timing: { msPerForward: 1, msPerWindow: 5, windows: 1 } }); });
    } } as unknown as Engine;
    const live = new LiveSession(held, () => ({ model: 'diffusion', sampling: { steps: 5, samples: 1, mirror: false }, window: 41, smooth: false, reach: false, feet: false }));
    const frame = walk.tracking[0];
    // The head walks on at 1 m/s along z, read at 90 Hz; the worker is busy until the 5th reading (between two frames).
    const reading = (i: number) => frame.rot.map((rot, k) => ({ rot, pos: k ? frame.pos[k] : [frame.pos[0][0], frame.pos[0][1], frame.pos[0][2] + i / 90] })) as LiveSample['joints'];
    for (let i = 0; i <= 4; i++) live.push({ time: i / 90, joints: reading(i) });
    expect(asked.length).toBe(1);
    answer();
    await new Promise((r) => setTimeout(r, 0));
    expect(asked.length).toBe(2);  // asked again at once: a frame (at 1/30 s) came meanwhile
    const window = asked[1];
    expect(window.length).toBe(2);
    expect(window[1].pos[0][2]).toBeCloseTo(frame.pos[0][2] + 4 / 90, 9);  // at the newest reading, 1/90 s past the frame
    expect(window[0].pos[0][2]).toBeCloseTo(frame.pos[0][2] + 4 / 90 - 1 / 30, 9);  // a 30 Hz frame before it
  });
});

describe('live foot stage', () => {
  /** A live session whose worker answers with `answer()`'s pose and contacts; readings of the standing walker at 30 Hz. */
  function session(answer: () => { pose: PoseFrame; contact: Contact | null }, feet = true) {
    const engine = { online: async () => {
      const { pose, contact } = answer();
      return { poses: [pose], contacts: contact && [contact], timing: { msPerForward: 1, msPerWindow: 5, windows: 1 } };
    } } as unknown as Engine;
    const settings = { model: 'diffusion' as const, sampling: { steps: 5, samples: 1, mirror: false }, window: 41, smooth: false, reach: false, feet };
    const live = new LiveSession(engine, () => settings);
    const frame = walk.tracking[0];
    const joints = frame.rot.map((rot, k) => ({ rot, pos: frame.pos[k] })) as LiveSample['joints'];
    // The display clock runs ahead of the real one (as performance.now(): the results' arrival times), a frame per call.
    let time = performance.now();
    /** One reading, the worker's answer, then the pose drawn `ms` later. */
    const next = async (ms = 1000 / 30) => {
      time += ms;
      live.push({ time: time / 1000, joints });
      await new Promise((r) => setTimeout(r, 0));
      const pose = live.pose(time)!;
      return defaultSkeleton.forwardKinematics(pose.localRot, pose.rootPos).globalPos;
    };
    return { live, settings, next };
  }
  const sunk = (by: number): PoseFrame => ({ localRot: modelPose.localRot, rootPos: [modelPose.rootPos[0], modelPose.rootPos[1] - by, modelPose.rootPos[2]] });

  it('keeps the drawn feet above their floors, and says which are planted', async () => {
    const { live, settings, next } = session(() => ({ pose: sunk(0.1), contact: [1, 0, 1, 0] }));
    let p = await next();
    for (let i = 0; i < 5; i++) p = await next();
    expect(Math.min(p[7][1], p[8][1])).toBeGreaterThanOrEqual(ANKLE_FLOOR - 1e-9);
    expect(Math.min(p[10][1], p[11][1])).toBeGreaterThanOrEqual(TOE_FLOOR - 1e-9);
    expect(live.plantedFeet()).toEqual({ left: true, right: false });
    expect(live.hasContacts()).toBe(true);
    settings.feet = false;
    p = await next();
    expect(Math.min(p[7][1], p[8][1])).toBeLessThan(0);  // the model's own: 10 cm into the floor
    expect(live.plantedFeet()).toBeNull();
  });

  it('holds back a planted foot while the model\'s body slides, and eases it back at most 0.1 s a frame after a stall', async () => {
    let slid = 0;
    let contact: Contact = [1, 1, 1, 1];
    const { next } = session(() => {
      slid += 0.01;  // each answer 1 cm further along x
      return { pose: { localRot: modelPose.localRot, rootPos: [modelPose.rootPos[0] + slid, modelPose.rootPos[1], modelPose.rootPos[2]] }, contact };
    });
    const first = await next();
    let p = first;
    for (let i = 0; i < 15; i++) p = await next();
    expect(slid).toBeGreaterThan(0.14);
    // Held back: the anchor only creeps after the sliding body (its defaults' follow_s).
    for (const j of [7, 8]) expect(Math.hypot(p[j][0] - first[j][0], p[j][2] - first[j][2])).toBeLessThan(0.5 * slid);
    contact = [0, 0, 0, 0];
    const held = p[7];
    await next(0);  // the release is asked for; the foot has not moved yet (no time passed)
    p = await next(10_000);  // a tab in the background for 10 s: one 0.1 s step of the 0.2 s ease
    const own = defaultSkeleton.forwardKinematics(modelPose.localRot, [modelPose.rootPos[0] + slid, modelPose.rootPos[1], modelPose.rootPos[2]]).globalPos[7];
    const along = (p[7][0] - held[0]) / (own[0] - held[0]);
    // The weight falls from 1 to 1/2: the smoothstep leaves half of the way to the anchor.
    expect(along).toBeGreaterThan(0.4);
    expect(along).toBeLessThan(0.6);
  });

  it('keeps feet above the floor without contact estimates (a model description without a contact model)', async () => {
    const { live, next } = session(() => ({ pose: sunk(0.1), contact: null }));
    let p = await next();
    p = await next();
    expect(Math.min(p[7][1], p[8][1])).toBeGreaterThanOrEqual(ANKLE_FLOOR - 1e-9);
    expect(live.plantedFeet()).toEqual({ left: false, right: false });
    expect(live.hasContacts()).toBe(false);
  });
});
