// The foot stage in the built page, checked on the pose drawn (the mannequin's bones, every display
// frame): no ankle under ANKLE_FLOOR and no toe under TOE_FLOOR (1 mm for float32 bones), on the
// shipped walk and squat, offline, streaming and on the live path (the replayed stream goes through
// FullBody, as an app's headset would); with the stage off (the switch, `?feet=free`) the model's own
// feet, which sink into the floor in the squat and slide more in the walk: there the check may fail.
import { readFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web';
import type { Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { ANKLE_FLOOR, FootLock, TOE_FLOOR } from '../../web/lib/kinematics/feet';
import { type Mat3, type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton as skeleton } from '../../web/lib/kinematics/skeleton';
import { MirrorAveraged } from '../../web/lib/model/MirrorAveraged';
import { checkContactSidecar, checkSidecar, ContactModel, DiffusionModel } from '../../web/lib/model/models';
import { initialSampling } from '../../web/lib/model/pageSampling';
import { contactsPerFrame, type PoseFrame, synthesizeOffline } from '../../web/lib/model/synthesis';
import { parseRecording, type Recording } from '../../web/src/recording/recording';
import { openPage, waitFor } from './harness';
import { servedSite } from './servedSite';

ort.env.wasm.numThreads = 1;
declare const api: () => any;

const MM = 1e-3;
// Rendering at a tenth of the pixels, no shadows: a slow machine draws more frames to check (the stage does not depend on it).
const CHEAP = '&quality=low&render-scale=10';
const site = servedSite();
const text = (name: string) => readFileSync(`public/recordings/${name}`, 'utf8');
// The models as the served site has them (dist/, from `npm run build`): Node's reference runs the same files.
const served = (file: string) => readFileSync(`dist/models/${file}`);
const servedJson = (file: string) => JSON.parse(served(file).toString('utf8'));
const walk = parseRecording(text('walk.json'));
const squat = parseRecording(text('squat.json'));
let referenceLocked: PoseFrame[];  // the walk as the page synthesises it on float32 WASM, its feet placed in Node

beforeAll(async () => {
  const sidecar = checkSidecar(servedJson('bodiffusion.json'));
  const model = new DiffusionModel(await ort.InferenceSession.create(served('bodiffusion.onnx'), { executionProviders: ['wasm'] }),
    ort.Tensor, sidecar);
  const d = sidecar.diffusion!;  // what the page runs on WASM
  const onWasm = initialSampling({ steps: d.default_steps, samples: d.default_samples ?? 1, mirror: d.default_mirror ?? false }, 'wasm',
    { steps: null, samples: null, mirror: null });
  model.samples = onWasm.samples;
  const contact = new ContactModel(await ort.InferenceSession.create(served('contact.onnx'), { executionProviders: ['wasm'] }),
    ort.Tensor, checkContactSidecar(servedJson('contact.json')));
  const poses = await synthesizeOffline(onWasm.mirror ? new MirrorAveraged(model) : model, skeleton, walk.tracking, { reach: true });
  const contacts = await contactsPerFrame(contact, walk.tracking);
  const lock = new FootLock(skeleton);
  referenceLocked = poses.map((p, f) => ({ localRot: lock.step(p.localRot, p.rootPos, contacts[f], 1 / walk.fps), rootPos: p.rootPos }));
});

type PagePose = { localRot: number[][]; rootPos: Vec3 };

/** The lowest ankle and toe over a clip's poses, and its foot skating (cm/s) where the recording's true feet are planted (< 0.3 m/s). */
function clipFeet(poses: PagePose[], rec: Recording) {
  const gt = rec.groundTruth!;
  const fk = (localRot: ArrayLike<number>[], root: Vec3) => skeleton.forwardKinematics(localRot.map((m) => Float64Array.from(m)) as Mat3[], root).globalPos;
  const shown = poses.map((p) => fk(p.localRot, p.rootPos));
  const truth = gt.localRot.map((l, f) => fk(l, gt.rootPos[f]));
  let skate = 0;
  let planted = 0;
  for (let f = 1; f < shown.length; f++) {
    for (const j of [7, 8, 10, 11]) {
      if (Math.hypot(...truth[f][j].map((v, i) => v - truth[f - 1][j][i])) * rec.fps >= 0.3) continue;
      skate += Math.hypot(shown[f][j][0] - shown[f - 1][j][0], shown[f][j][2] - shown[f - 1][j][2]) * rec.fps;
      planted++;
    }
  }
  return { minAnkle: Math.min(...shown.flatMap((p) => [p[7][1], p[8][1]])), minToe: Math.min(...shown.flatMap((p) => [p[10][1], p[11][1]])),
    skatingCmS: (100 * skate) / planted };
}

/** The lowest ankle and toe drawn over `ms` of display frames, and on until 12 frames are drawn (a loaded
 * machine's software GL may draw two a second). */
async function drawnFeet(page: Page, ms: number): Promise<{ frames: number; minAnkle: number; minToe: number }> {
  await page.evaluate(() => api().drawnFeet.watch());
  await page.waitForTimeout(ms);
  await waitFor(page, () => api().drawnFeet.read().frames >= 12, '12 drawn frames', 60_000);
  const drawn = await page.evaluate(() => api().drawnFeet.read());
  await page.evaluate(() => api().drawnFeet.stop());
  return drawn;
}

function expectOnTheFloor(feet: { minAnkle: number; minToe: number }): void {
  expect(feet.minAnkle).toBeGreaterThanOrEqual(ANKLE_FLOOR - MM);
  expect(feet.minToe).toBeGreaterThanOrEqual(TOE_FLOOR - MM);
}

function worstPoseDiff(page: PagePose[], ref: PoseFrame[]): number {
  let worst = 0;
  ref.forEach((p, f) => {
    p.rootPos.forEach((v, i) => { worst = Math.max(worst, Math.abs(v - page[f].rootPos[i])); });
    p.localRot.forEach((m, j) => m.forEach((v, i) => { worst = Math.max(worst, Math.abs(v - page[f].localRot[j][i])); }));
  });
  return worst;
}

describe('the foot stage in playback (float32 WASM)', () => {
  let page: Page;
  let log: { errors: string[] };
  let walkLocked: ReturnType<typeof clipFeet>;
  let squatLocked: ReturnType<typeof clipFeet>;

  beforeAll(async () => {
    ({ page, log } = await openPage(site.browser, `${site.url}?backend=wasm&weights=float32&feet=stuck${CHEAP}`));
    await waitFor(page, () => api()?.ready(), 'the offline synthesis');
  });
  afterAll(() => page?.close());

  it('says a bad ?feet and keeps the stage on; places the walk\'s feet as Node does, with the worker\'s contacts', async () => {
    expect(await page.evaluate(() => api().status())).toMatch(/Ignored feet=stuck: it must be one of locked, free\./);
    expect(await page.evaluate(() => api().state.feet)).toBe(true);
    const poses = await page.evaluate(() => api().offlinePoses());
    const diff = worstPoseDiff(poses, referenceLocked);
    console.log('walk, feet locked: worst difference from Node (model, contacts, foot stage)', diff.toExponential(2));
    expect(diff).toBeLessThan(1e-3);
    walkLocked = clipFeet(poses, walk);
    expectOnTheFloor(walkLocked);
  });

  it('draws the walk\'s feet on the floor, and the HUD gives skating and penetration beside the truth\'s', async () => {
    const drawn = await drawnFeet(page, 3500);  // the clip is 2.9 s: one loop at least
    console.log('walk offline, drawn:', drawn);
    expect(drawn.frames).toBeGreaterThan(10);
    expectOnTheFloor(drawn);
    const hud = (await page.locator('#hud pre').textContent())!;
    expect(hud).toMatch(/\nskating\s+\d+\.\d cm\/s \(truth \d+\.\d\)(\n|$)/);
    expect(hud).toMatch(/\nfloor\s+0\.00 cm under \(truth \d+\.\d\d\)(\n|$)/);
  });

  it('with the switch off, shows the model\'s own walk: its feet slide more', async () => {
    await page.evaluate(() => api().setFeet(false));
    const free = clipFeet(await page.evaluate(() => api().offlinePoses()), walk);
    console.log('walk: feet locked', walkLocked, 'free', free);
    expect(free.skatingCmS).toBeGreaterThan(1.5 * walkLocked.skatingCmS);
    await page.evaluate(() => api().setFeet(true));
    expect(worstPoseDiff(await page.evaluate(() => api().offlinePoses()), referenceLocked)).toBeLessThan(1e-3);  // placed again, no new synthesis
  });

  it('keeps the squat\'s feet on the floor, where the model\'s own sink into it', async () => {
    await page.evaluate((t) => api().loadRecordingText(t, 'squat.json'), text('squat.json'));
    await waitFor(page, () => api().ready() && api().recordingFrames() === 48, 'the squat\'s synthesis');
    squatLocked = clipFeet(await page.evaluate(() => api().offlinePoses()), squat);
    expectOnTheFloor(squatLocked);
    const drawn = await drawnFeet(page, 2500);  // 1.6 s
    console.log('squat offline, drawn:', drawn);
    expect(drawn.frames).toBeGreaterThan(10);
    expectOnTheFloor(drawn);
    await page.evaluate(() => api().setFeet(false));
    const free = clipFeet(await page.evaluate(() => api().offlinePoses()), squat);
    const drawnFree = await drawnFeet(page, 2500);
    console.log('squat: feet locked', squatLocked, 'free', free, 'drawn free', drawnFree);
    expect(free.minToe).toBeLessThan(TOE_FLOOR - 0.01);  // the check fails without the stage
    expect(drawnFree.minToe).toBeLessThan(drawn.minToe);
    await page.evaluate(() => api().setFeet(true));
  });

  it('keeps the squat\'s feet on the floor streaming, the stage stepped on each streamed pose', async () => {
    await page.evaluate(() => api().setMode('streaming'));
    await waitFor(page, () => api().frameAt() > 0 && document.querySelector('#hud pre')!.textContent!.includes('skating'), 'a streamed pose', 60_000);
    const drawn = await drawnFeet(page, 5000);
    console.log('squat streaming, drawn:', drawn);
    expect(drawn.frames).toBeGreaterThan(10);
    expectOnTheFloor(drawn);
  });

  it('logs no errors to the console', () => {
    expect(log.errors).toEqual([]);
  });
});

describe('?feet=free', () => {
  it('starts with the stage off: the squat\'s toes under the floor', async () => {
    const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm&weights=float32&feet=free&recording=squat.json${CHEAP}`);
    await waitFor(page, () => api()?.ready(), 'the offline synthesis');
    expect(await page.evaluate(() => api().state.feet)).toBe(false);
    const free = clipFeet(await page.evaluate(() => api().offlinePoses()), squat);
    console.log('squat, ?feet=free:', free);
    expect(free.minToe).toBeLessThan(TOE_FLOOR - 0.01);
    expect(log.errors).toEqual([]);
    await page.close();
  });
});

describe('the contact model', () => {
  it('is not needed: a model description without one gives feet above the floor, no crash', async () => {
    // As the exporter writes a model without one: no contact_model, and no contact files in its list.
    const { contact_model: _, files, ...rest } = servedJson('bodiffusion.json');
    const graphsOnly = (list: { name: string }[]) => list.filter((f) => !f.name.startsWith('contact.'));
    const without = { ...rest, files: { webgpu: graphsOnly(files.webgpu), wasm: graphsOnly(files.wasm) } };
    const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm&recording=squat.json${CHEAP}`, async (p) => {
      await p.route(/models\/bodiffusion\.json$/, (route) => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(without) }));
    });
    await waitFor(page, () => api()?.ready(), 'the offline synthesis');
    const floorOnly = clipFeet(await page.evaluate(() => api().offlinePoses()), squat);
    console.log('squat without a contact model:', floorOnly);
    expectOnTheFloor(floorOnly);
    expect(log.errors).toEqual([]);
    await page.close();
  });

  it('that cannot be loaded is said, naming its file', async () => {
    const { page } = await openPage(site.browser, `${site.url}?backend=wasm${CHEAP}`, async (p) => {
      await p.route(/models\/contact\.onnx$/, (route) => route.fulfill({ status: 404, body: 'not found' }));
    });
    const status = await waitFor(page, () => /could not be loaded/.test(api()?.status() ?? '') && api().status(), 'the error message', 60_000);
    expect(status).toMatch(/^The model could not be loaded: http:\/\/127\.0\.0\.1:\d+\/models\/contact\.onnx: 404/);
    await page.close();
  });
});

describe('the foot stage on the live path (the replayed stream, through FullBody)', () => {
  it('draws the squat\'s and the walk\'s feet on the floor, and the HUD says which are locked', async () => {
    const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm&source=stream&recording=squat.json${CHEAP}`);
    await waitFor(page, () => api()?.live()?.pose, 'the first live pose', 120_000);
    const squatDrawn = await drawnFeet(page, 5000);
    console.log('squat live, drawn:', squatDrawn);
    expect(squatDrawn.frames).toBeGreaterThan(10);
    expectOnTheFloor(squatDrawn);
    expect(await page.locator('#hud pre').textContent()).toMatch(/\nfeet\s+(locked: (left|right|left, right)|none planted)(\n|$)/);
    const planted = await page.evaluate(() => api().plantedFeet());
    expect(Object.keys(planted).sort()).toEqual(['left', 'right']);
    await page.evaluate((t) => api().loadRecordingText(t, 'walk.json'), text('walk.json'));
    await page.waitForTimeout(1500);  // the model's window fills with the walk
    const walkDrawn = await drawnFeet(page, 5000);
    console.log('walk live, drawn:', walkDrawn);
    expect(walkDrawn.frames).toBeGreaterThan(10);
    expectOnTheFloor(walkDrawn);
    // The panel's switch: the model's own legs.
    await page.evaluate(() => api().setFeet(false));
    await page.waitForTimeout(300);
    expect(await page.locator('#hud pre').textContent()).toMatch(/\nfeet\s+free \(the model's legs\)(\n|$)/);
    expect(await page.evaluate(() => api().plantedFeet())).toEqual({ left: false, right: false });
    expect(log.errors).toEqual([]);
    await page.close();
  });
});
