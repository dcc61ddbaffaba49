/** The page's side of the inference worker: requests as promises, and the worker's progress. */
import type { TrackingFrame } from '../kinematics/features';
import type { PoseFrame } from '../model/synthesis';
import { type Backend, type ModelFiles, type ModelName, type Reply, type Request, type Sampling, type Timing, packTracking, unpackPoses } from '../worker/protocol';

export type Ready = Extract<Reply, { type: 'ready' }>;

export class Engine {
  private worker: Worker | null = null;
  private nextId = 1;
  private readonly pending = new Map<number, { resolve: (r: { poses: PoseFrame[]; timing: Timing }) => void; reject: (e: Error) => void }>();
  onProgress: (file: string, loaded: number, total: number) => void = () => {};

  /** (Re)starts the worker and loads the models on the backend asked for. */
  start(backend: Backend | 'auto', models: Record<ModelName, ModelFiles>): Promise<Ready> {
    this.worker?.terminate();
    for (const p of this.pending.values()) p.reject(new Error('the worker was restarted'));
    this.pending.clear();
    const worker = new Worker(new URL('../worker/inference.worker.ts', import.meta.url), { type: 'module' });
    this.worker = worker;
    return new Promise((resolve, reject) => {
      worker.onerror = (e) => reject(new Error(`the inference worker failed to start: ${e.message}`));
      worker.onmessage = (event: MessageEvent<Reply>) => {
        const msg = event.data;
        if (msg.type === 'progress') this.onProgress(msg.file, msg.loaded, msg.total);
        else if (msg.type === 'ready') resolve(msg);
        else if (msg.type === 'result') {
          this.pending.get(msg.id)?.resolve({ poses: unpackPoses(msg.poses, msg.frames), timing: msg.timing });
          this.pending.delete(msg.id);
        } else if (msg.type === 'error') {
          if (msg.id === undefined) reject(new Error(msg.message));
          else {
            this.pending.get(msg.id)?.reject(new Error(msg.message));
            this.pending.delete(msg.id);
          }
        }
      };
      worker.postMessage({ type: 'init', backend, models, baseUrl: document.baseURI } satisfies Request);
    });
  }

  /** The whole recording's poses; with `reach`, the head and wrists put at their tracking. */
  offline(model: ModelName, sampling: Sampling, tracking: TrackingFrame[], reach: boolean) {
    return this.request({ type: 'offline', id: 0, model, sampling, tracking: packTracking(tracking), frames: tracking.length, reach });
  }

  /** The newest frame's pose (number `newest` of its stream) from the window of tracking ending there (causal), 1€-filtered if `smooth`. */
  online(model: ModelName, sampling: Sampling, recent: TrackingFrame[], newest: number, smooth: boolean, reach: boolean) {
    return this.request({ type: 'online', id: 0, model, sampling, tracking: packTracking(recent), frames: recent.length, newest, smooth, reach });
  }

  private request(req: Extract<Request, { id: number }>): Promise<{ poses: PoseFrame[]; timing: Timing }> {
    if (!this.worker) return Promise.reject(new Error('no model is loaded'));
    const id = this.nextId++;
    return new Promise((resolve, reject) => {
      this.pending.set(id, { resolve, reject });
      this.worker!.postMessage({ ...req, id } satisfies Request, [req.tracking.buffer]);
    });
  }
}
