/**
 * The library in one class: a whole body, legs included, from the three points a VR headset tracks
 * (head and both hands), for an app's own three.js scene. Readings (WebXR frames, or WebXR's poses
 * an app reads itself) are carried to the model's head and wrist joints (xr/readXrFrame.ts) and go
 * through the demo's live path (LiveSession: resampled to the model's 30 Hz, the causal model in a
 * worker, the newest pose eased in, its head and wrists put at the newest reading by IK, its feet
 * held where they were planted and above the floor by IK on the legs), and a pose that is not
 * finite is never given out (PoseGuard): the last good one is held. One clock for all of it:
 * milliseconds on performance.now()'s, as WebXR's frame times are.
 */
import * as THREE from 'three';
import type { GlbAvatar } from './avatar/GlbAvatar';
import { Engine, type Ready } from './Engine';
import type { TrackingFrame } from './kinematics/features';
import { type Mat3, type Quat, quatToMatrix, type Vec3 } from './kinematics/rotations';
import { defaultSkeleton, TRACKED } from './kinematics/skeleton';
import { LiveSession, type LiveSettings, type PlantedFeet } from './live/LiveSession';
import type { JointSample, LiveSample } from './live/TrackingResampler';
import { initialSampling } from './model/pageSampling';
import { PoseGuard } from './model/poseGuard';
import type { PoseFrame } from './model/synthesis';
import { type Backend, type ModelFiles, type ModelName, StartError } from './worker/protocol';
import { armScaled, measureTPose } from './xr/armCalibration';
import { BodyView } from './xr/BodyView';
import { CalibrationError, calibrationScale, headHeightOfStature, PLAUSIBLE_STATURE_M } from './xr/calibration';
import { jointsFromXr, readXrPoses, type XrHand, type XrPoses } from './xr/readXrFrame';
import { scaledJoint, type XrTransform } from './xr/xrPoses';

export interface FullBodyOptions {
  /** URL of the ONNX model; its description is the `.json` of the same name beside it. */
  model: string;
  /** Where the model runs: 'auto' (the default) takes WebGPU on a real GPU and WASM elsewhere; 'webgpu'
   * is WebGPU, even in software, and `create` rejects where WebGPU has no adapter; 'wasm' is WASM.
   * `body.backend` says which it runs on, `body.backendNote` why. */
  backend?: Backend | 'auto';
  /** URL of a folder with onnxruntime-web's `ort-wasm-simd-threaded.asyncify.mjs` and `.wasm`: by
   * default the package's own (its `ort/`, which a bundler copies with the library). `create` rejects,
   * naming the runtime file, where either is not there. */
  runtime?: string;
  /**
   * 'locked' (the default): a foot the model's contact estimate says is planted is held where it was
   * put down, and no ankle or toe goes under the floor (y = 0), by IK on the legs at every `update`;
   * 'free': the legs as the model gives them (its feet slide and can sink into the floor).
   */
  feet?: 'locked' | 'free';
  /** Told as the model's files arrive (the graph, its contact model's: its description's `files` for
   * the backend): bytes `loaded` so far of `total`, and the URL of the `file` arriving. Where the
   * description lists no files, `loaded` and `total` are the arriving file's alone. */
  onProgress?: (progress: LoadProgress) => void;
}

export interface LoadProgress { file: string; loaded: number; total: number }

export type { XrTransform, XrHand };

/**
 * One reading as WebXR gives it, in the reference space the scene is drawn in ('local-floor': metres,
 * +Y up, the floor at y = 0): the viewer's pose (between the eyes, looking down −Z) and each hand's,
 * its controller's grip pose or its tracked hand's wrist joint's. Each is an XRRigidTransform (a
 * pose's `transform`) or a three.js Object3D's `{ position, quaternion: orientation }` in that space.
 * A pose the browser does not give is null: it is held, and after half a second eased to a hanging arm.
 */
export interface TrackingReading {
  /** Milliseconds on performance.now()'s clock (an XRFrame's time, requestAnimationFrame's); a reading
   * no later than the one before is ignored; one more than a second ahead of performance.now(), or under a
   * tenth of it and more than a second behind (seconds), is a RangeError. */
  time: number;
  viewer: XrTransform | null;
  left: XrHand | null;
  right: XrHand | null;
}

/** @internal A tracked joint of the model's, in the reference space: metres, +Y up, the floor at y = 0. */
export interface TrackedJoint {
  position: Vec3;
  /** A quaternion [x, y, z, w]. */
  rotation: Quat;
}

/** @internal One reading of the model's own tracked joints (the bench's scripted person): its head joint
 * (10 cm below and 7 cm behind the eyes, facing +Z) and its wrists (in the T-pose's axes); `time` as
 * TrackingReading's. */
export interface JointReading {
  time: number;
  head: TrackedJoint | null;
  leftWrist: TrackedJoint | null;
  rightWrist: TrackedJoint | null;
}

/** Metres (at the user's size) from the drawn head and wrists to where the newest reading, calibrated,
 * puts them (after `calibrate({ pose: 'T' })` a hand's place carried along its arm to the model's
 * arm length); null where that reading has no such pose. A hand out of the arm's reach stays this far from it. */
export interface Reach { head: number | null; leftWrist: number | null; rightWrist: number | null }

/** The body at one display frame: 22 joints, in the order of `FullBody.joints`. */
export interface BodyPose {
  /** Each joint's rotation relative to its parent's (the pelvis's: the room's), 3 × 3 row-major. */
  rotations: Mat3[];
  /** Each joint's position where `root` draws it (metres, in the space `root` is in). */
  positions: Vec3[];
  /** The time of the newest reading the model's pose was made from (ms, the readings' clock); its head
   * and wrists are put at the newest reading since. */
  time: number;
  /** Milliseconds from `time` to this update's `now`: how old the model's part of the body is. */
  latency: number;
  reach: Reach;
}

/** What the calibration measured and what it scales by (`FullBody.calibrate`). */
export interface Calibration {
  /** Tracking is multiplied by this before the model: the model's standing head height over the user's (1 uncalibrated). */
  scale: number;
  /** After `scale`, each hand's offset from its shoulder is multiplied by this: the model's arm length
   * over the user's, from a T-pose's arm span (1 without one). */
  armScale: number;
  /** The user's head joint standing, metres above the floor: measured, or from the height told; null uncalibrated. */
  headHeight: number | null;
  /** The user's arm span in the T-pose (wrist to wrist, metres); null without one. */
  span: number | null;
}

/** What `applyTo` poses: a Mannequin, or an avatar from `FullBody.loadAvatar`. */
export interface Avatar {
  setPose(localRot: Mat3[], rootPos: Vec3): void;
}

// The worker's name for the model it loads; the model's description says whether it is a diffusion
// or a regression model.
const MODEL: ModelName = 'diffusion';
const BACKENDS = ['auto', 'webgpu', 'wasm'];
const FEET = ['locked', 'free'];
const JOINT_KEYS = ['head', 'leftWrist', 'rightWrist'] as const;
// A time further ahead of performance.now() than this is on another clock (Date.now()); further behind, and a
// tenth of it or less, too (seconds).
const CLOCK_SLACK_MS = 1000;

export class FullBody {
  /** The 22 joints' names, in the order of `pose`'s lists. */
  static readonly joints: readonly string[] = defaultSkeleton.names;

  /** Where the body stands: add it to the scene (at the reference space's origin) and the avatar to
   * it. It draws the body at the user's size once calibrated. */
  readonly root: THREE.Object3D;
  /** Called when synthesis fails; the body holds its last pose meanwhile. */
  onError: (error: Error) => void = (error) => console.error(error);
  /** Called when the model's new pose arrives: from the `update` that first draws it, with the pose it returns. */
  onPose: (pose: BodyPose) => void = () => {};
  /** @internal Every 30 Hz tracking frame as it is made (the demo's session recorder). */
  onTrackingFrame: (frame: TrackingFrame) => void = () => {};
  private live: LiveSession;
  private factor = 1;
  private arms: Omit<Calibration, 'scale'> = { armScale: 1, headHeight: null, span: null };
  private newest: LiveSample | null = null;  // as read, unscaled: calibration measures it
  private target: LiveSample['joints'] = [null, null, null];  // the newest reading as the model was given it: reach measures it
  private lastHead: JointSample | null = null;  // unscaled: the arms' shoulders where a reading has no head
  private drawn: PoseFrame | null = null;
  private drawnTime = 0;  // the reading time (ms) of the model's pose `drawn` was made from
  private told: PoseFrame | null = null;  // the model's pose onPose was last told of
  private shown: BodyPose | null = null;
  private disposed = false;

  private constructor(private readonly engine: Engine, private readonly view: BodyView, private readonly settings: () => LiveSettings,
    private readonly guard: PoseGuard, private readonly ownsEngine: boolean) {
    this.root = view.root;
    view.setScale(this.factor);
    this.live = this.startSession();
  }

  /** Loads the model into a worker of its own; rejects, saying why, when it cannot be loaded: a TypeError
   * for a bad option, else an Error that names the model's file, the runtime's, or the backend that cannot run. */
  static async create(options: FullBodyOptions): Promise<FullBody> {
    const files = modelFiles(options?.model);
    const backend = options.backend ?? 'auto';
    if (!BACKENDS.includes(backend)) throw new TypeError(`FullBody.create: backend must be one of ${BACKENDS.join(', ')}, got ${JSON.stringify(backend)}`);
    const feet = options.feet ?? 'locked';
    if (!FEET.includes(feet)) throw new TypeError(`FullBody.create: feet must be one of ${FEET.join(', ')}, got ${JSON.stringify(feet)}`);
    const runtime = runtimeFolder(options.runtime);
    const { onProgress } = options;
    if (onProgress !== undefined && typeof onProgress !== 'function') throw new TypeError(`FullBody.create: onProgress must be a function, got ${shown(onProgress)}`);
    const engine = new Engine();
    engine.onProgress = (file, loaded, total) => onProgress?.({ file, loaded, total });
    // An app that asks for WebGPU is told where it cannot run, not given WASM.
    const start = () => engine.start(backend, { [MODEL]: files }, runtime, backend !== 'webgpu');
    let ready: Ready;
    try {
      ready = await start();
    } catch (err) {
      engine.close();
      throw startFailure(err as Error, files);
    }
    const { steps, samples, mirror } = initialSampling(ready.defaultSampling, ready.backend, { steps: null, samples: null, mirror: null });
    const settings: LiveSettings = { model: MODEL, sampling: { steps, samples, mirror }, window: ready.window, smooth: true, reach: true,
      feet: feet === 'locked' };
    const view = new BodyView(new THREE.Group());
    view.mode = 'first-person';
    const body = new FullBody(engine, view, () => settings, new PoseGuard(), true);
    // A worker that dies is replaced; the body holds its last pose until the new one answers.
    engine.onLost = (reason) => {
      body.onError(new Error(`the inference worker stopped (${reason}); starting a new one`));
      start().catch((err: Error) => body.onError(new Error(`the inference worker could not be started again: ${err.message}`)));
    };
    return body;
  }

  /** @internal The demo page's live path: its engine (shared with playback), its body's view (the
   * mirror), its settings (the panel's) and its guard (which counts for the whole page). */
  static attach(engine: Engine, view: BodyView, settings: () => LiveSettings, guard: PoseGuard): FullBody {
    return new FullBody(engine, view, settings, guard, false);
  }

  /** A VRM avatar (0.x or 1.0: its bones from its humanoid map) or a GLB (Mixamo, Unreal mannequin or VRM
   * bone names) from a URL or a file; add its `root` to this body's `root`. Rejects, saying what is
   * wrong, when it cannot be used. */
  static async loadAvatar(source: string | Blob): Promise<GlbAvatar> {
    const name = typeof source === 'string' ? source : (source as File).name ?? 'the file';
    let file = source as Blob;
    if (typeof source === 'string') {
      const response = await fetch(source).catch((err: Error) => { throw new Error(`FullBody.loadAvatar: ${source}: ${err.message}`); });
      if (!response.ok) throw new Error(`FullBody.loadAvatar: ${source}: ${response.status} ${response.statusText || 'not found'}`);
      file = await response.blob();
    }
    // three's GLTFLoader and three-vrm are loaded with the first avatar file, not with the library.
    const { GlbAvatar } = await import('./avatar/GlbAvatar');
    try {
      return await GlbAvatar.load(file, defaultSkeleton);
    } catch (err) {
      throw new Error(`FullBody.loadAvatar: ${name} cannot be used as an avatar: ${(err as Error).message}`);
    }
  }

  /** Where the model runs: 'webgpu' or 'wasm' (after a WebGPU failure under 'auto', WASM). */
  get backend(): Backend {
    return this.engine.ready!.backend;
  }

  /** Why it runs there, and how: "WebGPU has no adapter here: using WASM (4 threads); diffusion: int8 weights". */
  get backendNote(): string {
    return this.engine.ready!.note;
  }

  /** The body at the latest `update` (or `updateFromXRFrame`); null until the model's first pose. */
  get pose(): BodyPose | null {
    return this.shown;
  }

  /** Which feet are held planted at the latest `update` (both false with `feet: 'free'`, and while
   * the model's description names no contact model: then the feet are only kept above the floor). */
  get feet(): PlantedFeet {
    return this.live.plantedFeet() ?? { left: false, right: false };
  }

  /** Tracking is multiplied by this before the model: the model's head height over the user's (1 until calibrated). */
  get scale(): number {
    return this.factor;
  }

  /** What the latest `calibrate` measured, and its scales. */
  get calibration(): Calibration {
    return { scale: this.factor, ...this.arms };
  }

  /** @internal The live path (the demo's HUD, markers and tests read it); a new one after calibration. */
  get session(): LiveSession {
    return this.live;
  }

  /**
   * One reading of WebXR's poses, at any rate: the viewer's and each hand's (its controller's grip, or
   * its tracked hand's wrist joint), in the reference space the scene is drawn in; carried to the
   * model's joints here. Throws a TypeError naming what is wrong with it, a RangeError for a time on
   * another clock than performance.now()'s (ms).
   */
  push(reading: TrackingReading): void {
    this.pushSample(checkReading(reading));
  }

  /** @internal A reading of the model's own joints (scripts/latency/page.js's scripted person), `time` in ms. */
  pushJoints(reading: JointReading): void {
    this.pushSample(checkJointReading(reading));
  }

  /** @internal A reading as the demo's own sources make it (unscaled, time in seconds). */
  pushSample(sample: LiveSample): void {
    this.checkOpen('push');
    this.newest = sample;
    this.lastHead = sample.joints[0] ?? this.lastHead;
    this.target = this.calibrated(sample.joints);
    this.live.push({ time: sample.time, joints: this.target });
  }

  /** Joints as read → as the model is given them: scaled by the height, then the hands by the arms. */
  private calibrated(joints: LiveSample['joints']): LiveSample['joints'] {
    const scaled = joints.map((j) => j && scaledJoint(j, this.factor)) as LiveSample['joints'];
    const head = scaled[0] ?? (this.lastHead && scaledJoint(this.lastHead, this.factor));
    return armScaled(scaled, head, this.arms.armScale, defaultSkeleton);
  }

  /**
   * Reads this XR frame's headset and controllers (or tracked hands' wrists), then `update`s the pose.
   * `referenceSpace` is the one the scene is drawn in (`renderer.xr.getReferenceSpace()`, 'local-floor'
   * so that the floor is at y = 0); `now` the frame's time (ms, on `performance.now()`'s clock).
   */
  updateFromXRFrame(frame: XRFrame, referenceSpace: XRReferenceSpace, now = performance.now()): BodyPose | null {
    if (!frame || !referenceSpace) throw new TypeError('FullBody.updateFromXRFrame needs the XR frame and its reference space (renderer.xr.getReferenceSpace())');
    this.push({ time: now, ...readXrPoses(frame, referenceSpace) });
    return this.update(now);
  }

  /** The pose to draw at `now` (ms, on `performance.now()`'s clock, as `push`'s times), into `pose`: once per display frame. */
  update(now = performance.now()): BodyPose | null {
    this.checkOpen('update');
    checkClock(now, 'FullBody.update: now');
    const made = this.live.pose(now);
    this.drawn = this.guard.pass(made);
    if (this.drawn && this.drawn === made) this.drawnTime = this.live.latestReadAt()!;  // held poses keep their time
    this.shown = this.drawn && this.bodyPose(this.drawn, now);
    const model = this.live.latestPose();
    if (this.shown && this.drawn === made && model !== this.told) {
      this.told = model;
      this.onPose(this.shown);
    }
    return this.shown;
  }

  /** Puts `pose` on `avatar` (which must be inside `root`); until there is a pose, leaves it as it is. */
  applyTo(avatar: Avatar): void {
    this.checkOpen('applyTo');
    if (typeof avatar?.setPose !== 'function') throw new TypeError('FullBody.applyTo needs an avatar: a Mannequin, or one from FullBody.loadAvatar');
    if (this.drawn) avatar.setPose(this.drawn.localRot, this.drawn.rootPos);
  }

  /**
   * Scales all tracking to the model's body, and `root` draws the body back at the user's size; for
   * `push` and `updateFromXRFrame` alike. Without `height`: measured, with the user standing straight,
   * from their head's height (the newest reading's) against the model's. With `height`: from the user's
   * standing height in metres, told by the app (nothing measured). With `pose: 'T'`, the user standing
   * in a T-pose (arms straight out level to the sides): their arm span (the newest reading's wrists)
   * against the model's also gives the arm scale, by which each hand's offset from its shoulder is
   * multiplied after the height's scale (without it the arm scale is 1). Returns the factor (the
   * height's); `calibration` says what was measured. Throws, and changes nothing, where it cannot: a
   * CalibrationError where the head is not tracked or not at a standing height, or the T-pose is not one
   * (a hand not tracked, not level with its shoulder, not out to the side, a span no person of that
   * height has), a TypeError or RangeError for a height that is not a number of metres or not a person's.
   */
  calibrate(options?: { height?: number; pose?: 'T' }): number {
    this.checkOpen('calibrate');
    if (options !== undefined && (options === null || typeof options !== 'object')) throw new TypeError(`FullBody.calibrate takes { height, pose } or nothing, got ${shown(options)}`);
    if (options?.pose !== undefined && options.pose !== 'T') throw new TypeError(`FullBody.calibrate: pose must be 'T' (arms out to the sides) or left out, got ${shown(options.pose)}`);
    let headHeight: number;
    if (options?.height !== undefined) {
      headHeight = headHeightOfStature(checkHeight(options.height));
    } else {
      const head = this.newest?.joints[0];
      if (!head?.pos.every(Number.isFinite)) throw new CalibrationError('the headset is not tracked; calibrate while it is');
      headHeight = head.pos[1];
    }
    const factor = calibrationScale(headHeight, defaultSkeleton);
    const arms = options?.pose === 'T' ? measureTPose(this.newest?.joints ?? [null, null, null], factor, defaultSkeleton) : null;
    this.factor = factor;
    this.arms = { armScale: arms?.armScale ?? 1, headHeight, span: arms?.span ?? null };
    if (this.newest) this.target = this.calibrated(this.newest.joints);
    this.view.setScale(this.factor);
    this.view.update();
    this.live = this.startSession();  // the scaled tracking jumps: the model's window starts afresh
    return this.factor;
  }

  /** Stops the model's worker (unless the demo's, which it shares); the body cannot be used afterwards. */
  dispose(): void {
    this.disposed = true;
    if (this.ownsEngine) this.engine.close();
  }

  /** The joints where `root` draws them (its matrix holds the calibration's 1 / scale, and the demo's mirror),
   * and the tracked ones' distances from the newest reading as the model was given it (at the user's size: model metres / scale). */
  private bodyPose(pose: PoseFrame, now: number): BodyPose {
    const at = new THREE.Vector3();
    const { globalPos } = defaultSkeleton.forwardKinematics(pose.localRot, pose.rootPos);
    const off = (k: number) => {
      const target = this.target[k];
      return target ? distance(globalPos[TRACKED[k]], target.pos) / this.factor : null;
    };
    return { rotations: pose.localRot, positions: globalPos.map((p) => at.set(...p).applyMatrix4(this.root.matrix).toArray()),
      time: this.drawnTime, latency: now - this.drawnTime, reach: { head: off(0), leftWrist: off(1), rightWrist: off(2) } };
  }

  private startSession(): LiveSession {
    const session = new LiveSession(this.engine, this.settings);
    session.onError = (message) => { if (!this.disposed) this.onError(new Error(message)); };
    session.onTrackingFrame = (frame) => this.onTrackingFrame(frame);
    return session;
  }

  private checkOpen(method: string): void {
    if (this.disposed) throw new Error(`FullBody.${method}: this body has been disposed`);
  }
}

/** The error `create` rejects with: named by the part that failed. */
function startFailure(err: Error, files: ModelFiles): Error {
  const part = err instanceof StartError ? err.part : 'model';
  if (part === 'backend') return new Error(`FullBody.create: backend 'webgpu' cannot run here: ${err.message} ('auto' or 'wasm' would run on WASM)`);
  if (part === 'runtime') return new Error(`FullBody.create: runtime: ${err.message}`);
  return new Error(`FullBody could not load the model ${files.onnx}: ${err.message}`);
}

/** The model and its description as absolute URLs (the worker would resolve relative ones against its own). */
function modelFiles(model: unknown): ModelFiles {
  const onnx = typeof model === 'string' && model ? new URL(model, document.baseURI) : null;
  if (!onnx?.pathname.endsWith('.onnx')) {
    throw new TypeError(`FullBody.create: model must be the URL of an .onnx file (its .json description beside it), got ${JSON.stringify(model)}`);
  }
  const json = new URL(onnx.href);
  json.pathname = json.pathname.replace(/\.onnx$/, '.json');
  return { onnx: onnx.href, json: json.href };
}

/** The runtime folder's URL, ending in '/' (onnxruntime appends file names to it); undefined: the engine's default (worker/runtime.ts). */
function runtimeFolder(runtime: unknown): string | undefined {
  if (runtime === undefined) return undefined;
  if (typeof runtime !== 'string' || !runtime) throw new TypeError(`FullBody.create: runtime must be the URL of onnxruntime-web's folder, got ${JSON.stringify(runtime)}`);
  const url = new URL(runtime, document.baseURI);
  if (!url.pathname.endsWith('/')) url.pathname += '/';
  return url.href;
}

const shown = (v: unknown) => (v !== null && typeof v === 'object' && 'length' in v ? `[${Array.from(v as ArrayLike<unknown>).join(', ')}]` : String(v));
const distance = (a: ArrayLike<number>, b: ArrayLike<number>) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

/** A time on performance.now()'s clock (ms), or a RangeError that says which clock it looks like: one
 * more than a second ahead of it, or behind it by more than a second and under a tenth of it (seconds).
 * A frame's time seconds late is still this clock's: a stalled page (software GL, a busy machine). */
function checkClock(time: number, what: string): void {
  const now = performance.now();
  if (time - now <= CLOCK_SLACK_MS && (now - time <= CLOCK_SLACK_MS || time >= now / 10)) return;
  const looks = Math.abs(time * 1000 - now) <= CLOCK_SLACK_MS ? ': seconds?' : time > 1e12 ? ': Date.now()?' : '';
  throw new RangeError(`${what} is ${time}, ${(Math.abs(time - now) / 1000).toFixed(1)} s ${time < now ? 'before' : 'after'} performance.now() (${now.toFixed(0)}); `
    + `times are milliseconds on performance.now()'s clock, as an XRFrame's and requestAnimationFrame's are${looks}`);
}

/** `n` finite numbers, or null. */
function finiteNumbers(v: unknown, n: number): number[] | null {
  const numbers = v !== null && typeof v === 'object' && (v as ArrayLike<unknown>).length === n ? Array.from(v as ArrayLike<unknown>) : [];
  return numbers.length === n && numbers.every(Number.isFinite) ? numbers as number[] : null;
}

/** A reading's time: finite, and on performance.now()'s clock; in seconds, as the live path takes it. */
function readingTime(reading: { time: unknown }): number {
  if (typeof reading.time !== 'number' || !Number.isFinite(reading.time)) throw new TypeError(`FullBody.push: time must be a finite number of milliseconds, got ${shown(reading.time)}`);
  checkClock(reading.time, 'FullBody.push: time');
  return reading.time / 1000;
}

/** `q` unless it is not a rotation's quaternion (4 finite numbers, not all 0). */
function checkQuat(q: number[] | null, key: string, got: unknown): Quat {
  if (!q || !(Math.hypot(...q) > 1e-9)) throw new TypeError(`FullBody.push: ${key} must be a quaternion [x, y, z, w] of 4 finite numbers, not all 0; got ${shown(got)}`);
  return q as Quat;
}

/** A user's height for `calibrate`: a finite number of metres, within a person's. */
function checkHeight(height: unknown): number {
  const [low, high] = PLAUSIBLE_STATURE_M;
  if (typeof height !== 'number' || !Number.isFinite(height)) throw new TypeError(`FullBody.calibrate: height must be a finite number of metres, got ${shown(height)}`);
  if (height < low || height > high) {
    throw new RangeError(`FullBody.calibrate: height must be the user's standing height in metres, from ${low} to ${high}; got ${height}${height > 100 ? ' (centimetres?)' : ''}`);
  }
  return height;
}

/** An XRRigidTransform's (or three.js's) `{ x, y, z }` and `{ x, y, z, w }`, checked, as plain numbers. */
function checkTransform(t: XrTransform | null | undefined, key: string, what: string): XrTransform | null {
  if (t === null) return null;
  if (typeof t !== 'object') throw new TypeError(`FullBody.push: ${key} is ${t === undefined ? 'missing' : shown(t)}; it must be ${what}, or null where it is not tracked`);
  const xyz = (p: unknown, keys: string) => (p !== null && typeof p === 'object' ? finiteNumbers([...keys].map((c) => (p as Record<string, unknown>)[c]), keys.length) : null);
  const p = xyz(t.position, 'xyz');
  if (!p) throw new TypeError(`FullBody.push: ${key}.position must be { x, y, z } of finite numbers (metres), got ${showObject(t.position)}`);
  const [x, y, z, w] = checkQuat(xyz(t.orientation, 'xyzw'), `${key}.orientation`, showObject(t.orientation));
  return { position: { x: p[0], y: p[1], z: p[2] }, orientation: { x, y, z, w } };
}

const showObject = (v: unknown) => (v !== null && typeof v === 'object' ? JSON.stringify(v, (_k, x) => (typeof x === 'number' && !Number.isFinite(x) ? String(x) : x)) : String(v));

function checkHand(hand: XrHand | null | undefined, key: string): XrHand | null {
  const what = `{ grip } (the controller's grip pose) or { wrist } (the tracked hand's wrist joint's)`;
  if (hand === null) return null;
  if (typeof hand !== 'object' || ('grip' in hand) === ('wrist' in hand)) {
    throw new TypeError(`FullBody.push: ${key} is ${hand === undefined ? 'missing' : showObject(hand)}; it must be ${what}, or null where it is not tracked`);
  }
  return 'grip' in hand ? { grip: checkTransform(hand.grip, `${key}.grip`, 'a pose { position, orientation }')! }
    : { wrist: checkTransform(hand.wrist, `${key}.wrist`, 'a pose { position, orientation }')! };
}

function checkReading(reading: TrackingReading): LiveSample {
  if (reading === null || typeof reading !== 'object') throw new TypeError(`FullBody.push: a reading is { time, viewer, left, right }, got ${shown(reading)}`);
  const time = readingTime(reading);
  const poses: XrPoses = { viewer: checkTransform(reading.viewer, 'viewer', 'the viewer pose\'s transform { position, orientation }'),
    left: checkHand(reading.left, 'left'), right: checkHand(reading.right, 'right') };
  return { time, joints: jointsFromXr(poses, 1) };
}

function checkJoint(joint: TrackedJoint | null | undefined, key: string): JointSample | null {
  if (joint === null) return null;
  if (typeof joint !== 'object') throw new TypeError(`FullBody.push: ${key} is ${joint === undefined ? 'missing' : shown(joint)}; it must be { position, rotation }, or null where it is not tracked`);
  const pos = finiteNumbers(joint.position, 3);
  if (!pos) throw new TypeError(`FullBody.push: ${key}.position must be 3 finite numbers (metres), got ${shown(joint.position)}`);
  return { rot: quatToMatrix(checkQuat(finiteNumbers(joint.rotation, 4), `${key}.rotation`, joint.rotation)), pos: pos as Vec3 };
}

function checkJointReading(reading: JointReading): LiveSample {
  if (reading === null || typeof reading !== 'object') throw new TypeError(`FullBody.push: a reading is { time, head, leftWrist, rightWrist }, got ${shown(reading)}`);
  return { time: readingTime(reading), joints: JOINT_KEYS.map((key) => checkJoint(reading[key], key)) as LiveSample['joints'] };
}
