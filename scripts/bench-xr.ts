/**
 * `npm run bench:xr [-- --seconds 60 --json out.json --backend wasm --quality high --render-scales 100,10,off]`: the live WebXR path end to
 * end, in the built site in headless Chromium with an emulated Quest 3 (iwer, `?xr=emulate`)
 * walking the walk recording: tracking-to-pose latency (the newest reading a pose's window ends at
 * → the display frame that first draws it), median and 95th percentile, the same
 * up to the pose's arrival from the worker (before it waits for a display frame), the distance
 * from each drawn wrist to the controller's wrist read in the same display frame (median, p95), and
 * the median render rate, with the shipped diffusion model at the default DDIM steps; one session
 * per render scale (canvas and XR framebuffer, percent): full size, then small (and without
 * shadows: `?quality=low`), then with nothing drawn (`off`: `?draw=off`, the same loop without the
 * renderer's call, so that the difference is what this machine's software GL costs), by default.
 */
import { spawnSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import { cpus } from 'node:os';
import { launch, openPage, startPreview, waitFor } from '../tests/browser/harness';

const args = process.argv.slice(2);
const option = (name: string, fallback: string) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const seconds = Number(option('--seconds', '60'));
const backend = option('--backend', 'wasm');
const jsonOut = option('--json', '');
const quality = option('--quality', 'high');
// Full size, a small render, none: this machine rasterises in software on the cores the model uses.
const renderScales = option('--render-scales', '100,10,off').split(',').map((x) => (x === 'off' ? 0 : Number(x)));
if (!renderScales.every((x) => x === 0 || (Number.isInteger(x) && x >= 5 && x <= 100))) {
  throw new Error('--render-scales: percentages from 5 to 100, or off (nothing drawn), e.g. 100,10,off');
}
declare const api: () => any;

const build = spawnSync('npx', ['vite', 'build', '--logLevel', 'error'], { stdio: 'inherit' });
if (build.status !== 0) process.exit(1);
const preview = await startPreview();
const browser = await launch();

/** One 60 s session with the canvas and XR framebuffer at `renderScale` percent (0: nothing drawn). */
async function session(renderScale: number) {
  // A small render draws no shadows either: the 2048² shadow map does not shrink with the canvas.
  const rendering = renderScale < 100 ? 'low' : quality;
  const drawing = renderScale ? `quality=${rendering}&render-scale=${renderScale}` : 'draw=off';
  const { page, log } = await openPage(browser, `${preview.url}?xr=emulate&backend=${backend}&${drawing}&recording=walk.json`);
  await waitFor(page, () => api()?.ready(), 'the model', 120_000);
  await page.evaluate(() => api().followRecording());
  await page.click('#VRButton');
  await waitFor(page, () => api().xr().active, 'the XR session', 20_000);
  await page.evaluate(() => api().emulator().pullTrigger('left'));
  await waitFor(page, () => api().xr().scale !== 1, 'the calibration', 20_000);
  await page.waitForTimeout(3000);  // warm-up: the causal window fills
  await page.evaluate(() => api().resetStats());
  await page.waitForTimeout(seconds * 1000);
  const measured = await page.evaluate(() => ({ latency: api().latency(), fps: api().renderFps(), backend: api().backend(), steps: api().state.steps, model: api().state.model }));
  await page.close();
  if (log.errors.length) throw new Error(`the page logged errors: ${log.errors.join('; ')}`);
  const round = (x: number, digits = 1) => Math.round(x * 10 ** digits) / 10 ** digits;
  return {
    render_scale_pct: renderScale || 'off',
    latency_ms_median: round(measured.latency.median),
    latency_ms_p95: round(measured.latency.p95),
    ready_ms_median: round(measured.latency.readyMedian),
    ready_ms_p95: round(measured.latency.readyP95),
    hand_offset_cm_median: round(measured.latency.handOffsetCmMedian, 2),
    hand_offset_cm_p95: round(measured.latency.handOffsetCmP95, 2),
    render_fps_median: round(measured.fps),
    backend: measured.backend,
    quality: renderScale ? rendering : 'nothing drawn',
    poses: measured.latency.count,
    seconds,
    model: measured.model,
    steps: measured.steps,
    machine: `${cpus().length} × ${cpus()[0]?.model ?? 'unknown CPU'}, headless Chromium (software WebGL)`,
  };
}

try {
  const runs = [];
  for (const scale of renderScales) {
    runs.push(await session(scale));
    console.log(JSON.stringify(runs[runs.length - 1], null, 2));
  }
  if (jsonOut) writeFileSync(jsonOut, `${JSON.stringify(runs, null, 2)}\n`);
} finally {
  await browser.close();
  preview.stop();
}
