/**
 * `npm run soak [-- --minutes 10 --json out.json --webgpu]`: a long session in the built page (headless
 * Chromium), driven through its panel as a person would: a recording replayed as a live stream,
 * and every minute another model, number of DDIM steps and backend, a BVH export and a recorded
 * session. Writes {minutes, heap_growth_mb, errors, poses, non_finite_poses}: the heap is the
 * page's own measurement (performance.measureUserAgentSpecificMemory, which counts its workers
 * too) after the first minute against after the last. Exits 1 on a console error or a
 * non-finite pose.
 */
import { spawnSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import type { Page } from 'playwright-core';
import { launch, openPage, startPreview, waitFor } from '../tests/browser/harness';

const args = process.argv.slice(2);
const option = (name: string, fallback: string) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const minutes = Number(option('--minutes', '10'));
const jsonOut = option('--json', '');
if (!(Number.isInteger(minutes) && minutes >= 2)) throw new Error('--minutes: a whole number, at least 2 (the first minute is the baseline)');
declare const api: () => any;

// What each minute switches to, in turn. Each backend switch restarts the worker ('automatic' is
// WASM where WebGPU would run in software). With --webgpu, WebGPU comes round every fourth minute:
// only where it runs on a GPU (in software, headless Chromium's, one offline synthesis takes minutes).
const MODELS = ['regression baseline', 'BoDiffusion'];
const STEPS = ['10', '3', '5'];
const BACKENDS = args.includes('--webgpu') ? ['automatic', 'WASM', 'automatic', 'WebGPU'] : ['automatic', 'WASM'];

const controller = (page: Page, name: string) =>
  page.locator('.lil-controller', { has: page.locator('.lil-name', { hasText: new RegExp(`^${name}$`) }) });

async function heapMb(page: Page): Promise<number> {
  const bytes = await page.evaluate(async () => {
    const measure = (performance as any).measureUserAgentSpecificMemory;
    if (measure) return (await measure.call(performance)).bytes as number;
    return (performance as any).memory.usedJSHeapSize as number;
  });
  return bytes / 2 ** 20;
}

const build = spawnSync('npx', ['vite', 'build', '--logLevel', 'error'], { stdio: 'inherit' });
if (build.status !== 0) process.exit(1);
const preview = await startPreview();
const browser = await launch();
let failed = false;
try {
  const { page, log } = await openPage(browser, `${preview.url}?source=stream&recording=walk.json&backend=wasm`);
  await waitFor(page, () => api()?.live()?.pose, 'the first live pose', 120_000);
  const heaps: number[] = [];
  for (let minute = 0; minute < minutes; minute++) {
    const end = Date.now() + 60_000;
    if (minute > 0) {
      await controller(page, 'model').locator('select').selectOption({ label: MODELS[minute % MODELS.length] });
      const steps = controller(page, 'DDIM steps').locator('input').first();
      await steps.fill(STEPS[minute % STEPS.length]);
      await steps.press('Enter');
      await controller(page, 'backend').locator('select').selectOption({ label: BACKENDS[minute % BACKENDS.length] });
      await waitFor(page, () => api().ready(), 'the model on the new backend', 300_000);
    }
    await controller(page, 'record live session \\(again: save\\)').locator('button').click();
    await page.waitForTimeout(5000);
    const saved = page.waitForEvent('download');
    await controller(page, 'record live session \\(again: save\\)').locator('button').click();
    await (await saved).path();
    const bvh = page.waitForEvent('download');
    await controller(page, 'export BVH').locator('button').click();
    await (await bvh).path();
    await page.waitForTimeout(Math.max(0, end - Date.now()));
    heaps.push(await heapMb(page));
    const drawn = await page.evaluate(() => api().drawnPoses());
    console.log(`minute ${minute + 1}: heap ${heaps[minute].toFixed(1)} MB, ${drawn.finite} poses drawn, ${drawn.held} held; ${await page.evaluate(() => api().backend())}`);
  }
  const drawn = await page.evaluate(() => api().drawnPoses());
  const result = {
    minutes,
    heap_growth_mb: Math.round((heaps[heaps.length - 1] - heaps[0]) * 10) / 10,
    errors: log.errors.length,
    poses: drawn.finite,
    non_finite_poses: drawn.held,
  };
  console.log(JSON.stringify(result, null, 2));
  if (log.errors.length) console.error(`console errors:\n${log.errors.join('\n')}`);
  if (jsonOut) writeFileSync(jsonOut, `${JSON.stringify(result, null, 2)}\n`);
  failed = result.errors > 0 || result.non_finite_poses > 0;
} finally {
  await browser.close();
  preview.stop();
}
process.exit(failed ? 1 : 0);
