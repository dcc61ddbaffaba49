// The WebXR path in headless Chromium with an emulated Quest 3 (iwer, through ?xr=emulate): enter
// an immersive session, calibrate, move headset and controllers along a recorded trajectory, and
// check that the avatar follows, that a dropped controller is held and eased, that the recorded
// session round-trips, and that a platform body (a scripted XRBody: iwer has none) is compared with ours.
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import type { Vec3 } from '../../web/lib/kinematics/rotations';
import { quatToMatrix } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton as skeleton } from '../../web/lib/kinematics/skeleton';
import { standingHeadHeight } from '../../web/lib/xr/calibration';
import { toJoint, VIEWER_TO_HEAD } from '../../web/lib/xr/xrPoses';
import { parseRecording } from '../../web/src/recording/recording';
import { PLATFORM_JOINTS } from '../../web/src/xr/platformBody';
import { launch, type Logged, openPage, startPreview, waitFor } from './harness';
import { installScriptedBody, uninstallScriptedBody } from './scriptedBody';

declare const api: () => any;
const USER_SCALE = 1.1;  // the emulated person is 10% taller than the model's body

let browser: Browser;
let preview: { url: string; stop: () => void };
let page: Page;
let log: Logged;

beforeAll(async () => {
  preview = await startPreview();
  browser = await launch();
  // The regression model: the XR path is under test here, not the diffusion model's accuracy.
  ({ page, log } = await openPage(browser, `${preview.url}?xr=emulate&backend=wasm&model=regression&recording=walk.json`));
  await waitFor(page, () => api()?.ready(), 'the model', 120_000);
});

afterAll(async () => {
  await browser?.close();
  preview?.stop();
});

/** Where the emulated person's head is (the headset carried to the head joint), and where the
 * emulator put the wrists, in the room. */
async function person(): Promise<{ head: Vec3; left: Vec3; right: Vec3 }> {
  const raw = await page.evaluate(() => {
    const e = api().emulator();
    const d = e.device;
    return { p: [d.position.x, d.position.y, d.position.z], q: [d.quaternion.x, d.quaternion.y, d.quaternion.z, d.quaternion.w],
      left: e.wristTargets.left.pos, right: e.wristTargets.right.pos };
  });
  return { head: toJoint({ rot: quatToMatrix(raw.q), pos: raw.p as Vec3 }, VIEWER_TO_HEAD).pos, left: raw.left, right: raw.right };
}

const distance = (a: number[], b: number[]) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

describe('WebXR with an emulated headset', () => {
  it('enters an immersive session from the VR button', async () => {
    // The walk starts standing upright: the person stands there first.
    await page.evaluate(() => { api().emulator().userScale = 1.1; api().holdRecording(0); });
    await page.click('#VRButton');
    await waitFor(page, () => api().xr().active, 'the XR session', 20_000);
    expect(await page.evaluate(() => api().xr().source)).toBe('xr');
  });

  it('says where the browser offers no body tracking of its own', async () => {
    const hud = await waitFor(page, () => document.querySelector('#hud')!.textContent!.match(/platform .*/)?.[0], 'the platform line', 20_000);
    expect(hud).toBe('platform   body tracking not offered by this browser');
    expect(await page.evaluate(() => api().platformBody())).toMatchObject({ offered: false, distanceCm: null, theirs: null, ghost: null });
  });

  it('calibrates the user\'s height from a trigger pull', async () => {
    const standing = (await person()).head[1];
    await page.evaluate(() => api().emulator().pullTrigger('left'));
    const scale = await waitFor(page, () => api().xr().scale !== 1 && api().xr().scale, 'the calibration', 20_000);
    expect(scale).toBeCloseTo(standingHeadHeight(skeleton) / standing, 6);
    // The walk starts upright, so the measured height is the emulated person's: 1.1 × the model's.
    expect(Math.abs(scale * USER_SCALE - 1)).toBeLessThan(0.04);
    expect(await page.evaluate(() => api().status())).toMatch(/Calibrated: head joint 1\.\d\d m/);
  });

  it('switches to first person from the grip, and the body stands where the user stands', async () => {
    await page.evaluate(() => api().emulator().squeeze('right'));
    await waitFor(page, () => api().xr().view === 'first-person', 'first person', 10_000);
    await page.evaluate(() => api().followRecording());
    await page.waitForTimeout(4000);  // walking…
    // … then standing (a still mid-stride pose is nothing a person does, nor the model knows).
    await page.evaluate(() => api().holdRecording(0));
    await page.waitForTimeout(2500);  // the causal window fills with the still pose
    const device = await person();
    const seen = await page.evaluate(() => ({ joints: api().avatarJoints(), tracking: api().live().tracking.pos, scale: api().xr().scale }));
    // What the page read from the grips, unscaled, is where the person's wrists are.
    expect(distance(seen.tracking[1].map((v: number) => v / seen.scale), device.left)).toBeLessThan(0.005);
    expect(distance(seen.tracking[2].map((v: number) => v / seen.scale), device.right)).toBeLessThan(0.005);
    const joints: Vec3[] = seen.joints;
    for (const j of joints) for (const v of j) expect(Number.isFinite(v)).toBe(true);
    const [pelvis, head, left, right] = [joints[0], joints[15], joints[20], joints[21]];
    expect(distance(head, device.head)).toBeLessThan(0.1);
    expect(Math.hypot(pelvis[0] - device.head[0], pelvis[2] - device.head[2])).toBeLessThan(0.25);
    // The pelvis hangs under the head by the person's (1.1 × the model's) torso, a little less when leaning.
    const rest = skeleton.restPositions();
    const torso = (rest[15][1] - rest[0][1]) * USER_SCALE;
    expect(device.head[1] - pelvis[1]).toBeGreaterThan(0.85 * torso);
    expect(device.head[1] - pelvis[1]).toBeLessThan(1.03 * torso);
    // Within the regression model's hand error at this pose (mean Hand PE 5.5 cm; wrong offsets,
    // scale or view would put the hands tens of centimetres away).
    expect(distance(left, device.left)).toBeLessThan(0.15);
    expect(distance(right, device.right)).toBeLessThan(0.15);
  });

  it('holds and eases a controller that drops out, says so, and recovers', async () => {
    await page.evaluate(() => api().emulator().setConnected('left', false));
    await page.waitForTimeout(1500);
    const lost = await page.evaluate(() => ({ state: api().live().state, hud: document.querySelector('#hud')!.textContent, joints: api().avatarJoints() }));
    expect(lost.state[1]).toBe('neutral');
    expect(lost.hud).toContain('LOST: left hand neutral');
    for (const j of lost.joints) for (const v of j) expect(Number.isFinite(v)).toBe(true);
    await page.evaluate(() => api().emulator().setConnected('left', true));
    await page.waitForTimeout(1000);
    expect((await page.evaluate(() => api().live().state))[1]).toBe('tracked');
  });

  it('follows tracked hands (the WebXR wrist joints) when hands replace the controllers', async () => {
    await page.evaluate(() => { api().emulator().useHands(true); api().followRecording(); });
    await page.waitForTimeout(2500);
    await page.evaluate(() => api().holdRecording(0));
    await page.waitForTimeout(2500);
    // The wrist joints as WebXR reports them, read in an XR frame of the page's session.
    const seen = await page.evaluate(() => new Promise<any>((resolve) => {
      const session = api().emulator().device.activeSession;
      session.requestReferenceSpace('local-floor').then((space: any) => session.requestAnimationFrame((_t: number, frame: any) => {
        const wrists = [...session.inputSources].map((s: any) => (s.hand ? frame.getJointPose(s.hand.get('wrist'), space) : null));
        const at = (p: any) => (p ? [p.transform.position.x, p.transform.position.y, p.transform.position.z] : null);
        resolve({ state: api().live().state, joints: api().avatarJoints(), hands: [...session.inputSources].map((s: any) => s.handedness),
          wrists: wrists.map(at) });
      }));
    }));
    expect(seen.wrists.every(Boolean)).toBe(true);
    expect(seen.state).toEqual(['tracked', 'tracked', 'tracked']);
    seen.hands.forEach((side: string, i: number) => {
      expect(distance(seen.joints[side === 'left' ? 20 : 21], seen.wrists[i])).toBeLessThan(0.03);
    });
    await page.evaluate(() => api().emulator().useHands(false));
  });

  it('measures tracking-to-pose latency and shows it in the HUD', async () => {
    const latency = await page.evaluate(() => api().latency());
    expect(latency.count).toBeGreaterThan(5);
    expect(latency.median).toBeGreaterThan(0);
    expect(latency.p95).toBeGreaterThanOrEqual(latency.median);
    expect(await page.evaluate(() => document.querySelector('#hud')!.textContent)).toMatch(/latency\s+\d+ ms median, \d+ ms p95/);
    // Inside the session the same lines are on a panel in the scene (the page is not seen there).
    expect((await page.evaluate(() => api().xr().panel)).join('\n')).toMatch(/latency\s+\d+ ms median/);
  });

  it('records the session, and the recording replays in the demo', async () => {
    await page.evaluate(() => { api().recorder.start(); api().followRecording(); });
    await page.waitForTimeout(2500);
    const json: string = await page.evaluate(() => api().recorder.stop());
    const rec = parseRecording(json);
    expect(rec.frames).toBeGreaterThan(30);
    expect(rec.synthesis?.localRot.length).toBe(rec.frames);
    await page.evaluate(() => api().emulator().device.activeSession.end());
    await waitFor(page, () => !api().xr().active, 'the session to end', 10_000);
    await page.evaluate((text) => { api().setSource('recording'); return api().loadRecordingText(text, 'session.json'); }, json);
    await waitFor(page, () => api().ready() && api().recordingFrames(), 'the replay', 60_000);
    expect(await page.evaluate(() => api().recordingFrames())).toBe(rec.frames);
    expect(await page.evaluate(() => api().offlinePoses().length)).toBe(rec.frames);
  });

  it('starts and stops recording with the A button inside VR, and downloads the session', async () => {
    await page.click('#VRButton');
    await waitFor(page, () => api().xr().active, 'the VR session', 20_000);
    await page.evaluate(() => { api().followRecording(); api().emulator().pressRecordButton('right'); });
    await waitFor(page, () => api().recorder.recording(), 'the recording to start', 10_000);
    await waitFor(page, () => api().recorder.frames() > 30, 'a second of recording', 20_000);
    expect((await page.evaluate(() => api().xr().panel)).join('\n')).toMatch(/REC \d+\.\d s/);
    const download = page.waitForEvent('download');
    await page.waitForTimeout(300);  // the first press released
    await page.evaluate(() => api().emulator().pressRecordButton('right'));
    expect((await download).suggestedFilename()).toBe('bodiffusion-session.json');
    expect(await page.evaluate(() => api().recorder.recording())).toBe(false);
    expect(await page.evaluate(() => api().status())).toMatch(/Saved \d+ frames/);
    await page.evaluate(() => api().emulator().device.activeSession.end());
    await waitFor(page, () => !api().xr().active, 'the session to end', 10_000);
  });

  it('compares the platform\'s own body with ours where the browser tracks one (a scripted XRBody)', async () => {
    const offset: [number, number, number] = [0.06, 0, -0.08];  // 10 cm from ours at every joint
    await page.evaluate(installScriptedBody, { joints: PLATFORM_JOINTS, offset });
    await page.evaluate(() => api().holdRecording(0));
    await page.click('#VRButton');
    await waitFor(page, () => api().xr().active, 'the VR session', 20_000);
    expect(await page.evaluate(() => api().emulator().device.activeSession.enabledFeatures)).toContain('body-tracking');
    await waitFor(page, () => api().platformBody()?.ghost, 'the platform body', 60_000);
    await page.waitForTimeout(2000);  // our body settles on the still pose (the scripted one follows it a frame late)
    const seen = await page.evaluate(() => ({ ...api().platformBody(), scale: api().xr().scale, ours: api().avatarJoints(),
      hud: document.querySelector('#hud')!.textContent }));
    expect(seen.offered).toBe(true);
    expect(Math.abs(seen.distanceCm - 10)).toBeLessThan(1);
    expect(seen.hud).toMatch(/platform {3}body \d+\.\d cm from ours \(mean of 22 joints\)/);
    // The ghost is drawn beside ours: its pelvis 1 m (in the model's units) and the 10 cm off ours.
    for (const j of seen.ghost) for (const v of j) expect(Number.isFinite(v)).toBe(true);
    const expected = Math.hypot(1 / seen.scale + offset[0], offset[1], offset[2]);
    expect(Math.abs(distance(seen.ghost[0], seen.ours[0]) - expected)).toBeLessThan(0.02);
    // A body that goes away for a while: the page says so and hides the ghost, then shows it again.
    await page.evaluate(() => { (window as any).__scriptedBody.present = false; });
    await page.waitForTimeout(300);
    expect(await page.evaluate(() => api().platformBody())).toMatchObject({ offered: true, theirs: null, distanceCm: null, ghost: null });
    expect(await page.evaluate(() => document.querySelector('#hud')!.textContent)).toContain('platform   body not tracked this frame');
    await page.evaluate(() => { (window as any).__scriptedBody.present = true; });
    await waitFor(page, () => api().platformBody()?.ghost, 'the platform body again', 10_000);
    await page.evaluate(() => api().emulator().device.activeSession.end());
    await waitFor(page, () => !api().xr().active, 'the session to end', 10_000);
    await page.evaluate(uninstallScriptedBody);
  });

  it('enters AR with passthrough where the device offers immersive-ar, and leaves it', async () => {
    await page.evaluate(() => api().setSource('puppet'));
    await page.click('#ARButton');
    await waitFor(page, () => api().xr().active, 'the AR session', 20_000);
    expect(await page.evaluate(() => api().xr())).toMatchObject({ source: 'xr', passthrough: true });
    await page.evaluate(() => api().emulator().device.activeSession.end());
    await waitFor(page, () => !api().xr().active, 'the AR session to end', 10_000);
    expect(await page.evaluate(() => api().xr())).toMatchObject({ source: 'puppet', passthrough: false });
  });

  it('logs no errors to the console', () => {
    expect(log.errors).toEqual([]);
  });
});
