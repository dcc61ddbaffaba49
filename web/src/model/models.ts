/**
 * The two shipped models behind MotionModel: the diffusion denoiser sampled with DDIM, and the
 * regression baseline. Both read their window, rate and schedule from the JSON sidecar.
 */
import type { InferenceSession, Tensor } from 'onnxruntime-web';
import { ddimSample, POSE_DIM, type Schedule } from './ddim';
import { onnxDenoiser } from './onnxDenoiser';
import type { MotionModel } from './synthesis';

type TensorCtor = new (type: 'float32', data: Float32Array, dims: readonly number[]) => Tensor;

export interface Sidecar {
  format: number;
  kind: 'diffusion' | 'regression';
  window: number;
  fps: number;
  parameters: number;
  model: Record<string, number>;
  diffusion?: Schedule & { default_steps: number; eta: number };
  skeleton: { fingerprint: string; offsets: number[][] };
}

export const SIDECAR_FORMAT = 1;

export function checkSidecar(value: unknown): Sidecar {
  const s = value as Sidecar;
  if (typeof s !== 'object' || s === null || s.format !== SIDECAR_FORMAT) throw new Error(`model description: format ${JSON.stringify(s?.format)}, expected ${SIDECAR_FORMAT}`);
  if (s.kind !== 'diffusion' && s.kind !== 'regression') throw new Error(`model description: unknown kind ${JSON.stringify(s.kind)}`);
  if (!(s.window > 1) || !(s.fps > 0)) throw new Error('model description: window and fps must be positive');
  if (s.kind === 'diffusion') {
    const d = s.diffusion;
    if (!d || d.alphas_cumprod?.length !== d.num_timesteps) throw new Error('model description: the noise schedule is incomplete');
    if (d.data_mean?.length !== POSE_DIM || d.data_std?.length !== POSE_DIM || !d.data_std.every((v) => v > 0))
      throw new Error(`model description: the motion standardisation needs ${POSE_DIM} means and ${POSE_DIM} positive deviations`);
    if (!(d.clip_x0_deviations > 0)) throw new Error('model description: the x̂0 clip must be a positive number of deviations');
  }
  return s;
}

/** Standard normal numbers from a seeded generator (mulberry32 + Box–Muller). */
export function gaussian(seed: number): (n: number) => Float32Array {
  let a = seed >>> 0;
  const uniform = () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
  return (n) => {
    const out = new Float32Array(n);
    for (let i = 0; i < n; i += 2) {
      const r = Math.sqrt(-2 * Math.log(1 - uniform()));
      const th = 2 * Math.PI * uniform();
      out[i] = r * Math.cos(th);
      if (i + 1 < n) out[i + 1] = r * Math.sin(th);
    }
    return out;
  };
}

export class DiffusionModel implements MotionModel {
  readonly window: number;
  readonly fps: number;
  steps: number;
  eta: number;
  private noise: (n: number) => Float32Array;
  private seed: number;

  constructor(private readonly session: InferenceSession, private readonly TensorClass: TensorCtor,
    private readonly sidecar: Sidecar, seed = 0) {
    this.window = sidecar.window;
    this.fps = sidecar.fps;
    this.steps = sidecar.diffusion!.default_steps;
    this.eta = sidecar.diffusion!.eta;
    this.seed = seed;
    this.noise = gaussian(seed);
  }

  /** Restarts the noise sequence: the same seed and inputs give the same motion. */
  reseed(seed: number): void {
    this.seed = seed;
    this.noise = gaussian(seed);
  }

  predict(cond: Float32Array, batch: number, sameNoise = false): Promise<Float32Array> {
    const one = this.window * POSE_DIM;
    // The same noise for every window: the seed's first draws, whatever came before.
    const shared = sameNoise ? gaussian(this.seed) : null;
    const draw = () => {
      if (!shared) return this.noise(batch * one);
      const z = shared(one);
      const tiled = new Float32Array(batch * one);
      for (let b = 0; b < batch; b++) tiled.set(z, b * one);
      return tiled;
    };
    return ddimSample(onnxDenoiser(this.session, this.TensorClass, this.window), this.sidecar.diffusion!, cond, batch,
      { steps: this.steps, eta: this.eta, noise: draw(), stepNoise: draw });
  }
}

export class RegressionModel implements MotionModel {
  readonly window: number;
  readonly fps: number;

  constructor(private readonly session: InferenceSession, private readonly TensorClass: TensorCtor, sidecar: Sidecar) {
    this.window = sidecar.window;
    this.fps = sidecar.fps;
  }

  async predict(cond: Float32Array, batch: number): Promise<Float32Array> {
    const out = await this.session.run({ cond: new this.TensorClass('float32', cond, [batch, this.window, 54]) });
    return out.motion.data as Float32Array;
  }
}
