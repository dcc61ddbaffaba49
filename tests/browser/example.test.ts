// The minimal example (examples/minimal.html) as an app would run it: the library as `npm run
// build:lib` built it, served as `npm run example` serves it, in headless Chromium with an emulated
// Quest 3 (iwer, installed before the page's scripts run). A person stands as the walk recording
// starts (upright); the avatar's wrists must be on the controllers' wrists and its feet on the floor,
// at the model's size, with a hand raised, and for a taller person once calibrated.
import { existsSync, readFileSync } from 'node:fs';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { ANKLE_FLOOR, TOE_FLOOR } from '../../web/src/kinematics/feet';
import { matrixToQuat, quatToMatrix, type Vec3 } from '../../web/src/kinematics/rotations';
import { parseRecording } from '../../web/src/recording/recording';
import { GRIP_TO_WRIST, toJoint, toSource, VIEWER_TO_HEAD } from '../../web/src/xr/xrPoses';
import { launch, type Logged, openPage, startExample, waitFor } from './harness';

const STANDING = parseRecording(readFileSync('public/recordings/walk.json', 'utf8')).tracking[0];
const [LEFT_WRIST, RIGHT_WRIST] = [20, 21];
const FEET = [7, 8, 10, 11];  // ankles and toes
const TALLER = 1.1;
const AVATAR = '../shared/avatar/quaternius-human-male.glb';

let browser: Browser;
let example: { url: string; stop: () => void };
let page: Page;
let log: Logged;

beforeAll(async () => {
  example = await startExample();
  browser = await launch();
  ({ page, log } = await openPage(browser, example.url, async (p) => {
    await p.addInitScript({ path: 'node_modules/iwer/build/iwer.min.js' });
    await p.addInitScript(() => {
      const IWER = (window as any).IWER;
      const device = new IWER.XRDevice(IWER.metaQuest3);
      device.installRuntime({ forceInstall: true });
      (window as any).xrDevice = device;
    });
  }));
  await waitFor(page, () => (window as any).body && document.querySelector('#VRButton'), 'the model and the VR button', 120_000);
});

afterAll(async () => {
  await browser?.close();
  example?.stop();
});

/** Puts the headset and controllers where a person `size` times the model's, standing, has them;
 * the right wrist `raised` (metres, in the room) from there. */
async function stand(size: number, raised: Vec3 = [0, 0, 0]): Promise<void> {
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

/** In one XR frame: where the controllers put the wrists (their grip spaces carried to the wrist
 * joints), and the avatar's joints as three.js draws them. */
async function seen(): Promise<{ wrists: Record<'left' | 'right', Vec3>; joints: Vec3[]; scale: number }> {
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

const distance = (a: number[], b: number[]) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
const wristOffsets = (s: Awaited<ReturnType<typeof seen>>) => [distance(s.joints[LEFT_WRIST], s.wrists.left), distance(s.joints[RIGHT_WRIST], s.wrists.right)];
const footHeights = (s: Awaited<ReturnType<typeof seen>>) => FEET.map((j) => s.joints[j][1]);

/** Standing: the lower toe near the floor (the recording's person has it 1.6 cm up; the avatar 2–5
 * cm), neither ankle lifted (theirs: 7–8 cm up). Uncalibrated, the taller person's toes are 11 cm up. */
function expectOnTheFloor([leftAnkle, rightAnkle, leftToe, rightToe]: number[]): void {
  expect(Math.min(leftToe, rightToe)).toBeGreaterThan(-0.03);
  expect(Math.min(leftToe, rightToe)).toBeLessThan(0.07);
  expect(Math.max(leftAnkle, rightAnkle)).toBeLessThan(0.13);
}

describe('the minimal example, with an emulated headset', () => {
  it('enters VR from the button and draws a body', async () => {
    await stand(1);
    await page.click('#VRButton');
    await waitFor(page, () => (window as any).xrDevice.activeSession && (window as any).body.pose, 'the first pose in VR', 30_000);
    await page.waitForTimeout(2500);  // the model's window fills with the standing person
    for (const joint of (await seen()).joints) for (const v of joint) expect(Number.isFinite(v)).toBe(true);
  });

  it('puts the avatar\'s wrists on the controllers and its feet on the floor', async () => {
    const s = await seen();
    console.log('model size: wrists off by (m)', wristOffsets(s), 'feet at (m)', footHeights(s));
    for (const d of wristOffsets(s)) expect(d).toBeLessThan(0.01);
    expectOnTheFloor(footHeights(s));
    // The foot stage ('locked', the default): never under its floors (1 mm for float32 bones).
    const [leftAnkle, rightAnkle, leftToe, rightToe] = footHeights(s);
    expect(Math.min(leftAnkle, rightAnkle)).toBeGreaterThanOrEqual(ANKLE_FLOOR - 1e-3);
    expect(Math.min(leftToe, rightToe)).toBeGreaterThanOrEqual(TOE_FLOOR - 1e-3);
  });

  it('says which feet are planted, and refuses a `feet` that is neither locked nor free', async () => {
    const said = await page.evaluate(async () => {
      const { body } = window as any;
      const bad = await body.constructor.create({ model: '/models/bodiffusion.onnx', feet: 'stuck' }).then(() => 'loaded', (e: Error) => `${e.name}: ${e.message}`);
      return { feet: body.feet, bad };
    });
    expect(said.bad).toBe('TypeError: FullBody.create: feet must be one of locked, free, got "stuck"');
    expect(Object.keys(said.feet).sort()).toEqual(['left', 'right']);
    expect(Object.values(said.feet).every((v) => typeof v === 'boolean')).toBe(true);
  });

  it('follows a raised controller', async () => {
    const before = (await seen()).joints[RIGHT_WRIST];
    await stand(1, [0.05, 0.25, 0.1]);
    await page.waitForTimeout(1500);
    const s = await seen();
    console.log('hand raised: moved (m)', distance(s.joints[RIGHT_WRIST], before), 'wrists off by (m)', wristOffsets(s), 'feet at (m)', footHeights(s));
    expect(distance(s.joints[RIGHT_WRIST], before)).toBeGreaterThan(0.25);
    for (const d of wristOffsets(s)) expect(d).toBeLessThan(0.01);
    expectOnTheFloor(footHeights(s));
  });

  it('calibrates a taller person from a trigger pull: wrists on the controllers, feet on the floor', async () => {
    await stand(TALLER);
    await page.waitForTimeout(2500);
    console.log('taller, not calibrated: feet at (m)', footHeights(await seen()));
    await page.evaluate(() => {
      const trigger = (window as any).xrDevice.controllers.right;
      trigger.updateButtonValue('trigger', 1);
      setTimeout(() => trigger.updateButtonValue('trigger', 0), 150);
    });
    await waitFor(page, () => (window as any).body.scale !== 1, 'the calibration', 10_000);
    await page.waitForTimeout(2500);  // a fresh window of the scaled tracking
    const s = await seen();
    console.log('taller, calibrated: scale', s.scale, 'wrists off by (m)', wristOffsets(s), 'feet at (m)', footHeights(s));
    expect(Math.abs(s.scale * TALLER - 1)).toBeLessThan(0.04);
    for (const d of wristOffsets(s)) expect(d).toBeLessThan(0.01);
    expectOnTheFloor(footHeights(s));
    expect(await page.locator('#status').textContent()).toMatch(/^Calibrated: tracking scaled by 0\.9\d\d\.$/);
  });

  it.skipIf(!existsSync(AVATAR))('loads a GLB avatar and puts it where the mannequin is', async () => {
    const bytes = [...readFileSync(AVATAR)];
    const offsets = await page.evaluate(async (bytes) => {
      const { body, avatar } = window as any;
      const glb = await body.constructor.loadAvatar(new Blob([new Uint8Array(bytes)]));
      body.root.add(glb.root);
      body.applyTo(avatar);
      body.applyTo(glb);
      const ours = avatar.jointPositions();
      const offsets = glb.jointPositions().map((p: number[] | null, j: number) => (p ? Math.hypot(...p.map((v, i) => v - ours[j][i])) : 0));
      body.root.remove(glb.root);
      return offsets;
    }, bytes);
    console.log('GLB avatar: joints off the mannequin\'s by at most (m)', Math.max(...offsets));
    expect(Math.max(...offsets)).toBeLessThan(0.002);
  });

  it('says what is wrong with an avatar it cannot use', async () => {
    const message = await page.evaluate(() => (window as any).body.constructor.loadAvatar(new Blob(['not a GLB']))
      .then(() => 'loaded', (e: Error) => e.message));
    expect(message).toMatch(/^FullBody\.loadAvatar: the file cannot be used as an avatar: ./);
  });

  it('takes onnxruntime\'s files from the folder an app names (`runtime`), and refuses a runtime that is not a URL', async () => {
    const said = await page.evaluate(async () => {
      const { constructor: FullBody } = (window as any).body;
      const other = await FullBody.create({ model: '/models/bodiffusion.onnx', runtime: '/lib/ort', backend: 'wasm' });
      other.dispose();
      return FullBody.create({ model: '/models/bodiffusion.onnx', runtime: 5 }).then(() => 'loaded', (e: Error) => e.message);
    });
    expect(said).toBe('FullBody.create: runtime must be the URL of onnxruntime-web\'s folder, got 5');
  });

  it('logs no errors to the console', () => {
    expect(log.errors).toEqual([]);
  });

  // Last: the browser logs the 404s itself.
  it('says which file is missing when a model or an avatar cannot be loaded', async () => {
    const messages = await page.evaluate(() => {
      const { constructor: FullBody } = (window as any).body;
      const said = (p: Promise<unknown>) => p.then(() => 'loaded', (e: Error) => e.message);
      return Promise.all([said(FullBody.create({ model: '/models/missing.onnx' })), said(FullBody.loadAvatar('/models/missing.glb')),
        said(FullBody.create({ model: '/models/bodiffusion.onnx', runtime: '/nowhere/', backend: 'wasm' }))]);
    });
    expect(messages[0]).toMatch(/^FullBody could not load the model http:\/\/127\.0\.0\.1:\d+\/models\/missing\.onnx: http:\/\/127\.0\.0\.1:\d+\/models\/missing\.json: 404 Not Found$/);
    expect(messages[1]).toBe('FullBody.loadAvatar: /models/missing.glb: 404 Not Found');
    expect(messages[2]).toMatch(/^FullBody could not load the model .*bodiffusion\.onnx: .*\/nowhere\//);
  });
});
