// The library as an outside app installs it: `npm pack`, then a fresh app in a temporary folder that
// `npm install`s the tarball and three from the registry, its page the app of "Use it in your app"
// (read from docs/library.md) and beside it the example (examples/minimal.*), built by vite with
// no import map and no file copied by hand, served with the isolation headers and driven in Chromium
// with an emulated Quest 3: a body, finite, its wrists on the controllers and its feet on the floor.
import { execFileSync } from 'node:child_process';
import { copyFileSync, mkdirSync, mkdtempSync, readdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { ANKLE_FLOOR, TOE_FLOOR } from '../../web/lib/kinematics/feet';
import { launch, type Logged, openPage, startSite, waitFor } from './harness';
import { expectOnTheFloor, footHeights, installQuest, seen, stand, wristOffsets } from './quest';

const THREE_VERSION = JSON.parse(readFileSync('node_modules/three/package.json', 'utf8')).version;
const VITE = join(process.cwd(), 'node_modules/vite/bin/vite.js');

/** The library's page's app: the first js block of docs/library.md ("Use it in your app"). */
function documentedApp(): string {
  const app = readFileSync('docs/library.md', 'utf8').match(/```js\n([\s\S]*?)```/)?.[1];
  if (!app) throw new Error('docs/library.md has no js block');
  return app;
}

// Without vitest's NODE_ENV=test, which would make vite's builds (the library's in `prepack`, the app's) development builds.
const { NODE_ENV: _test, ...env } = process.env;
const run = (cmd: string, args: string[], cwd: string) => execFileSync(cmd, args, { cwd, env, encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] });

let folder: string;
let tarball: string;
let site: { url: string; stop: () => void };
let browser: Browser;

beforeAll(async () => {
  folder = mkdtempSync(join(tmpdir(), 'bodiffusion-app-'));
  const packed = run('npm', ['pack', '--pack-destination', folder], process.cwd()).trim().split('\n').at(-1)!;
  tarball = join(folder, packed);
  const app = join(folder, 'app');
  mkdirSync(app);
  writeFileSync(join(app, 'package.json'), JSON.stringify({ name: 'an-app', private: true, type: 'module' }));
  writeFileSync(join(app, 'index.html'), '<!doctype html>\n<meta charset="utf-8">\n<title>an app</title>\n<link rel="icon" href="data:,">\n<body style="margin: 0">\n<script type="module" src="/main.js"></script>\n');
  writeFileSync(join(app, 'main.js'), documentedApp());
  for (const f of ['minimal.html', 'minimal.js']) copyFileSync(join('examples', f), join(app, f));
  writeFileSync(join(app, 'vite.config.js'), "export default { build: { rollupOptions: { input: ['index.html', 'minimal.html'] } } };\n");
  run('npm', ['install', '--no-audit', '--no-fund', tarball, `three@${THREE_VERSION}`], app);
  run('node', [VITE, 'build', '--logLevel', 'warn'], app);
  site = await startSite(join(app, 'dist'));
  browser = await launch();
});

afterAll(async () => {
  await browser?.close();
  site?.stop();
  if (folder) rmSync(folder, { recursive: true, force: true });
});

describe('the packed library in an app built by vite', () => {
  it('packs the built library and nothing else', () => {
    const files = run('tar', ['tzf', tarball], folder).trim().split('\n');
    const mb = statSync(tarball).size / 1e6;
    console.log(`${tarball.split('/').at(-1)}: ${mb.toFixed(1)} MB, ${files.length} files`);
    expect(files.filter((f) => !/^package\/(dist-lib\/|package\.json$|README\.md$|LICENSE$)/.test(f))).toEqual([]);
    for (const f of ['index.js', 'runtime.js', 'types/index.d.ts', 'ort/ort-wasm-simd-threaded.asyncify.mjs', 'ort/ort-wasm-simd-threaded.asyncify.wasm'])
      expect(files).toContain(`package/dist-lib/${f}`);
    expect(mb).toBeLessThan(10);
    const manifest = JSON.parse(run('tar', ['xzOf', tarball, 'package/package.json'], folder));
    expect(manifest.peerDependencies).toHaveProperty('three');
    expect(manifest.dependencies ?? {}).toEqual({});  // everything else is bundled
  });

  it('builds the worker and onnxruntime\'s runtime into the app', () => {
    const assets = readdirSync(join(folder, 'app/dist/assets'));
    for (const file of [/^inference\.worker-.*\.js$/, /^ort-wasm-simd-threaded\.asyncify-.*\.mjs$/, /^ort-wasm-simd-threaded\.asyncify-.*\.wasm$/])
      expect(assets.some((a) => file.test(a)), String(file)).toBe(true);
    expect(readFileSync(join(folder, 'app/dist/index.html'), 'utf8')).not.toContain('importmap');
  });

  /** The app's page with the headset; `progress`: what its console says of the model's bytes and backend. */
  async function open(path: string): Promise<{ page: Page; log: Logged; progress: string[] }> {
    const progress: string[] = [];
    const { page, log } = await openPage(browser, site.url + path, async (p) => {
      p.on('console', (m) => { if (m.text().startsWith('the model')) progress.push(m.text()); });
      await installQuest(p);
    });
    await waitFor(page, () => (window as any).body && document.querySelector('#VRButton'), 'the model and the VR button', 120_000).catch((err: Error) => {
      throw new Error(`${err.message}; the model's progress: ${progress.at(-1)}; errors: ${log.errors.join(' | ')}`);
    });
    await stand(page, 1);
    await page.click('#VRButton');
    await waitFor(page, () => (window as any).xrDevice.activeSession && (window as any).body.pose, 'the first pose in VR', 30_000);
    await page.waitForTimeout(2500);  // the model's window fills with the standing person
    return { page, log, progress };
  }

  /** A body, finite, its wrists on the controllers and its feet on the floor, never under it. */
  async function expectBody(page: Page, what: string): Promise<void> {
    const s = await seen(page);
    const { reach, latency } = await page.evaluate(() => (window as any).body.pose);
    console.log(`${what}: wrists off by (m)`, wristOffsets(s), 'feet at (m)', footHeights(s), 'reach (m)', reach, 'latency (ms)', latency);
    // What the app is told: the head and wrists on their tracking, a pose some milliseconds old.
    for (const d of Object.values(reach) as number[]) expect(d).toBeLessThan(0.01);
    expect(latency).toBeGreaterThan(0);
    expect(latency).toBeLessThan(5000);
    for (const joint of s.joints) for (const v of joint) expect(Number.isFinite(v)).toBe(true);
    for (const d of wristOffsets(s)) expect(d).toBeLessThan(0.01);
    expectOnTheFloor(footHeights(s));
    const [leftAnkle, rightAnkle, leftToe, rightToe] = footHeights(s);
    expect(Math.min(leftAnkle, rightAnkle)).toBeGreaterThanOrEqual(ANKLE_FLOOR - 1e-3);
    expect(Math.min(leftToe, rightToe)).toBeGreaterThanOrEqual(TOE_FLOOR - 1e-3);
  }

  it('runs the documented app: a body on the controllers and the floor, the model\'s bytes counted to the end', async () => {
    const { page, log, progress } = await open('');
    await expectBody(page, 'the documented app');
    // Every file the description lists for the backend, counted against their sizes.
    const sidecar = JSON.parse(readFileSync('public/models/bodiffusion.json', 'utf8'));
    const totals = Object.values(sidecar.files as Record<string, { bytes: number }[]>).map((files) => files.reduce((n, f) => n + f.bytes, 0));
    const bytes = progress.filter((line) => line.startsWith('the model: '));
    const [, loaded, total] = bytes.at(-1)!.match(/^the model: (\d+) of (\d+) bytes$/)!.map(Number);
    expect(progress.at(-1)).toMatch(/^the model runs on wasm: WebGPU .*: using WASM \(\d+ threads\)/);  // headless Chromium's WebGPU is software
    console.log('progress:', bytes.length, 'reports, the last', bytes.at(-1), '; then', progress.at(-1));
    expect(totals).toContain(total);
    expect(loaded).toBe(total);
    expect(log.errors).toEqual([]);
    await page.close();
  });

  it('runs the example (examples/minimal.*) built from the same tarball', async () => {
    const { page, log } = await open('minimal.html');
    await expectBody(page, 'the example');
    expect(log.errors).toEqual([]);
    await page.close();
  });
});
