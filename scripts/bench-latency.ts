/**
 * `npm run bench:latency [-- --cycles 4 --hz 90 --json out.json --no-build]`: how long the live path
 * takes, measured without a display in the way. The built library (`npm run build:lib`), served as
 * `npm run example` serves it (cross-origin isolated: WASM on min(4, cores) threads), runs in headless
 * Chromium on a page that draws nothing (scripts/latency/): FullBody with the shipped model as the
 * page loads it (on WASM the int8 graph its sidecar names, the contact model, feet locked), fed
 * scripted readings of a person standing on a timer at `--hz`, update() right after each reading.
 * Each cycle of the script: a 40 cm crouch (head and hands drop at once), standing up again, a
 * 40 cm side step and back, the right hand raised to the front and lowered, and a 25 cm jump.
 * Reported: reading → pose ready (the newest reading the pose's window ends at → the pose's arrival
 * from the worker) and → first drawn, median and p95; each move's step response, the
 * time from its first reading until the drawn pelvis (the hand, for the hand) is 50 % and 90 % of
 * the way from the steady state before to the steady state after (the jump: of the head's rise),
 * median over the cycles; and each stage's share.
 */
import { spawnSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import { cpus } from 'node:os';
import { join } from 'node:path';
import { launch, openPage, startExample } from '../tests/browser/harness';
import { eulerToMatrix, matrixToQuat, type Quat, type Vec3 } from '../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../web/lib/kinematics/skeleton';
import type { PoseTiming } from '../web/lib/live/LiveSession';
import { wasmThreads } from '../web/lib/model/pageSampling';
import { standingHeadHeight } from '../web/lib/xr/calibration';

const args = process.argv.slice(2);
const option = (name: string, fallback: string) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
const cycles = Number(option('--cycles', '4'));
const hz = Number(option('--hz', '90'));
const jsonOut = option('--json', '');
if (!(Number.isInteger(cycles) && cycles >= 1)) throw new Error('--cycles: a whole number, 1 or more');
if (!(hz >= 72 && hz <= 120)) throw new Error('--hz: an XR reading rate, 72 to 120');

// ---- The script: a person standing still (the model's own head height, arms hanging), then the moves.

interface Joint { position: Vec3; rotation: Quat }
interface Move { name: string; at: number; seconds: number; shape: 'step' | 'hop'; delta: Vec3[]; rotation?: (Quat | null)[];
  /** What is measured: the drawn pelvis or right wrist, along the move's own displacement. */
  measured: 'pelvis' | 'rightWrist' }

const quat = (deg: number[]) => matrixToQuat(eulerToMatrix(deg, 'XYZ'));
const head = standingHeadHeight(defaultSkeleton);
// The resampler's hanging arm (TrackingResampler's neutral wrists): beside the hips, the hands down.
const base: Joint[] = [
  { position: [0, head, 0], rotation: [0, 0, 0, 1] },
  { position: [0.2, head - 0.72, 0.02], rotation: quat([0, 0, -80]) },
  { position: [-0.2, head - 0.72, 0.02], rotation: quat([0, 0, 80]) },
];
const WARM_UP = 4;  // s: the causal window (41 frames) fills, the worker warms up
const HOLD = 2.5;   // s from one move to the next: the body settles, and its steady state is read
const all = (d: Vec3): Vec3[] => [d, d, d];
const RAISED: Vec3 = [-0.05, 0.5, 0.43];  // the right wrist from beside the hip to the front at shoulder height
const cycle = (c: number): Move[] => {
  const at = (i: number) => WARM_UP + c * 7 * HOLD + i * HOLD;
  return [
    { name: 'crouch', at: at(0), seconds: 0, shape: 'step', delta: all([0, -0.4, 0]), measured: 'pelvis' },
    { name: 'stand', at: at(1), seconds: 0, shape: 'step', delta: all([0, 0.4, 0]), measured: 'pelvis' },
    { name: 'side_step', at: at(2), seconds: 0, shape: 'step', delta: all([0.4, 0, 0]), measured: 'pelvis' },
    { name: 'side_back', at: at(3), seconds: 0, shape: 'step', delta: all([-0.4, 0, 0]), measured: 'pelvis' },
    // The hand pointing forwards when raised (its fingers along +Z), down again when lowered.
    { name: 'hand_raise', at: at(4), seconds: 0, shape: 'step', delta: [[0, 0, 0], [0, 0, 0], RAISED], rotation: [null, null, quat([0, 90, 0])], measured: 'rightWrist' },
    { name: 'hand_lower', at: at(5), seconds: 0, shape: 'step', delta: [[0, 0, 0], [0, 0, 0], RAISED.map((x) => -x) as Vec3], rotation: [null, null, base[2].rotation], measured: 'rightWrist' },
    // 25 cm up and down again in 0.45 s (a thrown body's flight to that height).
    { name: 'jump', at: at(6), seconds: 0.45, shape: 'hop', delta: all([0, 0.25, 0]), measured: 'pelvis' },
  ];
};
const moves = Array.from({ length: cycles }, (_, c) => cycle(c)).flat();
const seconds = WARM_UP + cycles * 7 * HOLD;

// ---- Running it.

interface Tick { t: number; script: number; head: Vec3; pelvis: Vec3 | null; rightWrist: Vec3 | null }
type Pose = PoseTiming & { pelvis: Vec3 };
interface Run { start: number; ticks: Tick[]; frames: number[]; poses: Pose[]; errors: string[]; isolated: boolean; cores: number }
declare const window: { benchLatency: (script: unknown) => Promise<Run> };

if (!args.includes('--no-build')) {
  const build = spawnSync('npm', ['run', 'build:lib'], { stdio: 'inherit' });
  if (build.status !== 0) process.exit(1);
}
const server = await startExample();
const browser = await launch();
let run: Run;
try {
  const { page, log } = await openPage(browser, `${server.url}latency/page.html`, async (p) => {
    // The bench's page, served beside the library as the example's server serves its own (same headers).
    await p.route(`${server.url}latency/*`, (route) => {
      const file = new URL(route.request().url()).pathname.split('/').pop()!;
      route.fulfill({ body: readFileSync(join('scripts/latency', file)), contentType: file.endsWith('.js') ? 'text/javascript' : 'text/html',
        headers: { 'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' } });
    });
  });
  await page.waitForFunction(() => typeof window.benchLatency === 'function', null, { timeout: 60_000 });
  run = await page.evaluate((script) => window.benchLatency(script), { base, moves, hz, seconds, backend: 'wasm' });
  if (log.errors.length || run.errors.length) throw new Error(`the page logged errors: ${[...log.errors, ...run.errors].join('; ')}`);
  if (!run.isolated) throw new Error('the page is not cross-origin isolated: WASM would run on one thread');
} finally {
  await browser.close();
  server.stop();
}

// ---- Measuring it.

const round = (x: number | null, digits = 1) => (x === null || !Number.isFinite(x) ? null : Math.round(x * 10 ** digits) / 10 ** digits);
/** The p-th percentile by the nearest rank (as RollingStats); null for none. */
function percentile(values: number[], p: number): number | null {
  if (!values.length) return null;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.min(sorted.length - 1, Math.max(0, Math.ceil((p / 100) * sorted.length) - 1))];
}
const stats = (values: number[]) => ({ median: round(percentile(values, 50)), p95: round(percentile(values, 95)) });
const sub = (a: Vec3, b: Vec3) => a.map((x, c) => x - b[c]) as Vec3;
const dot = (a: Vec3, b: Vec3) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

const { ticks, frames, start } = run;
const measuredAfter = start + (WARM_UP - 1) * 1000;  // the window is full from 1.4 s
const poses = run.poses.filter((p) => p.readAt >= measuredAfter);
const ready = poses.map((p) => p.at - p.readAt);
const drawnAt = (ms: number) => ticks.find((t) => t.t >= ms && t.pelvis)?.t ?? NaN;
const shown = poses.map((p) => drawnAt(p.at) - p.readAt);
// The resampler: from each reading to the 30 Hz frame made at it or after it (0: it completed one).
const readings = ticks.filter((t) => t.t >= measuredAfter).map((t) => t.t);
let f = 0;
const waits = readings.map((t) => {
  while (f < frames.length && frames[f] < t) f++;
  return f < frames.length ? frames[f] - t : NaN;
}).filter(Number.isFinite);
const intervals = readings.slice(1).map((t, i) => t - readings[i]);
const compute = poses.map((p) => p.timing.msPerWindow * p.timing.windows);
const contacts = poses.map((p) => p.timing.msContacts ?? 0);
// The newest pose is eased in from the one before over their interval, at most one 30 Hz frame (LiveSession).
const easing = poses.slice(1).map((p, i) => Math.min(1000 / 30, Math.max(1, p.at - poses[i].at)));

/** A move's response: ms from its first reading until the measured point is 50 % / 90 % of the way. */
function response(move: Move, next: Move | undefined) {
  const at = start + move.at * 1000;
  const end = next ? start + next.at * 1000 : ticks[ticks.length - 1].t;
  const first = ticks.find((t) => t.t >= at)!.t;
  const value = (t: Tick) => t[move.measured];
  const steady = (from: number, to: number) => {
    const inside = ticks.filter((t) => t.t >= from && t.t < to && value(t));
    return [0, 1, 2].map((c) => percentile(inside.map((t) => value(t)![c]), 50)!) as Vec3;
  };
  const before = steady(at - 500, at);
  const delta = move.delta[move.measured === 'pelvis' ? 0 : 2];
  // A step: towards the steady state after it; the jump: towards the head's highest point, and back.
  const target = move.shape === 'step' ? sub(steady(end - 500, end), before) : delta;
  const progress = (p: Vec3) => dot(sub(p, before), target) / dot(target, target);
  const after = ticks.filter((t) => t.t >= first && t.t < end && value(t));
  const reached = (x: number) => {
    const hit = after.find((t) => progress(value(t)!) >= x);
    return hit ? round(hit.t - first) : null;
  };
  const result: Record<string, number | null> = { halfway_ms: reached(0.5), ninety_ms: reached(0.9) };
  if (move.shape === 'hop') {
    const top = after.reduce((a, b) => (progress(value(b)!) > progress(value(a)!) ? b : a));
    result.peak_fraction = round(progress(value(top)!), 2);
    result.peak_lag_ms = round(top.t - (first + (move.seconds * 1000) / 2));
  }
  if (move.measured === 'pelvis' && delta[1] !== 0 && move.shape === 'step') {
    // Its parts: tracking frames until the model gives a pose halfway (the resampler, the worker busy
    // with older frames, the model and the 1€ filter), that pose's way through the worker, then the easing and display.
    const model = poses.find((p) => p.readAt >= first && p.readAt < end && progress(p.pelvis) >= 0.5);
    if (model) Object.assign(result, { halfway_frame_ms: round(model.readAt - first), halfway_ready_ms: round(model.at - model.readAt),
      halfway_shown_ms: result.halfway_ms === null ? null : round(result.halfway_ms - (model.at - first)) });
  }
  return result;
}

const responses = moves.map((m, i) => ({ name: m.name, measured: response(m, moves[i + 1]) }));
const summary: Record<string, unknown> = {};
for (const name of [...new Set(moves.map((m) => m.name))]) {
  const mine = responses.filter((r) => r.name === name);
  for (const key of Object.keys(mine[0].measured)) {
    const values = mine.map((r) => r.measured[key] ?? null);
    const found = values.filter((v): v is number => v !== null);
    // A move whose pelvis never got there counts as never: the median only of the cycles that did is said with their number.
    summary[`${name}_${key.replace('ninety', '90')}`] = found.length === values.length ? round(percentile(found, 50), key === 'peak_fraction' ? 2 : 1) : null;
    if (found.length !== values.length) summary[`${name}_${key.replace('ninety', '90')}_reached`] = `${found.length} of ${values.length}`;
  }
}

const result = {
  ready_ms_median: stats(ready).median,
  ready_ms_p95: stats(ready).p95,
  shown_ms_median: stats(shown).median,
  shown_ms_p95: stats(shown).p95,
  ...summary,
  stages_ms: {
    resampler_wait: stats(waits),
    worker_queue: stats(poses.map((p) => p.sentAt - p.readAt)),
    forward_passes: stats(compute),
    contacts: stats(contacts),
    worker_other: stats(poses.map((p, i) => p.at - p.sentAt - compute[i] - contacts[i])),
    easing_span: stats(easing),
    pose_interval: stats(poses.slice(1).map((p, i) => p.at - poses[i].at)),
  },
  moves: responses.map((r) => ({ name: r.name, ...r.measured })),
  reading_hz_median: round(1000 / percentile(intervals, 50)!),
  reading_interval_ms_p95: round(percentile(intervals, 95)),
  poses: poses.length,
  cycles,
  seconds,
  wasm_threads: wasmThreads(run.cores),
  machine: `${cpus().length} × ${cpus()[0]?.model ?? 'unknown CPU'}, headless Chromium, no rendering`,
};
console.log(JSON.stringify(result, null, 2));
if (jsonOut) writeFileSync(jsonOut, `${JSON.stringify(result, null, 2)}\n`);
