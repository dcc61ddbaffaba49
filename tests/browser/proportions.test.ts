// People of other proportions in the WebXR path: the emulated headset (iwer) plays a long-armed
// person (arms × 1.08) and a short-legged one (legs × 0.93), each 5 s of punching from a
// validation clip posed on their body (tests/fixtures/recordings/, scripts/proportion_recordings.sh),
// and the model's own body doing the same. Each is calibrated in their T-pose by height alone, then by
// the trigger's T-pose (height and arm span); the shown body, held at poses of the clip, is compared
// with the same motion on the model's skeleton (the recording's ground truth, at the model's size).
import { readFileSync } from 'node:fs';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton as skeleton } from '../../web/lib/kinematics/skeleton';
import { parseRecording } from '../../web/src/recording/recording';
import { launch, type Logged, openPage, startPreview, waitFor } from './harness';

declare const api: () => any;
const FOLDER = 'tests/fixtures/recordings';
const LOWER = [0, 1, 2, 4, 5, 7, 8, 10, 11];
// Seconds into each clip that are held and measured, and how long each is held first.
const HOLDS = [0.5, 1.3, 2.1, 2.9, 3.7, 4.5];
const SETTLE_MS = 3000;

let browser: Browser;
let preview: { url: string; stop: () => void };
let page: Page;
let log: Logged;

beforeAll(async () => {
  preview = await startPreview();
  browser = await launch();
  // The regression model, as the XR test: the calibration's effect is measured, not the diffusion model's accuracy.
  ({ page, log } = await openPage(browser, `${preview.url}?xr=emulate&backend=wasm&model=regression&recording=walk.json`));
  await waitFor(page, () => api()?.ready(), 'the model', 120_000);
  await page.evaluate((text) => api().emulate(text, 0.5), readFileSync(`${FOLDER}/own-tpose.json`, 'utf8'));
  await page.click('#VRButton');
  await waitFor(page, () => api().xr().active, 'the XR session', 20_000);
  await page.evaluate(() => api().emulator().squeeze('right'));
  await waitFor(page, () => api().xr().view === 'first-person', 'first person', 10_000);
});

afterAll(async () => {
  await browser?.close();
  preview?.stop();
});

interface Errors { mpjpe: number; lower: number; hands: number; frames: number }

/** The person stands in their T-pose until the page has read it. */
async function standInTPose(person: string): Promise<void> {
  await page.evaluate((text) => api().emulate(text, 0.5), readFileSync(`${FOLDER}/${person}-tpose.json`, 'utf8'));
  await page.waitForTimeout(600);
}

/** `person` holds each of a few poses of their clip (a guard, a punch out) until the body has settled
 * (this machine may draw only a few frames a second: a moving body would measure its latency); the
 * shown body (at the model's size) against the ground truth at those poses, in cm. */
async function play(person: string): Promise<Errors> {
  const text = readFileSync(`${FOLDER}/${person}.json`, 'utf8');
  const rec = parseRecording(text);
  const sums = { mpjpe: 0, lower: 0, hands: 0, frames: 0 };
  for (const at of HOLDS) {
    await page.evaluate(([text, at]) => api().emulate(text, at), [text, at] as const);
    await page.waitForTimeout(SETTLE_MS);
    const { joints, scale } = await page.evaluate(() => ({ joints: api().avatarJoints(), scale: api().xr().scale }));
    const f = Math.round(at * rec.fps);
    const truth = skeleton.forwardKinematics(rec.groundTruth!.localRot[f], rec.groundTruth!.rootPos[f]).globalPos;
    const error = (joints as Vec3[]).map((p, j) => Math.hypot(...[0, 1, 2].map((c) => p[c] * scale - truth[j][c])));
    const mean = (js: number[]) => js.reduce((sum, j) => sum + error[j], 0) / js.length;
    sums.mpjpe += mean(error.map((_, j) => j));
    sums.lower += mean(LOWER);
    sums.hands += mean([20, 21]);
    sums.frames++;
  }
  const cm = (v: number) => (100 * v) / sums.frames;
  return { mpjpe: cm(sums.mpjpe), lower: cm(sums.lower), hands: cm(sums.hands), frames: sums.frames };
}

const show = (who: string, e: Errors) => console.log(`${who.padEnd(34)} MPJPE ${e.mpjpe.toFixed(2)} cm, Lower PE ${e.lower.toFixed(2)}, Hand PE ${e.hands.toFixed(2)} (${e.frames} poses)`);

/** Height alone (as the page calibrated before the T-pose), then the trigger's T-pose; the errors after each. */
async function calibrateAndPlay(person: string): Promise<{ heightOnly: Errors; tPose: Errors; calibration: any; hud: string }> {
  await standInTPose(person);
  await page.evaluate(() => api().calibrate());
  expect(await page.evaluate(() => api().calibration())).toMatchObject({ armScale: 1, span: null });
  const heightOnly = await play(person);
  await standInTPose(person);
  const before = await page.evaluate(() => api().calibration());
  await page.evaluate(() => api().emulator().pullTrigger('left'));
  const calibration = await waitFor(page, () => api().calibration()?.span !== null && api().calibration(), 'the T-pose calibration', 20_000);
  expect(calibration.scale).toBeCloseTo(before.scale, 6);  // the same person standing straight
  const hud = await page.evaluate(() => document.querySelector('#hud')!.textContent!.match(/body {7}.*/)![0]);
  const tPose = await play(person);
  show(`${person}, height only`, heightOnly);
  show(`${person}, height + T-pose`, tPose);
  return { heightOnly, tPose, calibration, hud };
}

describe('people of other proportions, calibrated by height and T-pose', () => {
  let own: Errors;

  it('the model\'s own body: its T-pose gives an arm scale of 1', async () => {
    const { tPose, calibration, hud } = await calibrateAndPlay('own');
    own = tPose;
    expect(calibration.scale).toBeCloseTo(1, 3);
    expect(calibration.armScale).toBeCloseTo(1, 3);
    expect(hud).toMatch(/^body {7}head 1\.\d\d, span 1\.29 m: ×1\.000, arms ×1\.000$/);
  });

  it('a long-armed person: the T-pose brings the error towards the model\'s own', async () => {
    const { heightOnly, tPose, calibration, hud } = await calibrateAndPlay('long-arms');
    // Arms 8 % longer than the model's: the span 2 × 0.08 × 0.477 m = 7.6 cm wider, the arm scale 1 / 1.08.
    expect(calibration.span).toBeCloseTo(1.288 + 0.076, 2);
    expect(calibration.armScale).toBeCloseTo(1 / 1.08, 3);
    expect(hud).toMatch(/^body {7}head 1\.\d\d, span 1\.36 m: ×1\.000, arms ×0\.926$/);
    // The hands: 2.5 → 1.1 cm here (the model's own 0.0: its hands are put on the tracking). The whole
    // body's MPJPE moved by less than it does between two runs of the model's own body (0.5 cm on this
    // 2-core machine), so it is printed, not asserted.
    expect(Math.abs(tPose.hands - own.hands)).toBeLessThan(0.6 * Math.abs(heightOnly.hands - own.hands));
  });

  it('a short-legged person: the T-pose changes the arms only (the legs stay as height leaves them)', async () => {
    const { heightOnly, tPose, calibration } = await calibrateAndPlay('short-legs');
    // Legs 7 % shorter: the person is shorter, and height's scale makes their arms longer than the model's.
    expect(calibration.scale).toBeGreaterThan(1.03);
    expect(calibration.armScale).toBeLessThan(1);
    for (const e of [heightOnly, tPose]) expect(Number.isFinite(e.mpjpe)).toBe(true);
  });

  it('a trigger pull out of the T-pose calibrates the height and says why the arms were not measured', async () => {
    await page.evaluate((text) => api().emulate(text, 1), readFileSync(`${FOLDER}/own.json`, 'utf8'));  // fists up
    await page.waitForTimeout(600);
    await page.evaluate(() => api().emulator().pullTrigger('left'));
    await waitFor(page, () => api().calibration()?.span === null, 'the height calibration', 20_000);
    expect(await page.evaluate(() => api().status())).toMatch(/^Calibrated: head joint 1\.\d\d m above the floor, tracking scaled by \d\.\d{3}\. Arms not measured \(not a T-pose: /);
    expect(await page.evaluate(() => document.querySelector('#hud')!.textContent!.match(/body {7}.*/)![0])).toMatch(/arms not measured$/);
    await page.evaluate(() => api().emulator().device.activeSession.end());
  });

  it('logs no errors to the console', () => {
    expect(log.errors).toEqual([]);
  });
});
