// The live path draws the head and wrists at the newest tracking, whatever pose the model last gave.
import { readFileSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import type { Engine } from '../../web/src/app/Engine';
import { type Vec3 } from '../../web/src/kinematics/rotations';
import { defaultSkeleton } from '../../web/src/kinematics/skeleton';
import { LiveSession } from '../../web/src/live/LiveSession';
import type { LiveSample } from '../../web/src/live/TrackingResampler';
import { parseRecording } from '../../web/src/recording/recording';

const walk = parseRecording(readFileSync('public/recordings/walk.json', 'utf8'));
const gt = walk.groundTruth!;
const modelPose = { localRot: gt.localRot[0], rootPos: gt.rootPos[0] };  // what the (stale) model gave
const RAISED: Vec3 = [0, 0.05, 0];  // the controllers since: both 5 cm higher

/** A worker that answers every request with the same pose. */
const engine = { online: async () => ({ poses: [modelPose], timing: { msPerForward: 1, msPerWindow: 5, windows: 1 } }) } as unknown as Engine;

async function drawnWrists(reach: boolean): Promise<{ drawn: Vec3[]; tracked: Vec3[] }> {
  const live = new LiveSession(engine, () => ({ model: 'diffusion', sampling: { steps: 5, samples: 1 }, window: 41, smooth: false, reach }));
  const frame = walk.tracking[0];
  for (let i = 0; i <= 30; i++) {
    const joints = frame.rot.map((rot, k) => ({ rot, pos: (k === 0 ? frame.pos[k] : frame.pos[k].map((v, c) => v + RAISED[c])) as Vec3 }));
    live.push({ time: i / 90, joints: joints as LiveSample['joints'] });
    await new Promise((r) => setTimeout(r, 0));  // the worker's answers arrive
  }
  const pose = live.pose(performance.now())!;
  const { globalPos } = defaultSkeleton.forwardKinematics(pose.localRot, pose.rootPos);
  return { drawn: [globalPos[20], globalPos[21]] as Vec3[], tracked: live.newestTracking()!.pos.slice(1) as Vec3[] };
}

const distance = (a: Vec3, b: Vec3) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

describe('live session', () => {
  it('puts the drawn wrists at the newest tracking at display time (reach on)', async () => {
    const { drawn, tracked } = await drawnWrists(true);
    drawn.forEach((w, k) => expect(distance(w, tracked[k])).toBeLessThan(0.005));
  });

  it('draws the model\'s own arms with reach off: 5 cm from the raised controllers', async () => {
    const { drawn, tracked } = await drawnWrists(false);
    drawn.forEach((w, k) => expect(distance(w, tracked[k])).toBeGreaterThan(0.04));
  });
});
