// The minimal example (examples/minimal.html) as an app would run it: the library as `npm run
// build:lib` built it, served as `npm run example` serves it, in headless Chromium with an emulated
// Quest 3 (iwer, installed before the page's scripts run). A person stands as the walk recording
// starts (upright); the avatar's wrists must be on the controllers' wrists and its feet on the floor,
// at the model's size, with a hand raised, and for a taller person once calibrated.
import { existsSync, readFileSync } from 'node:fs';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { ANKLE_FLOOR, TOE_FLOOR } from '../../web/lib/kinematics/feet';
import type { Vec3 } from '../../web/lib/kinematics/rotations';
import { launch, type Logged, openPage, startExample, waitFor } from './harness';
import { distance, expectOnTheFloor, footHeights, installQuest, RIGHT_WRIST, stand as standAt, seen as seenOn, wristOffsets } from './quest';

const TALLER = 1.1;
const AVATAR = '../shared/avatar/quaternius-human-male.glb';

let browser: Browser;
let example: { url: string; stop: () => void };
let page: Page;
let log: Logged;
const stand = (size: number, raised?: Vec3) => standAt(page, size, raised);
const seen = () => seenOn(page);

beforeAll(async () => {
  example = await startExample();
  browser = await launch();
  ({ page, log } = await openPage(browser, example.url, installQuest));
  await waitFor(page, () => (window as any).body && document.querySelector('#VRButton'), 'the model and the VR button', 120_000);
});

afterAll(async () => {
  await browser?.close();
  example?.stop();
});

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

  it('says where the model runs and why, and refuses WebGPU asked for where it cannot run', async () => {
    const here = await page.evaluate(() => ({ backend: (window as any).body.backend, note: (window as any).body.backendNote }));
    console.log('backend:', here);
    expect(here.backend).toBe('wasm');  // headless Chromium: WebGPU in software (or none), which 'auto' passes over
    expect(here.note).toMatch(/^WebGPU .*: using WASM \(\d+ threads?\b/);
    const bare = await launch({ webgpu: false });
    try {
      const { page: other } = await openPage(bare, example.url);
      await waitFor(other, () => (window as any).body, 'the model', 120_000);
      const said = await other.evaluate(async () => {
        const { body } = window as any;
        const webgpu = await body.constructor.create({ model: '/models/bodiffusion.onnx', backend: 'webgpu' }).then((b: any) => { b.dispose(); return 'loaded'; },
          (e: Error) => e.message);
        return { webgpu, backend: body.backend, note: body.backendNote };
      });
      expect(said.webgpu).toBe('FullBody.create: backend \'webgpu\' cannot run here: WebGPU has no adapter here (\'auto\' or \'wasm\' would run on WASM)');
      expect(said.backend).toBe('wasm');
      expect(said.note).toMatch(/^WebGPU has no adapter here: using WASM/);
    } finally {
      await bare.close();
    }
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
    // A wrong runtime folder is named as such, not taken for a bad model.
    expect(messages[2]).toMatch(/^FullBody\.create: runtime: onnxruntime's runtime file is not at http:\/\/127\.0\.0\.1:\d+\/nowhere\/ort-wasm-simd-threaded\.asyncify\.mjs: 404 Not Found$/);
  });
});
