/**
 * The library in one class: a whole body, legs included, from the three points a VR headset tracks
 * (head and both hands), for an app's own three.js scene. Readings (WebXR frames, or any other
 * source) go through the demo's live path (LiveSession: resampled to the model's 30 Hz, the causal
 * model in a worker, the newest pose eased in, its head and wrists put at the newest reading by IK,
 * its feet held where they were planted and above the floor by IK on the legs), and a pose that is
 * not finite is never given out (PoseGuard): the last good one is held.
 */
import * as THREE from 'three';
import { Engine, type Ready } from './app/Engine';
import type { GlbAvatar } from './avatar/GlbAvatar';
import type { TrackingFrame } from './kinematics/features';
import { type Mat3, type Quat, quatToMatrix, type Vec3 } from './kinematics/rotations';
import { defaultSkeleton } from './kinematics/skeleton';
import { LiveSession, type LiveSettings, type PlantedFeet } from './live/LiveSession';
import type { JointSample, LiveSample } from './live/TrackingResampler';
import { initialSampling } from './model/pageSampling';
import { PoseGuard } from './model/poseGuard';
import type { PoseFrame } from './model/synthesis';
import type { Backend, ModelFiles, ModelName } from './worker/protocol';
import { BodyView } from './xr/BodyView';
import { CalibrationError, calibrationScale } from './xr/calibration';
import { readXrFrame } from './xr/readXrFrame';
import { scaledJoint } from './xr/xrPoses';

export interface FullBodyOptions {
  /** URL of the ONNX model; its description is the `.json` of the same name beside it. */
  model: string;
  /** Where the model runs: 'auto' (the default) takes WebGPU on a real GPU and WASM elsewhere. */
  backend?: Backend | 'auto';
  /** URL of a folder with onnxruntime-web's `ort-wasm-simd-threaded.asyncify.mjs` and `.wasm`: by
   * default the package's own (its `ort/`, which a bundler copies with the library). */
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

/** A tracked joint in the reference space: metres, +Y up, the floor at y = 0. */
export interface TrackedJoint {
  position: Vec3;
  /** A quaternion [x, y, z, w]. */
  rotation: Quat;
}

/**
 * One reading of the model's tracked joints: its head joint (10 cm below and 7 cm behind the eyes,
 * facing +Z) and its wrists (in the T-pose's axes: fingers along the arm, back of the hand up);
 * `updateFromXRFrame` carries headset and controllers there. A joint that is not tracked is null:
 * it is held, and after half a second eased to a hanging arm.
 */
export interface TrackingReading {
  /** Seconds, on a clock that only goes forward; a reading no later than the one before is ignored. */
  time: number;
  head: TrackedJoint | null;
  leftWrist: TrackedJoint | null;
  rightWrist: TrackedJoint | null;
}

/** The body at one display frame: 22 joints, in the order of `FullBody.joints`. */
export interface BodyPose {
  /** Each joint's rotation relative to its parent's (the pelvis's: the room's), 3 × 3 row-major. */
  rotations: Mat3[];
  /** Each joint's position where `root` draws it (metres, in the space `root` is in). */
  positions: Vec3[];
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

export class FullBody {
  /** The 22 joints' names, in the order of `pose`'s lists. */
  static readonly joints: readonly string[] = defaultSkeleton.names;

  /** Where the body stands: add it to the scene (at the reference space's origin) and the avatar to
   * it. It draws the body at the user's size once calibrated. */
  readonly root: THREE.Object3D;
  /** Called when synthesis fails; the body holds its last pose meanwhile. */
  onError: (error: Error) => void = (error) => console.error(error);
  /** @internal Every 30 Hz tracking frame as it is made (the demo's session recorder). */
  onTrackingFrame: (frame: TrackingFrame) => void = () => {};
  private live: LiveSession;
  private factor = 1;
  private newest: LiveSample | null = null;  // as read, unscaled: calibration measures it
  private drawn: PoseFrame | null = null;
  private shown: BodyPose | null = null;
  private disposed = false;

  private constructor(private readonly engine: Engine, private readonly view: BodyView, private readonly settings: () => LiveSettings,
    private readonly guard: PoseGuard, private readonly ownsEngine: boolean) {
    this.root = view.root;
    view.setScale(this.factor);
    this.live = this.startSession();
  }

  /** Loads the model into a worker of its own; rejects, saying why, when it cannot be loaded. */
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
    const start = () => engine.start(backend, { [MODEL]: files }, runtime);
    let ready: Ready;
    try {
      ready = await start();
    } catch (err) {
      engine.close();
      throw new Error(`FullBody could not load the model ${files.onnx}: ${(err as Error).message}`);
    }
    const { steps, samples } = initialSampling(ready.defaultSampling, ready.backend, { steps: null, samples: null });
    const settings: LiveSettings = { model: MODEL, sampling: { steps, samples }, window: ready.window, smooth: true, reach: true,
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

  /** @internal The live path (the demo's HUD, markers and tests read it); a new one after calibration. */
  get session(): LiveSession {
    return this.live;
  }

  /** One reading of the head and wrists, at any rate; throws a TypeError naming what is wrong with it. */
  push(reading: TrackingReading): void {
    this.pushSample(checkReading(reading));
  }

  /** @internal A reading as the demo's own sources make it (unscaled). */
  pushSample(sample: LiveSample): void {
    this.checkOpen('push');
    this.newest = sample;
    this.live.push({ time: sample.time, joints: sample.joints.map((j) => j && scaledJoint(j, this.factor)) as LiveSample['joints'] });
  }

  /**
   * Reads this XR frame's headset and controllers (or tracked hands' wrists), then `update`s the pose.
   * `referenceSpace` is the one the scene is drawn in (`renderer.xr.getReferenceSpace()`, 'local-floor'
   * so that the floor is at y = 0); `now` the frame's time (ms, on `performance.now()`'s clock).
   */
  updateFromXRFrame(frame: XRFrame, referenceSpace: XRReferenceSpace, now = performance.now()): BodyPose | null {
    if (!frame || !referenceSpace) throw new TypeError('FullBody.updateFromXRFrame needs the XR frame and its reference space (renderer.xr.getReferenceSpace())');
    this.pushSample({ time: now / 1000, joints: readXrFrame(frame, referenceSpace, 1) });
    return this.update(now);
  }

  /** The pose to draw at `now` (ms, on `performance.now()`'s clock), into `pose`: once per display frame. */
  update(now = performance.now()): BodyPose | null {
    this.checkOpen('update');
    this.drawn = this.guard.pass(this.live.pose(now));
    this.shown = this.drawn && this.bodyPose(this.drawn);
    return this.shown;
  }

  /** Puts `pose` on `avatar` (which must be inside `root`); until there is a pose, leaves it as it is. */
  applyTo(avatar: Avatar): void {
    this.checkOpen('applyTo');
    if (typeof avatar?.setPose !== 'function') throw new TypeError('FullBody.applyTo needs an avatar: a Mannequin, or one from FullBody.loadAvatar');
    if (this.drawn) avatar.setPose(this.drawn.localRot, this.drawn.rootPos);
  }

  /**
   * With the user standing straight: their head's height against the model's scales all tracking to
   * the model's body, and `root` draws the body back at the user's size. Returns the factor; throws a
   * CalibrationError, and changes nothing, where the head is not tracked or not at a standing height.
   */
  calibrate(): number {
    this.checkOpen('calibrate');
    const head = this.newest?.joints[0];
    if (!head?.pos.every(Number.isFinite)) throw new CalibrationError('the headset is not tracked; calibrate while it is');
    this.factor = calibrationScale(head.pos[1], defaultSkeleton);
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

  /** The joints where `root` draws them (its matrix holds the calibration's 1 / scale, and the demo's mirror). */
  private bodyPose(pose: PoseFrame): BodyPose {
    const at = new THREE.Vector3();
    const { globalPos } = defaultSkeleton.forwardKinematics(pose.localRot, pose.rootPos);
    return { rotations: pose.localRot, positions: globalPos.map((p) => at.set(...p).applyMatrix4(this.root.matrix).toArray()) };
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

/** `n` finite numbers, or null. */
function finiteNumbers(v: unknown, n: number): number[] | null {
  const numbers = v !== null && typeof v === 'object' && (v as ArrayLike<unknown>).length === n ? Array.from(v as ArrayLike<unknown>) : [];
  return numbers.length === n && numbers.every(Number.isFinite) ? numbers as number[] : null;
}

function checkJoint(joint: TrackedJoint | null | undefined, key: string): JointSample | null {
  if (joint === null) return null;
  if (typeof joint !== 'object') throw new TypeError(`FullBody.push: ${key} is ${joint === undefined ? 'missing' : shown(joint)}; it must be { position, rotation }, or null where it is not tracked`);
  const pos = finiteNumbers(joint.position, 3);
  if (!pos) throw new TypeError(`FullBody.push: ${key}.position must be 3 finite numbers (metres), got ${shown(joint.position)}`);
  const rot = finiteNumbers(joint.rotation, 4);
  if (!rot || !(Math.hypot(...rot) > 1e-9)) {
    throw new TypeError(`FullBody.push: ${key}.rotation must be a quaternion [x, y, z, w] of 4 finite numbers, not all 0; got ${shown(joint.rotation)}`);
  }
  return { rot: quatToMatrix(rot), pos: pos as Vec3 };
}

function checkReading(reading: TrackingReading): LiveSample {
  if (reading === null || typeof reading !== 'object') throw new TypeError(`FullBody.push: a reading is { time, head, leftWrist, rightWrist }, got ${shown(reading)}`);
  if (!Number.isFinite(reading.time)) throw new TypeError(`FullBody.push: time must be a finite number of seconds, got ${shown(reading.time)}`);
  return { time: reading.time, joints: JOINT_KEYS.map((key) => checkJoint(reading[key], key)) as LiveSample['joints'] };
}
