/**
 * The page's side of the inference worker: requests as promises, and the worker's progress. A
 * worker that falls silent (it posts 'alive' every second, however busy) or fails is taken for
 * dead: its requests are rejected and `onLost` says why, so that the page can start a new one.
 */
import type { TrackingFrame } from './kinematics/features';
import type { Contact, PoseFrame } from './model/synthesis';
import { ALIVE_EVERY_MS, type Backend, type ModelFiles, type ModelName, type Reply, type Request, type Runtime, type Sampling, StartError,
  type Timing, packTracking, unpackContacts, unpackPoses } from './worker/protocol';
import { defaultRuntime } from './worker/runtime';

export type Ready = Extract<Reply, { type: 'ready' }>;

/** What the requests pending on a worker that died are rejected with: `onLost` has said so already. */
export class WorkerLostError extends Error {}

/** A request's poses, each pose's foot-contact probabilities (null: the model has no contact model), and the timings. */
export interface Synthesised { poses: PoseFrame[]; contacts: Contact[] | null; timing: Timing }

const SILENT_MS = 10 * ALIVE_EVERY_MS;

export class Engine {
  private worker: Worker | null = null;
  private nextId = 1;
  private readonly pending = new Map<number, { resolve: (r: Synthesised) => void; reject: (e: Error) => void }>();
  private lastHeard = 0;
  private watchdog: ReturnType<typeof setInterval> | undefined;
  private failStart: ((e: Error) => void) | null = null;
  onProgress: (file: string, loaded: number, total: number) => void = () => {};
  /** What the latest start that succeeded said: the backend the model runs on, and why that one. */
  ready: Ready | null = null;
  /** The worker died after it was started (not on `start` or `close`). */
  onLost: (reason: string) => void = () => {};

  /** (Re)starts the worker and loads the models on the backend asked for (with `fallback`, WASM where WebGPU
   * cannot run); the worker finds onnxruntime's runtime files at `runtime` (by default the site's ort/, or the
   * library's own: worker/runtime.ts). A failed start rejects with a StartError that says which part failed. */
  start(backend: Backend | 'auto', models: Partial<Record<ModelName, ModelFiles>>, runtime: Runtime = defaultRuntime(), fallback = true): Promise<Ready> {
    this.stop(new Error('the worker was restarted'));
    const worker = new Worker(new URL('./worker/inference.worker.ts', import.meta.url), { type: 'module' });
    this.worker = worker;
    this.lastHeard = performance.now();
    this.watchdog = setInterval(() => {
      if (performance.now() - this.lastHeard > SILENT_MS) this.lose(`it has not answered for ${SILENT_MS / 1000} s`);
    }, ALIVE_EVERY_MS);
    return new Promise((resolve, reject) => {
      this.failStart = reject;
      worker.onerror = (e) => this.lose(`it failed: ${e.message || 'its script did not load'}`);
      worker.onmessage = (event: MessageEvent<Reply>) => {
        this.lastHeard = performance.now();
        const msg = event.data;
        if (msg.type === 'progress') this.onProgress(msg.file, msg.loaded, msg.total);
        else if (msg.type === 'ready') {
          this.failStart = null;
          this.ready = msg;
          resolve(msg);
        } else if (msg.type === 'result') {
          this.pending.get(msg.id)?.resolve({ poses: unpackPoses(msg.poses, msg.frames),
            contacts: msg.contacts && unpackContacts(msg.contacts, msg.frames), timing: msg.timing });
          this.pending.delete(msg.id);
        } else if (msg.type === 'error') {
          if (msg.id === undefined) {  // the start failed: a later death is news again
            this.failStart = null;
            reject(new StartError(msg.message, msg.part ?? 'model'));
          } else {
            this.pending.get(msg.id)?.reject(new Error(msg.message));
            this.pending.delete(msg.id);
          }
        }
      };
      worker.postMessage({ type: 'init', backend, models, runtime, fallback } satisfies Request);
    });
  }

  /** The whole recording's poses; with `reach`, the head and wrists put at their tracking; each frame's contacts from the causal window ending there. */
  offline(model: ModelName, sampling: Sampling, tracking: TrackingFrame[], reach: boolean) {
    return this.request({ type: 'offline', id: 0, model, sampling, tracking: packTracking(tracking), frames: tracking.length, reach });
  }

  /** The newest frame's pose (number `newest` of its stream) from the window of tracking ending there (causal), 1€-filtered if
   * `smooth`; with `contacts`, that frame's contact estimates. */
  online(model: ModelName, sampling: Sampling, recent: TrackingFrame[], newest: number, smooth: boolean, reach: boolean, contacts: boolean) {
    return this.request({ type: 'online', id: 0, model, sampling, tracking: packTracking(recent), frames: recent.length, newest, smooth, reach, contacts });
  }

  /** Each of `sampling.samples` samples' pose of the newest frame at `sampling.steps` (the spread view's): no 1€ filter, no IK. */
  samples(model: ModelName, sampling: Sampling, recent: TrackingFrame[], newest: number) {
    return this.request({ type: 'samples', id: 0, model, sampling, tracking: packTracking(recent), frames: recent.length, newest });
  }

  /** Stops the worker for good: its requests are rejected, nothing is said. */
  close(): void {
    this.stop(new Error('the engine was closed'));
  }

  /** Kills the worker without a word, as a crash would (the soak and the tests check what follows). */
  crashWorker(): void {
    this.worker?.terminate();
  }

  private request(req: Extract<Request, { id: number }>): Promise<Synthesised> {
    if (!this.worker) return Promise.reject(new Error('no model is loaded'));
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker!.postMessage({ ...req, id } satisfies Request, [req.tracking.buffer]);
    });
  }

  private lose(reason: string): void {
    const starting = this.failStart;
    this.stop(new WorkerLostError(`the inference worker stopped: ${reason}`));
    if (starting) starting(new Error(`the inference worker stopped while loading: ${reason}`));
    else this.onLost(reason);
  }

  private stop(error: Error): void {
    clearInterval(this.watchdog);
    this.worker?.terminate();
    this.worker = null;
    this.failStart = null;
    for (const p of this.pending.values()) p.reject(error);
    this.pending.clear();
  }
}
