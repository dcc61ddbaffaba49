/**
 * `npm run bench [-- --json out.json] [--threads N]`: the shipped diffusion model in Node, on
 * onnxruntime-web (WASM) and onnxruntime-node (CPU): ms per denoiser forward, ms per window at
 * 5/10/20/50 DDIM steps, a window's mean of K one-step samples run as one batch against K windows of one sample
 * in turn, and the real-time factor of streaming (causal) mode: synthesised frames
 * per second of compute ÷ 30. Streaming runs what the built page runs on WASM on this machine
 * (web/lib/model/pageSampling.ts): its threads and its steps and samples. Where the sidecar names a
 * WASM variant (int8 weights), it is measured beside the float32 model, alternating, two rounds.
 * Then the spread view's update (web/src/app/SpreadView.ts): K samples of the model the page loads on WASM,
 * at the view's DDIM steps, at the newest frame of a window; and the foot-contact estimator's (the sidecar's contact_model): one
 * online window, and a whole clip's frames batched as offline. Medians over repeats, both runtimes in one run. First, what the
 * page adds per display frame on its own thread: the foot stage (web/lib/kinematics/feet.ts) and the
 * arms' IK (reach.ts), per call over a real clip's poses (tests/fixtures/features.json; the foot stage
 * also over tests/fixtures/feet.json's, the same walk sunk into the floor: both legs' IK every frame).
 */
import { readFileSync, writeFileSync } from 'node:fs';
import { cpus } from 'node:os';
import * as ortNode from 'onnxruntime-node';
import * as ortWeb from 'onnxruntime-web';
import type { TrackingFrame } from '../web/lib/kinematics/features';
import { FootLock } from '../web/lib/kinematics/feet';
import { reachTracking } from '../web/lib/kinematics/reach';
import { fromRows, type Mat3, type Vec3 } from '../web/lib/kinematics/rotations';
import { defaultSkeleton } from '../web/lib/kinematics/skeleton';
import { MirrorAveraged } from '../web/lib/model/MirrorAveraged';
import { checkContactSidecar, checkSidecar, ContactModel, DiffusionModel } from '../web/lib/model/models';
import { initialSampling, wasmThreads } from '../web/lib/model/pageSampling';
import { contactsPerFrame, latestContact, sampleLatest, synthesizeLatest } from '../web/lib/model/synthesis';
import { SPREAD_STEPS } from '../web/src/app/settings';
import { parseRecording } from '../web/src/recording/recording';

const STEPS = [5, 10, 20, 50];
const args = process.argv.slice(2);
const jsonOut = args.includes('--json') ? args[args.indexOf('--json') + 1] : null;
const threads = args.includes('--threads') ? Number(args[args.indexOf('--threads') + 1]) : wasmThreads(cpus().length);
const sidecar = checkSidecar(JSON.parse(readFileSync('public/models/bodiffusion.json', 'utf8')));
const bytes = readFileSync('public/models/bodiffusion.onnx');
const defaults = { steps: sidecar.diffusion!.default_steps, samples: sidecar.diffusion!.default_samples ?? 1,
  mirror: sidecar.diffusion!.default_mirror ?? false };
const streamed = initialSampling(defaults, 'wasm', { steps: null, samples: null, mirror: null });
const recording = parseRecording(readFileSync('public/recordings/walk.json', 'utf8'));

async function medianMs(fn: () => Promise<unknown>, repeats: number): Promise<number> {
  await fn();
  const times: number[] = [];
  for (let i = 0; i < repeats; i++) {
    const start = performance.now();
    await fn();
    times.push(performance.now() - start);
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(times.length / 2)];
}

/** Median µs of `fn(frame)` per call, over `passes` passes of `frames` frames (the first pass warms up). */
function medianMicros(frames: number, passes: number, fn: (frame: number) => unknown): number {
  const times: number[] = [];
  for (let pass = 0; pass <= passes; pass++) {
    for (let f = 0; f < frames; f++) {
      const start = performance.now();
      fn(f);
      if (pass) times.push(1000 * (performance.now() - start));
    }
  }
  times.sort((a, b) => a - b);
  return times[Math.floor(times.length / 2)];
}

/** The foot stage's and the arms' IK's cost per display frame, µs. */
function displayStages() {
  type Clip = { local_rot: number[][][][]; root_pos: number[][] };
  const read = (file: string) => JSON.parse(readFileSync(`tests/fixtures/${file}`, 'utf8'));
  const features = read('features.json');
  const feet = read('feet.json');
  const poses = (clip: Clip) => clip.local_rot.map((rows) => rows.map((m) => fromRows(m))) as Mat3[][];
  const [real, sunk] = [poses(features), poses(feet)];
  const tracking: TrackingFrame[] = features.track_rot.map((rot: number[][][], f: number) => ({
    rot: rot.map((m) => fromRows(m)) as TrackingFrame['rot'], pos: features.track_pos[f] }));
  const stage = (local: Mat3[][], root: number[][]) => {
    const lock = new FootLock(defaultSkeleton);
    return medianMicros(local.length, 200, (f) => lock.step(local[f], root[f] as Vec3, feet.contact[f], feet.dt[f]));
  };
  const out = { feet_us: stage(real, features.root_pos), feet_sunk_us: stage(sunk, feet.root_pos),
    reach_us: medianMicros(real.length, 200, (f) => reachTracking(defaultSkeleton, real[f], features.root_pos[f], tracking[f])) };
  console.log(`per display frame: foot stage ${out.feet_us.toFixed(1)} µs (${out.feet_sunk_us.toFixed(1)} µs with both legs' IK every frame), arms' IK ${out.reach_us.toFixed(1)} µs (medians, ${real.length}-frame clip)`);
  return out;
}

const display = displayStages();

async function run(name: string, ort: typeof ortWeb, session: ortWeb.InferenceSession) {
  const model = new DiffusionModel(session, ort.Tensor, sidecar);
  const w = sidecar.window;
  const cond = new Float32Array(w * 54).fill(0.1);
  const windowFrames = (first: number) => Array.from({ length: w }, (_, i) => first + i);  // one window's frame numbers
  const feed = { x_t: new ort.Tensor('float32', new Float32Array(w * 132), [1, w, 132]),
    timestep: new ort.Tensor('float32', Float32Array.of(500), [1]), cond: new ort.Tensor('float32', cond, [1, w, 54]) };
  const msPerForward = await medianMs(() => session.run(feed), 50);
  const msPerWindow: Record<string, number> = {};
  model.samples = 1;  // per window: one sample, the paper's protocol
  for (const steps of STEPS) {
    model.steps = steps;
    msPerWindow[steps] = await medianMs(() => model.predict(cond, 1, windowFrames(0)), Math.max(3, Math.round(200 / steps)));
  }
  // The mean of K one-step samples as the page runs it, one batch of K in one forward, against K one-sample windows in turn.
  const samplesOneStep: Record<string, { batched_ms: number; one_by_one_ms: number }> = {};
  model.steps = 1;
  for (const k of [2, 4]) {
    model.samples = k;
    const batched = await medianMs(() => model.predict(cond, 1, windowFrames(0)), 30);
    model.samples = 1;
    const oneByOne = await medianMs(async () => { for (let s = 0; s < k; s++) await model.predict(cond, 1, windowFrames(s * w)); }, 30);
    samplesOneStep[k] = { batched_ms: batched, one_by_one_ms: oneByOne };
  }
  // A one-step sample and its mirror image's (the page's default since 2026-12-25), in two calls, against two samples in one.
  const mirroredOneStep = await medianMs(() => new MirrorAveraged(model).predict(cond, 1, windowFrames(0)), 30);
  model.steps = streamed.steps;  // streaming: what the page runs on WASM
  model.samples = streamed.samples;
  const shown = streamed.mirror ? new MirrorAveraged(model) : model;
  const frames = Math.min(recording.frames, 90);
  const start = performance.now();
  for (let f = 0; f < frames; f++) await synthesizeLatest(shown, defaultSkeleton, recording.tracking.slice(Math.max(0, f - w), f + 1));
  const seconds = (performance.now() - start) / 1000;
  const result = { ms_per_forward: msPerForward, ms_per_window: msPerWindow, samples_one_step: samplesOneStep,
    mirrored_one_step_ms: mirroredOneStep, realtime_factor: frames / seconds / sidecar.fps };
  console.log(`${name.padEnd(6)} forward ${msPerForward.toFixed(2)} ms | window ${STEPS.map((s) => `${s}: ${msPerWindow[s].toFixed(1)}`).join(', ')} ms | `
    + `1 step, K samples in one batch / one by one: ${Object.entries(samplesOneStep).map(([k, r]) => `${k}: ${r.batched_ms.toFixed(1)} / ${r.one_by_one_ms.toFixed(1)}`).join(', ')} ms, `
    + `one and its mirror image's ${mirroredOneStep.toFixed(1)} ms | `
    + `streaming at ${model.steps} step${model.steps === 1 ? '' : 's'} × ${model.samples} sample${model.samples === 1 ? '' : 's'}${streamed.mirror ? ', mirror-averaged' : ''}: ${result.realtime_factor.toFixed(2)}× real time`);
  return result;
}

ortWeb.env.wasm.numThreads = threads;
// The page's WASM file (the int8 variant where the sidecar names one) beside the float32 model, interleaved.
const wasmFile = sidecar.wasm_variant ? `public/models/${sidecar.wasm_variant}` : null;
const wasmBytes = wasmFile ? readFileSync(wasmFile) : null;
const rounds: { float32: Awaited<ReturnType<typeof run>>; page?: Awaited<ReturnType<typeof run>> }[] = [];
for (let round = 0; round < 2; round++) {
  rounds.push({ float32: await run('wasm', ortWeb, await ortWeb.InferenceSession.create(bytes, { executionProviders: ['wasm'] })) });
  if (wasmBytes) rounds[round].page = await run('int8', ortWeb, await ortWeb.InferenceSession.create(wasmBytes, { executionProviders: ['wasm'] }));
}
const web = rounds[1].float32;
const node = await run('node', ortWeb, await ortNode.InferenceSession.create(bytes, { intraOpNumThreads: threads }) as unknown as ortWeb.InferenceSession);
// The spread view's update: what the worker runs for it on WASM (the shown model, its int8 variant where it has one).
const spreadFile = sidecar.wasm_variant ?? 'bodiffusion.onnx';
const spreadModel = new DiffusionModel(await ortWeb.InferenceSession.create(wasmBytes ?? bytes, { executionProviders: ['wasm'] }),
  ortWeb.Tensor, sidecar);
spreadModel.steps = SPREAD_STEPS;
const spreadWindow = recording.tracking.slice(0, sidecar.window + 1);
const spreadMs: Record<string, number> = {};
for (const k of [2, 4, 8]) {
  spreadModel.samples = k;
  spreadMs[k] = await medianMs(() => sampleLatest(spreadModel, defaultSkeleton, spreadWindow), 7);
}
console.log(`spread view update (${spreadFile}, ${SPREAD_STEPS} steps): ${Object.entries(spreadMs).map(([k, ms]) => `${k} samples ${ms.toFixed(0)} ms`).join(', ')}`);
// The foot-contact estimator the worker runs beside the model: per online request, and per frame of an offline clip.
let contactMs: { file: string; online_ms: number; offline_ms_per_frame: number } | null = null;
if (sidecar.contact_model) {
  const file = `public/models/${sidecar.contact_model}`;
  const contact = new ContactModel(await ortWeb.InferenceSession.create(readFileSync(file), { executionProviders: ['wasm'] }), ortWeb.Tensor,
    checkContactSidecar(JSON.parse(readFileSync(file.replace(/\.onnx$/, '.json'), 'utf8'))));
  const online = await medianMs(() => latestContact(contact, recording.tracking.slice(0, contact.window + 1)), 15);
  const offline = await medianMs(() => contactsPerFrame(contact, recording.tracking), 3) / recording.frames;
  contactMs = { file: sidecar.contact_model, online_ms: online, offline_ms_per_frame: offline };
  console.log(`contact model (${sidecar.contact_model}, WASM): ${online.toFixed(1)} ms per online window, ${offline.toFixed(2)} ms per frame offline (batched)`);
}
const ratio = (key: 'ms_per_forward') => rounds.map((r) => r.float32[key] / r.page![key]);
const out = { default_steps: defaults.steps, default_samples: defaults.samples,
  streamed: { steps: streamed.steps, samples: streamed.samples },
  machine: `${cpus()[0]?.model ?? 'unknown CPU'} × ${cpus().length}, ${threads} thread(s)`,
  model: sidecar.model, wasm: web, node,
  ...(wasmBytes && { wasm_variant: { file: sidecar.wasm_variant, bytes: wasmBytes.length, float32_bytes: bytes.length, ...rounds[1].page!,
    forward_speedup_per_round: ratio('ms_per_forward') } }),
  spread_update_ms: { file: spreadFile, steps: SPREAD_STEPS, by_samples: spreadMs },
  display_stage_us: display, contact_model: contactMs };
if (wasmBytes) console.log(`int8 forward speed-up over float32 on WASM, per round: ${out.wasm_variant!.forward_speedup_per_round.map((x) => `${x.toFixed(2)}×`).join(', ')}`);
if (jsonOut) writeFileSync(jsonOut, JSON.stringify(out, null, 1));
console.log(`machine: ${out.machine}`);
