/**
 * The demo page: plays recorded 3-point tracking through the shipped model (in a worker) and shows
 * the synthesised body on a skinned avatar, beside the ground truth when the recording has it; or
 * runs live, from a WebXR headset and controllers, the desktop puppet or a replayed stream.
 */
import GUI from 'lil-gui';
import { GlbAvatar } from './avatar/GlbAvatar';
import { BodyDisplay } from './app/BodyDisplay';
import { Engine } from './app/Engine';
import { onFileDrop, pickFile, saveFile } from './app/files';
import { FrameClock } from './app/FrameClock';
import { Hud } from './app/Hud';
import { readPageOptions } from './app/settings';
import { Stage } from './app/Stage';
import { StatusLine } from './app/StatusLine';
import { writeBvh } from './export/bvh';
import { FullBody } from './FullBody';
import { DesktopPuppet } from './live/DesktopPuppet';
import { SessionRecorder } from './live/SessionRecorder';
import { defaultSkeleton as skeleton } from './kinematics/skeleton';
import { initialSampling } from './model/pageSampling';
import { PoseGuard } from './model/poseGuard';
import { MAX_BYTES, parseRecording } from './recording/recording';
import { MODEL_FPS, resampleRecording } from './recording/resample';
import type { LiveSource } from './sources/LiveSource';
import { Playback } from './sources/Playback';
import { PuppetSource } from './sources/PuppetSource';
import { StreamSource } from './sources/StreamSource';
import { XrSource } from './sources/XrSource';
import type { Sampling } from './worker/protocol';
import type { EmulatedHeadset } from './xr/EmulatedHeadset';
import { XrPanel } from './xr/XrPanel';
import { XrSession } from './xr/XrSession';

// A link can choose what the page starts with: ?recording=salsa.json&model=regression&mode=streaming&backend=wasm
const options = readPageOptions(location.search);
const state = options.settings;
// Absolute: the worker resolves relative URLs against its own script, not the page.
const url = (path: string) => new URL(path, document.baseURI).href;
const MODELS = {
  diffusion: { onnx: url('models/bodiffusion.onnx'), json: url('models/bodiffusion.json'), int8: options.int8 },
  regression: { onnx: url('models/regression.onnx'), json: url('models/regression.json'), int8: options.int8 },
};

const app = document.querySelector<HTMLDivElement>('#app')!;
const status = new StatusLine(document.querySelector<HTMLDivElement>('#status')!);
// ?quality=low also starts the renderer without antialiasing (fixed once the WebGL context exists).
const stage = new Stage(app, { antialias: state.quality !== 'low' });
const hud = new Hud(document.body);
const engine = new Engine();
const display = new BodyDisplay(stage);
const bodyView = display.view;
const xrPanel = new XrPanel();  // the HUD inside XR; not in the body's group, whose mirror would flip its text
stage.scene.add(xrPanel);
stage.setQuality(state.quality, options.renderScale);

let live: LiveSource | null = null;  // the live source shown, or null while the recording plays back
const puppet = new DesktopPuppet(app);
// Live sources can lose a joint on purpose (tests, demos): the replayed stream drops these.
const droppedJoints = new Set<number>();
let timeSlider: { max(v: number): unknown } | null = null;
let backendLabel = 'loading…';
let modelReady = false;
let samplingChosen = false;  // the sampler's settings start as the query's or the shipped model's
const sampling = (): Sampling => ({ steps: state.steps, samples: state.samples });
const streamed = () => state.source !== 'recording' || state.mode === 'streaming';
const modelLabel = () => (state.model === 'diffusion'
  ? `BoDiffusion, ${state.steps} steps × ${state.samples} sample${state.samples === 1 ? '' : 's'}` : 'regression baseline')
  + (streamed() && state.smoothing ? ', 1€ filter' : '') + (state.reach ? ', IK' : '');

const consoleErrors: string[] = [];
const clock = new FrameClock();
const guard = new PoseGuard();  // a non-finite pose is never drawn: the last good one is held
const recorder = new SessionRecorder(30);
// The recording played back; PlaybackPage is what it reads of the page.
const playback = new Playback(engine, { settings: state, get modelReady() { return modelReady; }, status, sampling, modelLabel }, guard);
// ?xr=emulate: an emulated headset (iwer) stands in for a real one; it must be installed before
// the VR button looks for WebXR.
const emulator: EmulatedHeadset | null = options.emulateXr
  ? new (await import('./xr/EmulatedHeadset')).EmulatedHeadset() : null;
let sourceBeforeXr = state.source;
const xr = new XrSession(stage.renderer, document.body, {
  start: (mode) => {
    sourceBeforeXr = state.source;
    state.source = 'xr';
    startLive();
    stage.setPassthrough(mode === 'immersive-ar');
    status.say('Stand straight and pull a trigger (or pinch) to calibrate your height; squeeze to switch mirror / first person.');
  },
  end: () => {
    state.source = sourceBeforeXr;
    startLive();
    stage.setPassthrough(false);
    bodyView.reset();
    xrPanel.hide();
    display.setHeadVisible(true);
  },
  calibrate: () => { if (live instanceof XrSource) live.calibrate(); },
  toggleView: () => { state.view = bodyView.toggle(); },
  toggleRecording: () => toggleSessionRecording(),
});

async function loadRecordingText(text: string, size: number, name: string): Promise<void> {
  try {
    const read = parseRecording(text, size);
    // Synthesis, ghost, metrics and BVH at the model's rate; the clock stays in the recording's seconds.
    const rec = resampleRecording(read, MODEL_FPS);
    playback.load(rec);
    timeSlider?.max(rec.frames / rec.fps);
    const resampled = rec === read ? '' : ` (resampled to ${rec.frames} at ${rec.fps} Hz for the model)`;
    status.say(`${name}: ${read.frames} frames at ${read.fps} Hz${resampled}${rec.source ? ` — ${rec.source}` : ''}`);
    await playback.recompute();
  } catch (err) {
    status.say(`Could not load ${name}: ${(err as Error).message}. Still playing the previous recording.`, 'error');
  }
}

async function loadShippedRecording(file: string): Promise<void> {
  const response = await fetch(`recordings/${file}`);
  if (!response.ok) {
    status.say(`recordings/${file}: ${response.status} ${response.statusText}`, 'error');
    return;
  }
  const text = await response.text();
  await loadRecordingText(text, text.length, file);
}

async function loadUserFile(file: File): Promise<void> {
  if (/\.(glb|gltf|vrm)$/i.test(file.name)) {
    await loadAvatar(file);  // with its own size limit
    return;
  }
  if (file.size > MAX_BYTES) {
    status.say(`Could not load ${file.name}: file is ${(file.size / 2 ** 20).toFixed(1)} MiB; recordings are limited to ${MAX_BYTES / 2 ** 20} MiB. Still playing the previous recording.`, 'error');
    return;
  }
  await loadRecordingText(await file.text(), file.size, file.name);
}

async function loadAvatar(file: File): Promise<void> {
  try {
    const loaded = await GlbAvatar.load(file, skeleton);
    display.setAvatar(loaded);
    status.say(`Avatar ${file.name}: ${loaded.mappedCount} of 22 joints mapped (${loaded.rigName})`);
  } catch (err) {
    status.say(`Could not use ${file.name} as an avatar: ${(err as Error).message}`, 'error');
  }
}

// A worker that dies is replaced; the page says so, and once the new one is ready, that it was.
let workerLost: string | null = null;
engine.onLost = (reason) => {
  workerLost = `The inference worker stopped (${reason}) and was started again.`;
  status.say(`The inference worker stopped (${reason}): starting a new one…`, 'error');
  void startEngine();
};

async function startEngine(): Promise<void> {
  modelReady = false;
  backendLabel = 'loading…';
  engine.onProgress = (file, loaded, total) => {
    const pct = total ? ` ${Math.round((100 * loaded) / total)}%` : ` ${(loaded / 2 ** 20).toFixed(1)} MiB`;
    status.say(`Loading ${file}…${pct}`);
  };
  try {
    const ready = await engine.start(state.backend, MODELS);
    if (!samplingChosen) {  // the first start only: a backend switch keeps what the user has
      samplingChosen = true;
      const { note, ...initial } = initialSampling(ready.defaultSampling, ready.backend, options.asked);
      Object.assign(state, initial);
      status.notice = { text: [note, ...options.problems].join(' ').trim(), kind: options.problems.length ? 'error' : 'info' };
    }
    backendLabel = `${ready.backend} — ${ready.note}`;
    modelReady = true;
    if (workerLost) status.notice = { text: workerLost, kind: 'info' };  // said until the user chooses
    workerLost = null;
    status.say(`Model ready on ${ready.backend}. ${ready.note}. ${status.notice.text}`.trim(), status.notice.kind);
    await playback.recompute();
  } catch (err) {
    backendLabel = 'none';
    status.say(`The model could not be loaded: ${(err as Error).message}`, 'error');
  }
}

function startLive(): void {
  live?.dispose();
  live = null;
  if (state.source === 'recording') return;
  const body = FullBody.attach(engine, bodyView, () => ({ model: state.model, sampling: sampling(), window: 41, smooth: state.smoothing, reach: state.reach }), guard);
  // While a new worker starts (engine.onLost), the requests the old one dropped are not news.
  body.onError = (e) => { if (modelReady) status.say(`Live synthesis failed: ${e.message}`, 'error'); };
  body.onTrackingFrame = (frame) => recorder.add(frame, body.session.latestPose());
  live = state.source === 'xr' ? new XrSource(body, xr, display, xrPanel, state, status)
    : state.source === 'puppet' ? new PuppetSource(body, puppet) : new StreamSource(body, () => playback.recording, droppedJoints, puppet);
}

function toggleSessionRecording(): void {
  if (!recorder.recording) {
    recorder.start();
    status.say('Recording the live session (tracking and the synthesised body)… press again to stop and download.');
    return;
  }
  recorder.stop();
  try {
    saveFile(recorder.toJson(`live session (${state.source}, ${state.model}), ${new Date().toISOString()}`), 'bodiffusion-session.json', 'application/json');
    status.say(`Saved ${recorder.frames} frames (${(recorder.frames / 30).toFixed(1)} s); open it to replay.`);
  } catch (err) {
    status.say(`Nothing to save: ${(err as Error).message}`, 'error');
  }
}

stage.setFrameCallback((now, xrFrame) => {
  const dt = clock.tick(now);
  emulator?.update(now, xrFrame, xr.space);
  const source = live ? (modelReady ? live : null) : playback;
  const shown = source?.frame(now, dt, xrFrame);
  if (!shown) return;
  const inXr = live !== null && xr.active;  // the headset's view, not the orbit camera's
  display.show(shown, state, !inXr);
  hud.update({ renderFps: clock.fps, backend: backendLabel, model: modelLabel(), poseNote: guard.note(), ...shown.hud }, shown.newFrame);
  if (inXr) xrPanel.show(recorder.recording ? [...hud.lines, `REC ${(recorder.frames / 30).toFixed(1)} s (A / X: stop)`] : hud.lines, now);
});

function downloadBvh(): void {
  const recording = playback.recording;
  const poses = playback.poses(state.mode);
  if (!recording || !poses?.length) {
    status.say('Nothing synthesised yet to export.', 'error');
    return;
  }
  saveFile(writeBvh(skeleton, poses, recording.fps), `bodiffusion-${state.mode}.bvh`, 'text/plain');
}

async function buildGui(): Promise<void> {
  const index: { file: string; title: string }[] = await fetch('recordings/index.json').then((r) => r.json()).catch(() => []);
  const gui = new GUI({ title: 'bodiffusion' });
  gui.add(state, 'source', { 'recording (playback)': 'recording', 'live: recording as a stream': 'stream', 'live: desktop puppet (WASDQE C, shift-drag)': 'puppet' })
    .name('source').onChange(startLive);
  gui.add(state, 'recording', Object.fromEntries(index.map((r) => [r.title, r.file]))).name('recording').onChange((f: string) => void loadShippedRecording(f));
  gui.add({ open: () => pickFile('.json,application/json', (f) => void loadUserFile(f)) }, 'open').name('open recording…');
  gui.add(state, 'playing').name('play').listen();
  timeSlider = gui.add(state, 'time', 0, 60, 0.01).name('time (s)').listen().onChange(() => playback.timeChanged());
  gui.add(state, 'speed', 0.1, 2, 0.05).name('speed');
  gui.add(state, 'mode', { 'offline (whole clip)': 'offline', 'streaming (causal)': 'streaming' }).name('mode').onChange(() => void playback.recompute());
  gui.add(state, 'model', { 'BoDiffusion': 'diffusion', 'regression baseline': 'regression' }).name('model').onChange(() => void playback.recompute());
  const samplingChanged = () => {
    status.notice = { text: '', kind: 'info' };  // the user's own choice now
    void playback.recompute();
  };
  gui.add(state, 'steps', 1, 50, 1).name('DDIM steps').listen().onFinishChange(samplingChanged);
  gui.add(state, 'samples', 1, 8, 1).name('samples averaged').listen().onFinishChange(samplingChanged);
  gui.add(state, 'smoothing').name('smoothing (1€, streaming/live)');
  gui.add(state, 'reach').name('hands on tracking (IK)').onChange(() => void playback.recompute());
  gui.add(state, 'backend', { automatic: 'auto', WebGPU: 'webgpu', WASM: 'wasm' }).name('backend').onChange(() => void startEngine());
  gui.add(state, 'ghost', { beside: 'beside', overlaid: 'overlaid', hidden: 'hidden' }).name('ground truth');
  gui.add(state, 'errorColours').name('error colours');
  gui.add(state, 'quality', { high: 'high', 'low (weak GPU)': 'low' }).name('render quality').onChange((q: 'high' | 'low') => stage.setQuality(q, options.renderScale));
  gui.add({ bvh: downloadBvh }, 'bvh').name('export BVH');
  gui.add({ record: toggleSessionRecording }, 'record').name('record live session (again: save)');
  gui.add(state, 'view', { mirror: 'mirror', 'first person': 'first-person' }).name('XR view').listen();
  gui.add({ glb: () => pickFile('.glb,.gltf,.vrm', (f) => void loadUserFile(f)) }, 'glb').name('load GLB / VRM avatar…');
}

onFileDrop((file) => void loadUserFile(file));
window.addEventListener('error', (e) => consoleErrors.push(String(e.message)));

// For the browser tests: the state of the page, read-only.
const offlinePoses = () => playback.poses('offline');
Object.assign(window, {
  __bodiffusion: {
    state,
    ready: () => modelReady && (state.mode === 'streaming' || offlinePoses() !== null),
    backend: () => backendLabel,
    timing: () => playback.timing,
    recordingFrames: () => playback.recording?.frames ?? 0,
    frameAt: () => playback.frameAt(),
    offlinePoses: () => offlinePoses()?.map((p) => ({ localRot: p.localRot.map((m) => Array.from(m)), rootPos: p.rootPos })),
    avatarJoints: () => display.mannequin.jointPositions(),
    glbJoints: () => display.avatar?.jointPositions() ?? null,
    status: () => status.text,
    loadRecordingText: (text: string, name: string) => loadRecordingText(text, text.length, name),
    loadAvatarBytes: async (bytes: ArrayBuffer, name: string) => loadAvatar(new File([bytes], name)),
    bvh: () => {
      const poses = offlinePoses();
      return poses && playback.recording ? writeBvh(skeleton, poses, playback.recording.fps) : null;
    },
    live: () => {
      const session = live?.body.session;
      return session ? { state: [...session.resampler.state], pose: session.latestPose(), tracking: session.latestTracking } : null;
    },
    dropJoint: (k: number, lost: boolean) => { if (lost) droppedJoints.add(k); else droppedJoints.delete(k); },
    setSource: (source: typeof state.source) => { state.source = source; startLive(); },
    xr: () => ({ active: xr.active, scale: live?.body.scale ?? 1, view: state.view, source: state.source, passthrough: !stage.room.visible && !stage.scene.background,
      panel: xrPanel.visible ? xrPanel.lines : null }),
    latency: () => {
      const s = live?.body.session;
      return s ? { median: s.latency.percentile(50), p95: s.latency.percentile(95), count: s.latency.count,
        readyMedian: s.readyLatency.percentile(50), readyP95: s.readyLatency.percentile(95),
        handOffsetCmMedian: s.handOffsetCm.percentile(50), handOffsetCmP95: s.handOffsetCm.percentile(95) } : null;
    },
    renderFps: () => 1000 / clock.intervals.percentile(50),
    crashWorker: () => engine.crashWorker(),
    drawnPoses: () => ({ finite: guard.passed, held: guard.held }),
    resetStats: () => {
      const s = live?.body.session;
      clock.intervals.clear();
      s?.latency.clear();
      s?.readyLatency.clear();
      s?.handOffsetCm.clear();
    },
    emulator: () => emulator,
    followRecording: () => { if (playback.recording) emulator?.follow(playback.recording); },
    holdRecording: (seconds: number) => { if (playback.recording) emulator?.holdAt(playback.recording, seconds); },
    recorder: { start: () => recorder.start(), stop: () => { recorder.stop(); return recorder.toJson('test session'); }, frames: () => recorder.frames, recording: () => recorder.recording },
    errors: consoleErrors,
  },
});

void buildGui();
startLive();
void loadShippedRecording(state.recording).then(startEngine);
