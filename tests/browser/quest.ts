/**
 * An app's page with an emulated Quest 3 (iwer, installed before the page's scripts run), and what a
 * test reads of it: a person standing as the walk recording starts, their controllers' wrists, and
 * the avatar's joints (the page's `window.avatar`) in the same XR frame.
 */
import { readFileSync } from 'node:fs';
import type { Page } from 'playwright-core';
import { expect } from 'vitest';
import { matrixToQuat, quatToMatrix, type Vec3 } from '../../web/lib/kinematics/rotations';
import { GRIP_TO_WRIST, toJoint, toSource, VIEWER_TO_HEAD } from '../../web/lib/xr/xrPoses';
import { parseRecording } from '../../web/src/recording/recording';

const STANDING = parseRecording(readFileSync('public/recordings/walk.json', 'utf8')).tracking[0];
export const [LEFT_WRIST, RIGHT_WRIST] = [20, 21];
const FEET = [7, 8, 10, 11];  // ankles and toes

/** openPage's `setup`: the headset, as `window.xrDevice`. */
export async function installQuest(page: Page): Promise<void> {
  await page.addInitScript({ path: 'node_modules/iwer/build/iwer.min.js' });
  await page.addInitScript(() => {
    const IWER = (window as any).IWER;
    const device = new IWER.XRDevice(IWER.metaQuest3);
    device.installRuntime({ forceInstall: true });
    (window as any).xrDevice = device;
  });
}

/** Puts the headset and controllers where a person `size` times the model's, standing, has them;
 * the right wrist `raised` (metres, in the room) from there. */
export async function stand(page: Page, size: number, raised: Vec3 = [0, 0, 0]): Promise<void> {
  const joint = (k: number) => ({ rot: STANDING.rot[k], pos: STANDING.pos[k].map((v, i) => v * size + (k === 2 ? raised[i] : 0)) as Vec3 });
  const device = (k: number, offset: typeof VIEWER_TO_HEAD) => {
    const { rot, pos } = toSource(joint(k), offset);
    return { pos, quat: matrixToQuat(rot) };
  };
  const poses = { head: device(0, VIEWER_TO_HEAD), left: device(1, GRIP_TO_WRIST.left), right: device(2, GRIP_TO_WRIST.right) };
  await page.evaluate((poses) => {
    const device = (window as any).xrDevice;
    const place = (target: any, { pos, quat }: { pos: number[]; quat: number[] }) => {
      target.position.set(pos[0], pos[1], pos[2]);
      target.quaternion.set(quat[0], quat[1], quat[2], quat[3]);
    };
    place(device, poses.head);
    place(device.controllers.left, poses.left);
    place(device.controllers.right, poses.right);
  }, poses);
}

export interface Seen { wrists: Record<'left' | 'right', Vec3>; joints: Vec3[]; scale: number }

/** In one XR frame: where the controllers put the wrists (their grip spaces carried to the wrist
 * joints), and the avatar's joints as three.js draws them. */
export async function seen(page: Page): Promise<Seen> {
  const raw = await page.evaluate(() => new Promise<any>((resolve) => {
    const session = (window as any).xrDevice.activeSession;
    session.requestReferenceSpace('local-floor').then((space: XRReferenceSpace) => session.requestAnimationFrame((_t: number, frame: XRFrame) => {
      const grips: Record<string, { p: number[]; q: number[] }> = {};
      for (const source of session.inputSources as XRInputSource[]) {
        const { position: p, orientation: q } = frame.getPose(source.gripSpace!, space)!.transform;
        grips[source.handedness] = { p: [p.x, p.y, p.z], q: [q.x, q.y, q.z, q.w] };
      }
      resolve({ grips, joints: (window as any).avatar.jointPositions(), scale: (window as any).body.scale });
    }));
  }));
  const wrist = (side: 'left' | 'right') => toJoint({ rot: quatToMatrix(raw.grips[side].q), pos: raw.grips[side].p }, GRIP_TO_WRIST[side]).pos;
  return { wrists: { left: wrist('left'), right: wrist('right') }, joints: raw.joints, scale: raw.scale };
}

export const distance = (a: number[], b: number[]) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
export const wristOffsets = (s: Seen) => [distance(s.joints[LEFT_WRIST], s.wrists.left), distance(s.joints[RIGHT_WRIST], s.wrists.right)];
export const footHeights = (s: Seen) => FEET.map((j) => s.joints[j][1]);

/** Standing: the lower toe near the floor (the recording's person has it 1.6 cm up; the avatar 2–5
 * cm), neither ankle lifted (theirs: 7–8 cm up). Uncalibrated, the taller person's toes are 11 cm up. */
export function expectOnTheFloor([leftAnkle, rightAnkle, leftToe, rightToe]: number[]): void {
  expect(Math.min(leftToe, rightToe)).toBeGreaterThan(-0.03);
  expect(Math.min(leftToe, rightToe)).toBeLessThan(0.07);
  expect(Math.max(leftAnkle, rightAnkle)).toBeLessThan(0.13);
}
