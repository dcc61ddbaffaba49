/**
 * The demo page: plays recorded 3-point tracking through the shipped model (in a worker) and shows
 * the synthesised body on a skinned avatar, beside the ground truth when the recording has it; or
 * runs live, from a WebXR headset and controllers, the desktop puppet or a replayed stream.
 */
import GUI from 'lil-gui';
import * as THREE from 'three';
import { GlbAvatar } from './avatar/GlbAvatar';
import { Mannequin } from './avatar/Mannequin';
import { TrackerMarkers } from './avatar/TrackerMarkers';
import { Engine } from './app/Engine';
import { onFileDrop, pickFile, saveFile } from './app/files';
import { FrameClock } from './app/FrameClock';
import { Hud } from './app/Hud';
import { jitter, jointErrors, LOWER_BODY, mean } from './app/liveMetrics';
import { readPageOptions } from './app/settings';
import { Stage } from './app/Stage';
import { StatusLine } from './app/StatusLine';
import { writeBvh } from './export/bvh';
import { FullBody } from './FullBody';
import { DesktopPuppet } from './live/DesktopPuppet';
import { recordingSample } from './live/recordingStream';
import { SessionRecorder } from './live/SessionRecorder';
import type { Vec3 } from './kinematics/rotations';
import { defaultSkeleton as skeleton } from './kinematics/skeleton';
import { initialSampling } from './model/pageSampling';
import { PoseGuard } from './model/poseGuard';
import type { PoseFrame } from './model/synthesis';
import { MAX_BYTES, parseRecording, type Recording } from './recording/recording';
import { MODEL_FPS, resampleRecording } from './recording/resample';
import type { Sampling, Timing } from './worker/protocol';
import { BodyView, MIRROR_DISTANCE_M } from './xr/BodyView';
import { standingHeadHeight } from './xr/calibration';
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
const GHOST_OFFSET = new THREE.Vector3(1.0, 0, 0);

const app = document.querySelector<HTMLDivElement>('#app')!;
const status = new StatusLine(document.querySelector<HTMLDivElement>('#status')!);
// ?quality=low also starts the renderer without antialiasing (fixed once the WebGL context exists).
const stage = new Stage(app, { antialias: state.quality !== 'low' });
const hud = new Hud(document.body);
const engine = new Engine();
const avatar = new Mannequin(skeleton);
const ghost = new Mannequin(skeleton, { color: 0x8fb8ff, opacity: 0.35 });
const markers = new TrackerMarkers();
// The body and its markers share one place in the room (mirrored or first person in XR).
const body = new THREE.Group();
body.add(avatar, ghost, markers);
stage.scene.add(body);
const bodyView = new BodyView(body);
const xrPanel = new XrPanel();  // the HUD inside XR; not in `body`, whose mirror would flip its text
stage.scene.add(xrPanel);
let glb: GlbAvatar | null = null;
stage.setQuality(state.quality, options.renderScale);

let recording: Recording | null = null;
let live: FullBody | null = null;  // the live path, through the library's API
const puppet = new DesktopPuppet(app);
// Live sources can lose a joint on purpose (tests, demos): the replayed stream drops these.
const droppedJoints = new Set<number>();
let timeSlider: { max(v: number): unknown } | null = null;
let offlinePoses: PoseFrame[] | null = null;
let streamPose: { frame: number; pose: PoseFrame } | null = null;
let streamBusy = false;
let streamCollected: PoseFrame[] = [];
let timing: Timing | null = null;
let backendLabel = 'loading…';
let modelReady = false;
let samplingChosen = false;  // the sampler's settings start as the query's or the shipped model's
const sampling = (): Sampling => ({ steps: state.steps, samples: state.samples });
const streamed = () => state.source !== 'recording' || state.mode === 'streaming';
const modelLabel = () => (state.model === 'diffusion'
  ? `BoDiffusion, ${state.steps} steps × ${state.samples} sample${state.samples === 1 ? '' : 's'}` : 'regression baseline')
  + (streamed() && state.smoothing ? ', 1€ filter' : '') + (state.reach ? ', IK' : '');

let computeToken = 0;
const consoleErrors: string[] = [];
const recentPositions: Vec3[][] = [];
let lastShownFrame = -1;
let lastColouring: { pose: PoseFrame | null; on: boolean } = { pose: null, on: true };
const clock = new FrameClock();
const guard = new PoseGuard();  // a non-finite pose is never drawn: the last good one is held
const recorder = new SessionRecorder(30);
// ?xr=emulate: an emulated headset (iwer) stands in for a real one; it must be installed before
// the VR button looks for WebXR.
const emulator: EmulatedHeadset | null = options.emulateXr
  ? new (await import('./xr/EmulatedHeadset')).EmulatedHeadset() : null;
let sourceBeforeXr = state.source;
const xrPending = { calibrate: false, placeMirror: false };
const xr = new XrSession(stage.renderer, document.body, {
  start: (mode) => {
    sourceBeforeXr = state.source;
    state.source = 'xr';
    startLive();
    stage.setPassthrough(mode === 'immersive-ar');
    xrPending.placeMirror = true;
    status.say('Stand straight and pull a trigger (or pinch) to calibrate your height; squeeze to switch mirror / first person.');
  },
  end: () => {
    state.source = sourceBeforeXr;
    startLive();
    stage.setPassthrough(false);
    bodyView.reset();
    xrPanel.hide();
    avatar.setHeadVisible(true);
    glb?.setHeadVisible(true);
  },
  calibrate: () => { xrPending.calibrate = true; },
  toggleView: () => { state.view = bodyView.toggle(); },
  toggleRecording: () => toggleSessionRecording(),
});

async function loadRecordingText(text: string, size: number, name: string): Promise<void> {
  try {
    const read = parseRecording(text, size);
    // Synthesis, ghost, metrics and BVH at the model's rate; the clock stays in the recording's seconds.
    const rec = resampleRecording(read, MODEL_FPS);
    recording = rec;
    state.time = 0;
    timeSlider?.max(rec.frames / rec.fps);
    streamCollected = [];
    const resampled = rec === read ? '' : ` (resampled to ${rec.frames} at ${rec.fps} Hz for the model)`;
    status.say(`${name}: ${read.frames} frames at ${read.fps} Hz${resampled}${rec.source ? ` — ${rec.source}` : ''}`);
    await recompute();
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
  if (/\.(glb|gltf)$/i.test(file.name)) {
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
    if (glb) body.remove(glb.root);
    glb = loaded;
    body.add(glb.root);
    avatar.visible = false;
    status.say(`Avatar ${file.name}: ${glb.mappedCount} of 22 joints mapped (${glb.rigName})`);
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
    await recompute();
  } catch (err) {
    backendLabel = 'none';
    status.say(`The model could not be loaded: ${(err as Error).message}`, 'error');
  }
}

function startLive(): void {
  live?.dispose();
  live = null;
  if (state.source === 'recording') return;
  const fullBody = FullBody.attach(engine, bodyView, () => ({ model: state.model, sampling: sampling(), window: 41, smooth: state.smoothing, reach: state.reach }), guard);
  // While a new worker starts (engine.onLost), the requests the old one dropped are not news.
  fullBody.onError = (e) => { if (modelReady) status.say(`Live synthesis failed: ${e.message}`, 'error'); };
  fullBody.onTrackingFrame = (frame) => recorder.add(frame, fullBody.session.latestPose());
  live = fullBody;
}

/** This XR frame into the live body; first places the mirror and calibrates when asked to. */
function xrFrame(body: FullBody, now: number, frame: XRFrame | undefined): void {
  // The unscaled head only when asked for: the body reads the frame once more below.
  const head = xrPending.placeMirror || xrPending.calibrate ? xr.head(frame) : null;
  if (head) {
    const forward = new THREE.Vector3(head.rot[2], head.rot[5], head.rot[8]);  // the head joint faces its +Z
    const at = new THREE.Vector3(...head.pos);
    bodyView.placeMirror(at, forward);
    xrPanel.place(at.clone().addScaledVector(forward.setY(0).normalize(), MIRROR_DISTANCE_M), at);
    xrPending.placeMirror = false;
  }
  if (head && xrPending.calibrate) {
    xrPending.calibrate = false;
    try {
      const scale = body.calibrate();
      status.say(`Calibrated: head joint ${(standingHeadHeight(skeleton) / scale).toFixed(2)} m above the floor, tracking scaled by ${scale.toFixed(3)}.`);
    } catch (err) {
      status.say(`Calibration failed: ${(err as Error).message}`, 'error');
    }
  }
  xr.pollButtons(frame);
  bodyView.mode = state.view;
  bodyView.update();
  const firstPerson = state.view === 'first-person';
  avatar.setHeadVisible(!firstPerson);
  glb?.setHeadVisible(!firstPerson);
  if (frame && xr.space) body.updateFromXRFrame(frame, xr.space, now);
  else body.update(now);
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

async function recompute(): Promise<void> {
  offlinePoses = null;
  streamPose = null;
  streamCollected = [];
  recentPositions.length = 0;
  if (!recording || !modelReady || state.mode !== 'offline') return;
  const token = ++computeToken;
  const rec = recording;
  status.say(`Synthesising ${rec.frames} frames offline (${modelLabel()})…`);
  try {
    const result = await engine.offline(state.model, sampling(), rec.tracking, state.reach);
    if (token !== computeToken || rec !== recording) return;
    offlinePoses = result.poses;
    timing = result.timing;
    status.sayNotice();  // what the page chose or ignored stays said
  } catch (err) {
    if (token === computeToken) status.say(`Synthesis failed: ${(err as Error).message}`, 'error');
  }
}

function requestStreamFrame(frame: number): void {
  if (!recording || !modelReady || streamBusy || streamPose?.frame === frame) return;
  streamBusy = true;
  const rec = recording;
  const recent = rec.tracking.slice(Math.max(0, frame - 41), frame + 1);
  engine.online(state.model, sampling(), recent, frame, state.smoothing, state.reach).then((result) => {
    if (rec === recording && state.mode === 'streaming') {
      streamPose = { frame, pose: result.poses[0] };
      streamCollected.push(result.poses[0]);
      timing = result.timing;
    }
  }).catch((err: Error) => status.say(`Streaming failed: ${err.message}`, 'error')).finally(() => { streamBusy = false; });
}

function shownPose(frame: number): PoseFrame | null {
  if (state.mode === 'offline') return offlinePoses?.[frame] ?? null;
  requestStreamFrame(frame);
  return streamPose?.pose ?? null;
}

/** This display frame's reading into the live body, from its source, and the body's pose. */
function feedLive(body: FullBody, now: number, frame: XRFrame | undefined): void {
  if (state.source === 'xr') return xrFrame(body, now, frame);
  body.pushSample(state.source === 'puppet' || !recording ? puppet.sample(now / 1000) : recordingSample(recording, now / 1000, (k) => droppedJoints.has(k)));
  body.update(now);
}

function liveFrame(now: number, frame: XRFrame | undefined): void {
  if (!live || !modelReady) return;
  feedLive(live, now, frame);
  const session = live.session;
  const tracking = session.newestTracking();
  if (tracking) markers.setTracking(tracking, session.resampler.confidence);
  ghost.visible = false;
  const pose = live.pose;
  avatar.visible = !!pose && !glb;
  if (pose) {
    live.applyTo(avatar);
    if (lastColouring.pose) avatar.setErrors(null);  // live: no ground truth, plain colours (once)
    lastColouring = { pose: null, on: state.errorColours };
    if (glb) live.applyTo(glb);
    if (!xr.active) stage.follow(new THREE.Vector3(pose.positions[0][0], 0, pose.positions[0][2]));
  }
  const lost = session.resampler.state.map((s, k) => (s === 'tracked' ? '' : `${['head', 'left hand', 'right hand'][k]} ${s}`)).filter(Boolean);
  hud.update({ renderFps: clock.fps, msPerForward: session.timing?.msPerForward ?? NaN, msPerWindow: session.timing?.msPerWindow ?? NaN,
    backend: backendLabel, model: modelLabel(), mpjpeCm: NaN, lowerPeCm: NaN, jitter: NaN, tracking: lost.length ? `LOST: ${lost.join(', ')}` : 'all tracked',
    latencyMs: [session.latency.percentile(50), session.latency.percentile(95)], poseNote: guard.note() }, false);
  if (xr.active) xrPanel.show(recorder.recording ? [...hud.lines, `REC ${(recorder.frames / 30).toFixed(1)} s (A / X: stop)`] : hud.lines, now);
}

stage.setFrameCallback((now, xrFrame) => {
  const dt = clock.tick(now);
  emulator?.update(now, xrFrame, xr.space);
  if (state.source !== 'recording') {
    liveFrame(now, xrFrame);
    return;
  }
  if (!recording) return;
  const duration = recording.frames / recording.fps;
  if (state.playing) state.time = (state.time + dt * state.speed) % duration;
  const frame = Math.min(recording.frames - 1, Math.floor(state.time * recording.fps));
  markers.setTracking(recording.tracking[frame]);
  const gt = recording.groundTruth;
  // Beside the new synthesis: the ground truth, or else the body synthesised when it was recorded live.
  const shownBeside = gt ?? recording.synthesis;
  ghost.visible = !!shownBeside && state.ghost !== 'hidden';
  const offset = state.ghost === 'beside' ? GHOST_OFFSET : new THREE.Vector3();
  ghost.position.copy(offset);
  if (shownBeside) ghost.setPose(shownBeside.localRot[frame], shownBeside.rootPos[frame]);
  const pose = guard.pass(shownPose(frame));
  avatar.visible = !!pose && !glb;
  let values = { mpjpeCm: NaN, lowerPeCm: NaN, jitter: NaN };
  if (pose) {
    avatar.setPose(pose.localRot, pose.rootPos);
    glb?.setPose(pose.localRot, pose.rootPos);
    const pred = skeleton.forwardKinematics(pose.localRot, pose.rootPos).globalPos;
    if (frame !== lastShownFrame) {
      recentPositions.push(pred);
      if (recentPositions.length > 4) recentPositions.shift();
    }
    if (gt) {
      const errors = jointErrors(pred, skeleton.forwardKinematics(gt.localRot[frame], gt.rootPos[frame]).globalPos);
      // Recolouring touches every vertex: only when the shown pose changes, not every render frame.
      const colouring = { pose, on: state.errorColours };
      if (colouring.pose !== lastColouring.pose || colouring.on !== lastColouring.on) avatar.setErrors(colouring.on ? errors : null);
      lastColouring = colouring;
      values = { mpjpeCm: 100 * mean(errors), lowerPeCm: 100 * mean(errors, LOWER_BODY), jitter: jitter(recentPositions, recording.fps) };
    }
    stage.follow(new THREE.Vector3(pose.rootPos[0] + (ghost.visible ? offset.x / 2 : 0), 0, pose.rootPos[2]));
  }
  hud.update({ renderFps: clock.fps, msPerForward: timing?.msPerForward ?? NaN, msPerWindow: timing?.msPerWindow ?? NaN, backend: backendLabel,
    model: modelLabel(), ...values, poseNote: guard.note() },
    frame !== lastShownFrame);
  lastShownFrame = frame;
});

function downloadBvh(): void {
  const poses = state.mode === 'offline' ? offlinePoses : streamCollected;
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
  timeSlider = gui.add(state, 'time', 0, 60, 0.01).name('time (s)').listen().onChange(() => { streamPose = null; });
  gui.add(state, 'speed', 0.1, 2, 0.05).name('speed');
  gui.add(state, 'mode', { 'offline (whole clip)': 'offline', 'streaming (causal)': 'streaming' }).name('mode').onChange(() => void recompute());
  gui.add(state, 'model', { 'BoDiffusion': 'diffusion', 'regression baseline': 'regression' }).name('model').onChange(() => void recompute());
  const samplingChanged = () => {
    status.notice = { text: '', kind: 'info' };  // the user's own choice now
    void recompute();
  };
  gui.add(state, 'steps', 1, 50, 1).name('DDIM steps').listen().onFinishChange(samplingChanged);
  gui.add(state, 'samples', 1, 8, 1).name('samples averaged').listen().onFinishChange(samplingChanged);
  gui.add(state, 'smoothing').name('smoothing (1€, streaming/live)');
  gui.add(state, 'reach').name('hands on tracking (IK)').onChange(() => void recompute());
  gui.add(state, 'backend', { automatic: 'auto', WebGPU: 'webgpu', WASM: 'wasm' }).name('backend').onChange(() => void startEngine());
  gui.add(state, 'ghost', { beside: 'beside', overlaid: 'overlaid', hidden: 'hidden' }).name('ground truth');
  gui.add(state, 'errorColours').name('error colours');
  gui.add(state, 'quality', { high: 'high', 'low (weak GPU)': 'low' }).name('render quality').onChange((q: 'high' | 'low') => stage.setQuality(q, options.renderScale));
  gui.add({ bvh: downloadBvh }, 'bvh').name('export BVH');
  gui.add({ record: toggleSessionRecording }, 'record').name('record live session (again: save)');
  gui.add(state, 'view', { mirror: 'mirror', 'first person': 'first-person' }).name('XR view').listen();
  gui.add({ glb: () => pickFile('.glb,.gltf', (f) => void loadUserFile(f)) }, 'glb').name('load GLB avatar…');
}

onFileDrop((file) => void loadUserFile(file));
window.addEventListener('error', (e) => consoleErrors.push(String(e.message)));

// For the browser tests: the state of the page, read-only.
Object.assign(window, {
  __bodiffusion: {
    state,
    ready: () => modelReady && (state.mode === 'streaming' || offlinePoses !== null),
    backend: () => backendLabel,
    timing: () => timing,
    recordingFrames: () => recording?.frames ?? 0,
    frameAt: () => (recording ? Math.min(recording.frames - 1, Math.floor(state.time * recording.fps)) : -1),
    offlinePoses: () => offlinePoses?.map((p) => ({ localRot: p.localRot.map((m) => Array.from(m)), rootPos: p.rootPos })),
    avatarJoints: () => avatar.jointPositions(),
    glbJoints: () => glb?.jointPositions() ?? null,
    status: () => status.text,
    loadRecordingText: (text: string, name: string) => loadRecordingText(text, text.length, name),
    loadAvatarBytes: async (bytes: ArrayBuffer, name: string) => loadAvatar(new File([bytes], name)),
    bvh: () => (offlinePoses && recording ? writeBvh(skeleton, offlinePoses, recording.fps) : null),
    live: () => (live ? { state: [...live.session.resampler.state], pose: live.session.latestPose(), tracking: live.session.latestTracking } : null),
    dropJoint: (k: number, lost: boolean) => { if (lost) droppedJoints.add(k); else droppedJoints.delete(k); },
    setSource: (source: typeof state.source) => { state.source = source; startLive(); },
    xr: () => ({ active: xr.active, scale: live?.scale ?? 1, view: state.view, source: state.source, passthrough: !stage.room.visible && !stage.scene.background,
      panel: xrPanel.visible ? xrPanel.lines : null }),
    latency: () => {
      const s = live?.session;
      return s ? { median: s.latency.percentile(50), p95: s.latency.percentile(95), count: s.latency.count,
        readyMedian: s.readyLatency.percentile(50), readyP95: s.readyLatency.percentile(95),
        handOffsetCmMedian: s.handOffsetCm.percentile(50), handOffsetCmP95: s.handOffsetCm.percentile(95) } : null;
    },
    renderFps: () => 1000 / clock.intervals.percentile(50),
    crashWorker: () => engine.crashWorker(),
    drawnPoses: () => ({ finite: guard.passed, held: guard.held }),
    resetStats: () => { clock.intervals.clear(); live?.session.latency.clear(); live?.session.readyLatency.clear(); live?.session.handOffsetCm.clear(); },
    emulator: () => emulator,
    followRecording: () => { if (recording) emulator?.follow(recording); },
    holdRecording: (seconds: number) => { if (recording) emulator?.holdAt(recording, seconds); },
    recorder: { start: () => recorder.start(), stop: () => { recorder.stop(); return recorder.toJson('test session'); }, frames: () => recorder.frames, recording: () => recorder.recording },
    errors: consoleErrors,
  },
});

void buildGui();
startLive();
void loadShippedRecording(state.recording).then(startEngine);
