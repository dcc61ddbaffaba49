// The built demo in headless Chromium: WASM and WebGPU, against the Node-side reference (the model's
// poses: with the foot stage off, `?feet=free`; feet.test.ts holds the stage to Node's).
import { existsSync, readFileSync } from 'node:fs';
import { cpus } from 'node:os';
import * as ort from 'onnxruntime-web';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { defaultSkeleton } from '../../web/lib/kinematics/skeleton';
import { MirrorAveraged } from '../../web/lib/model/MirrorAveraged';
import { checkSidecar, DiffusionModel, windowsPerCall } from '../../web/lib/model/models';
import type { Sampling } from '../../web/lib/worker/protocol';
import { initialSampling, samplingLabel, wasmThreads } from '../../web/lib/model/pageSampling';
import { type PoseFrame, synthesizeOffline } from '../../web/lib/model/synthesis';
import { parseRecording, type Recording } from '../../web/src/recording/recording';
import { launch, openPage, startPreview, waitFor } from './harness';

ort.env.wasm.numThreads = 1;
const AVATAR = '../shared/avatar/quaternius-human-male.glb';
// In the page (see harness.openPage): the demo's read-only test interface.
declare const api: () => any;

let browser: Browser;
let preview: { url: string; stop: () => void };
let reference: PoseFrame[];  // the model's default sampling
let referenceOnWasm: PoseFrame[];  // what the page runs on WASM unless asked for more
let onWasm: Sampling & { note: string };  // its sampling there
let referenceFourSamples: PoseFrame[];  // what `?samples=4` asks for
let referenceInt8: PoseFrame[];  // the default on WASM: int8 weights, its sampling there
let walk: Recording;

beforeAll(async () => {
  preview = await startPreview();
  browser = await launch();
  const sidecar = checkSidecar(JSON.parse(readFileSync('public/models/bodiffusion.json', 'utf8')));
  const session = await ort.InferenceSession.create(readFileSync('public/models/bodiffusion.onnx'), { executionProviders: ['wasm'] });
  const model = new DiffusionModel(session, ort.Tensor, sidecar);
  const d = sidecar.diffusion!;
  onWasm = initialSampling({ steps: d.default_steps, samples: d.default_samples ?? 1, mirror: d.default_mirror ?? false }, 'wasm',
    { steps: null, samples: null, mirror: null });
  const asShown = (m: DiffusionModel) => (onWasm.mirror ? new MirrorAveraged(m) : m);  // the page's default, mirror-averaged or not
  walk = parseRecording(readFileSync('public/recordings/walk.json', 'utf8'));
  reference = await synthesizeOffline(asShown(model), defaultSkeleton, walk.tracking, { reach: true });  // the page's default
  model.samples = onWasm.samples;
  referenceOnWasm = await synthesizeOffline(asShown(model), defaultSkeleton, walk.tracking, { reach: true });
  model.samples = 4;
  referenceFourSamples = await synthesizeOffline(asShown(model), defaultSkeleton, walk.tracking, { reach: true });
  // What the page loads on WASM unless ?weights=float32: the sidecar's int8 variant.
  const int8 = new DiffusionModel(await ort.InferenceSession.create(readFileSync(`public/models/${sidecar.wasm_variant}`),
    { executionProviders: ['wasm'] }), ort.Tensor, sidecar);
  int8.samples = onWasm.samples;
  referenceInt8 = await synthesizeOffline(asShown(int8), defaultSkeleton, walk.tracking,
    { reach: true, batch: windowsPerCall(sidecar, sidecar.wasm_variant!) });  // one window a call, as the worker runs it
});

afterAll(async () => {
  await browser?.close();
  preview?.stop();
});

function worstPoseDiff(page: { localRot: number[][]; rootPos: number[] }[], ref: PoseFrame[]): number {
  let worst = 0;
  ref.forEach((p, f) => {
    p.rootPos.forEach((v, i) => { worst = Math.max(worst, Math.abs(v - page[f].rootPos[i])); });
    p.localRot.forEach((m, j) => m.forEach((v, i) => { worst = Math.max(worst, Math.abs(v - page[f].localRot[j][i])); }));
  });
  return worst;
}

async function canvasStats(page: Page) {
  return page.evaluate(() => {
    const src = document.querySelector('#app canvas') as HTMLCanvasElement;
    const c = document.createElement('canvas');
    c.width = 160;
    c.height = 100;
    const ctx = c.getContext('2d')!;
    ctx.drawImage(src, 0, 0, c.width, c.height);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    const colours = new Set<number>();
    for (let i = 0; i < px.length; i += 4) colours.add((px[i] >> 3) * 1024 + (px[i + 1] >> 3) * 32 + (px[i + 2] >> 3));
    return { colours: colours.size };
  });
}

describe('demo page on WASM', () => {
  let page: Page;
  let log: { errors: string[] };

  beforeAll(async () => {
    // float32 on WASM too, so that the page's numbers can be held to the Node-side reference's.
    ({ page, log } = await openPage(browser, `${preview.url}?backend=wasm&weights=float32&feet=free`));
    await waitFor(page, () => api()?.ready(), 'the offline synthesis');
  });

  it('runs on WASM and shows its timings', async () => {
    // The README's demo command serves the built site with cross-origin isolation: WASM runs on as
    // many threads as the page takes of this machine's cores (up to four).
    const threads = Number((await page.evaluate(() => api().backend())).match(/^wasm .*\((\d+) threads\)/)?.[1]);
    expect(threads).toBe(wasmThreads(cpus().length));
    if (cpus().length > 1) expect(threads).toBeGreaterThan(1);
    const hud = await page.locator('#hud pre').textContent();
    expect(hud).toMatch(/denoiser\s+\d+\.\d+ ms \/ call/);
    expect(hud).toMatch(/window\s+\d+\.\d+ ms/);
    // The model's own default, as many samples as WASM affords, mirror-averaged where the model says so.
    expect(hud).toContain(`BoDiffusion, ${samplingLabel(onWasm, onWasm)}, IK\n`);
  });

  it('shows the synthesis\'s jitter over consecutive frames, though this page draws fewer than 30 a second', async () => {
    // Jerk taken over the frames a slow page happens to show (every second, fourth, a loop) read as
    // thousands; the clip's jitter is a few units (m/s³ ÷ 100, the ground truth's about 1).
    const readings: number[] = [];
    for (let i = 0; i < 20; i++) {
      const m = (await page.locator('#hud pre').textContent())!.match(/jitter\s+([\d.]+) \(m\/s³ ÷ 100\)/);
      if (m) readings.push(Number(m[1]));
      await page.waitForTimeout(250);
    }
    expect(readings.length).toBeGreaterThan(10);
    expect(Math.max(...readings)).toBeLessThan(30);
  });

  it('synthesises what the Node-side reference synthesises (as many samples per window as WASM affords)', async () => {
    // Where the model's default is more samples than WASM affords at its steps, the page says it takes fewer.
    expect((await page.evaluate(() => api().status())).includes('per window on WASM')).toBe(onWasm.note !== '');
    const poses = await page.evaluate(() => api().offlinePoses());
    expect(poses.length).toBe(referenceOnWasm.length);
    expect(worstPoseDiff(poses, referenceOnWasm)).toBeLessThan(1e-3);
    // The hands are on the tracking (IK on by default): each wrist where the recording has it, or,
    // where the tracked wrist is beyond the arm's length from the predicted shoulder, the arm
    // straight and pointing at it (reach.ts), short of it by no more than that excess.
    const arm = (elbow: number, wrist: number) => Math.hypot(...defaultSkeleton.offsets[elbow]) + Math.hypot(...defaultSkeleton.offsets[wrist]);
    poses.forEach((p: { localRot: number[][]; rootPos: number[] }, f: number) => {
      const { globalPos } = defaultSkeleton.forwardKinematics(p.localRot.map((m) => Float64Array.from(m)), p.rootPos);
      for (const [shoulder, elbow, joint, k] of [[16, 18, 20, 1], [17, 19, 21, 2]]) {
        const target = walk.tracking[f].pos[k];
        const beyond = Math.max(0, Math.hypot(...globalPos[shoulder].map((v, i) => v - target[i])) - arm(elbow, joint));
        expect(Math.hypot(...globalPos[joint].map((v, i) => v - target[i]))).toBeLessThan(0.01 + beyond);
      }
    });
  });

  it('moves the avatar bones along the synthesised motion', async () => {
    const a = await page.evaluate(() => ({ joints: api().avatarJoints(), frame: api().frameAt() }));
    await page.waitForTimeout(700);
    const b = await page.evaluate(() => ({ joints: api().avatarJoints(), frame: api().frameAt() }));
    expect(b.frame).not.toBe(a.frame);
    const moved = a.joints.some((p: number[], j: number) => Math.hypot(...p.map((v, i) => v - b.joints[j][i])) > 1e-3);
    expect(moved).toBe(true);
    // The skinned bones sit where FK of the reference puts the joints.
    const frame = await page.evaluate(() => { api().state.playing = false; return api().frameAt(); });
    await page.waitForTimeout(200);
    const joints = await page.evaluate(() => api().avatarJoints());
    const fk = defaultSkeleton.forwardKinematics(referenceOnWasm[frame].localRot, referenceOnWasm[frame].rootPos).globalPos;
    fk.forEach((p, j) => expect(Math.hypot(...p.map((v, i) => v - joints[j][i]))).toBeLessThan(2e-3));
    await page.evaluate(() => { api().state.playing = true; });
  });

  it('renders a picture that is not blank', async () => {
    expect((await canvasStats(page)).colours).toBeGreaterThan(30);
    // A blank or single-colour screenshot compresses to a few kilobytes; a rendered scene does not.
    expect((await page.screenshot()).length).toBeGreaterThan(40_000);
  });

  it('reports a corrupt recording and keeps playing the previous one', async () => {
    const before = await page.evaluate(() => api().recordingFrames());
    await page.evaluate(() => api().loadRecordingText('{"format": "bodiffusion-recording", "version": 1, "fps": 30, "fra', 'broken.json'));
    const status = await page.evaluate(() => api().status());
    expect(status).toMatch(/Could not load broken\.json: not valid JSON/);
    expect(status).toMatch(/Still playing the previous recording/);
    expect(await page.evaluate(() => api().recordingFrames())).toBe(before);
    await page.evaluate(() => { (window as any).f1 = api().frameAt(); });
    await waitFor(page, () => api().frameAt() !== (window as any).f1, 'playback to go on', 10_000);
    expect(await page.evaluate(() => api().ready())).toBe(true);
  });

  it.skipIf(!existsSync(AVATAR))('loads a GLB avatar and drives it', async () => {
    await page.evaluate(() => { api().state.playing = false; });
    const bytes = [...readFileSync(AVATAR)];
    await page.evaluate(async (b) => api().loadAvatarBytes(new Uint8Array(b).buffer, 'quaternius-human-male.glb'), bytes);
    expect(await page.evaluate(() => api().status())).toMatch(/2\d of 22 joints mapped/);
    const a = await page.evaluate(() => api().glbJoints());
    await page.evaluate(() => { api().state.time += 0.5; });
    await page.waitForTimeout(300);
    const b = await page.evaluate(() => api().glbJoints());
    expect(a[20]).not.toEqual(b[20]);
    // It stands where the body is: in one frame, its hip, hand and foot bones in the room on the
    // 22-joint body's joints (the hidden mannequin's). They are put there, so 2 mm (as the
    // mannequin's own bones are held to above) is rounding's room; before the fix they were 95 cm off.
    const { glb, body } = await page.evaluate(() => ({ glb: api().glbJoints(), body: api().avatarJoints() }));
    for (const j of [0, 1, 2, 7, 8, 10, 11, 20, 21]) {
      expect(Math.hypot(...glb[j].map((v: number, i: number) => v - body[j][i])), `joint ${j}`).toBeLessThan(2e-3);
    }
    // A broken file is refused, saying why, and the avatar loaded before stays.
    await page.evaluate(async (b) => api().loadAvatarBytes(new Uint8Array(b).buffer, 'broken.glb'), bytes.slice(0, 40_000));
    expect(await page.evaluate(() => api().status())).toMatch(/^Could not use broken\.glb as an avatar: it is truncated: its header says \d+ bytes, the file has 40000$/);
    expect(await page.evaluate(() => api().glbJoints())).toEqual(glb);
    await page.evaluate(() => { api().state.playing = true; });
  });

  it('exports BVH', async () => {
    const bvh = await page.evaluate(() => api().bvh());
    expect(bvh).toMatch(/^HIERARCHY\nROOT pelvis/);
    expect(bvh).toMatch(/Frames: 86/);
  });

  it('logs no errors to the console', () => {
    expect(log.errors).toEqual([]);
  });
});

describe('demo page sampling from the query', () => {
  it('takes the sampling from the query, and says what it ignored', async () => {
    const { page: asked, log: askedLog } = await openPage(browser, `${preview.url}?backend=wasm&weights=float32&samples=4&steps=lots&model=bodiffusion&smoothing=maybe&feet=free`);
    await waitFor(asked, () => api()?.ready(), 'the offline synthesis with 4 samples');
    const status = await asked.evaluate(() => api().status());
    expect(status).toMatch(/Ignored steps=lots: it must be a whole number from 1 to 50/);
    expect(status).toMatch(/Ignored model=bodiffusion: it must be one of diffusion, regression/);
    expect(status).toMatch(/Ignored smoothing=maybe: it must be one of on, off/);
    expect(worstPoseDiff(await asked.evaluate(() => api().offlinePoses()), referenceFourSamples)).toBeLessThan(1e-3);
    expect(askedLog.errors).toEqual([]);
    await asked.close();
  });
});

describe('live path (a recording replayed as a live stream)', () => {
  it('follows the stream, holds and eases a lost hand, and recovers', async () => {
    const { page, log } = await openPage(browser, `${preview.url}?backend=wasm&source=stream&recording=salsa.json`);
    const first = await waitFor(page, () => api()?.live()?.pose && api().live(), 'the first live pose', 120_000);
    const finite = (x: unknown) => JSON.stringify(x).indexOf('null') < 0;
    const pelvisUnderHead = (l: any) => Math.hypot(l.pose.rootPos[0] - l.tracking.pos[0][0], l.pose.rootPos[2] - l.tracking.pos[0][2]);
    expect(pelvisUnderHead(first)).toBeLessThan(0.35);
    await page.evaluate(() => api().dropJoint(1, true));
    await page.waitForTimeout(300);
    expect((await page.evaluate(() => api().live())).state[1]).toBe('holding');
    await page.waitForTimeout(1500);
    const lost = await page.evaluate(() => api().live());
    expect(lost.state[1]).toBe('neutral');
    expect(finite(lost.pose)).toBe(true);
    expect(await page.locator('#hud pre').textContent()).toMatch(/LOST: left hand neutral/);
    expect(await page.locator('#hud pre').textContent()).toMatch(/model\s+BoDiffusion, \d+ steps? × \d+ samples?(, mirror-averaged)?, 1€ filter, IK\n/);  // both on by default
    await page.evaluate(() => api().dropJoint(1, false));
    await page.waitForTimeout(800);
    const back = await page.evaluate(() => api().live());
    expect(back.state[1]).toBe('tracked');
    expect(pelvisUnderHead(back)).toBeLessThan(0.35);
    expect(log.errors).toEqual([]);
    await page.close();
  });
});

describe('demo page without a usable model', () => {
  for (const [what, body, message] of [
    ['missing', null, /The model could not be loaded: .*bodiffusion(\.int8)?\.onnx: 404/],
    ['corrupt', Buffer.from('this is not an onnx model'), /could not be loaded as an ONNX model/],
  ] as const) {
    it(`says clearly that the model file is ${what}`, async () => {
      const page = await browser.newPage();
      await page.addInitScript(() => { (window as any).api = () => (window as any).__bodiffusion; });
      await page.route(/models\/bodiffusion(\.int8)?\.onnx$/, (route) =>
        (body ? route.fulfill({ status: 200, body, contentType: 'application/octet-stream' }) : route.fulfill({ status: 404, body: 'not found' })));
      await page.goto(`${preview.url}?backend=wasm`);
      const status = await waitFor(page, () => /could not be loaded/.test(api()?.status() ?? '') && api().status(), 'the error message', 60_000);
      expect(status).toMatch(message);
      expect(await page.evaluate(() => document.querySelector('#status')!.className)).toBe('error');
      await page.close();
    });
  }
});

describe('demo page on WASM, int8 weights (the default there)', () => {
  it('loads the int8 variant, says so, and synthesises what Node synthesises with it', async () => {
    const { page, log } = await openPage(browser, `${preview.url}?backend=wasm&feet=free`);
    await waitFor(page, () => api()?.ready(), 'the offline synthesis');
    expect(await page.evaluate(() => api().backend())).toMatch(/^wasm .*diffusion: int8 weights/);
    // Chromium's int8 products are not always bit-equal to Node's (the final fit shipped in the morning of
    // 2026-12-22, per frame: median 0, 90th percentile 0.008, one window of 86 at 0.050): another draw of
    // the quantisation's own noise, which moves Node's poses from float32 by a median 0.008, max 0.023. Its
    // worst frame is a draw too (the foot-loss model's: the page's 0.027 from float32, Node's 0.016). So the
    // page must be within that noise of Node's int8 body on the median frame and of the float32 body on
    // the 90th-percentile frame, and no frame may be broken (a wrong window is off by tenths: rotations
    // and metres); a wrong model or kernel would be far outside all three.
    const poses = await page.evaluate(() => api().offlinePoses());
    const perFrame = (ref: PoseFrame[], other: unknown[]) =>
      ref.map((p, f) => worstPoseDiff([other[f]] as Parameters<typeof worstPoseDiff>[0], [p])).sort((x, y) => x - y);
    const quantile = (d: number[], q: number) => d[Math.floor((d.length - 1) * q)];
    const page8 = perFrame(referenceInt8, poses), noise = perFrame(referenceOnWasm, referenceInt8);
    const fromFloat = perFrame(referenceOnWasm, poses);
    expect(quantile(page8, 0.5)).toBeLessThan(1.5 * quantile(noise, 0.5));
    expect(quantile(fromFloat, 0.9)).toBeLessThan(1.5 * quantile(noise, 0.9));
    expect(fromFloat[fromFloat.length - 1]).toBeLessThan(3 * noise[noise.length - 1]);
    expect(log.errors).toEqual([]);
    await page.close();
  });
});

describe('demo page on WebGPU', () => {
  it('runs the model on WebGPU and agrees with WASM', async () => {
    const { page, log } = await openPage(browser, `${preview.url}?backend=webgpu&feet=free`);
    // Software WebGPU (SwiftShader) is ~80× slower than WASM: on a loaded machine it needs minutes.
    await waitFor(page, () => api()?.ready(), 'the offline synthesis on WebGPU', 400_000);
    expect(await page.evaluate(() => api().backend())).toMatch(/^webgpu/);
    const poses = await page.evaluate(() => api().offlinePoses());
    // Other arithmetic (SwiftShader's WebGPU), compounded over the DDIM steps: a looser tolerance,
    // and per frame — a few frames of the trained model's trajectories amplify the difference
    // (measured: median 0.002, 5 of 86 frames over 0.02), where a wrong kernel would move them all.
    const perFrame = reference.map((p, f) => worstPoseDiff([poses[f]], [p])).sort((a, b) => a - b);
    expect(perFrame[Math.floor(perFrame.length / 2)]).toBeLessThan(5e-3);
    expect(perFrame[Math.floor(perFrame.length * 0.85)]).toBeLessThan(2e-2);
    expect(log.errors).toEqual([]);
    await page.close();
  }, 420_000);
});
