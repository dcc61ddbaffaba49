/**
 * DDIM sampling over the exported denoiser, the TypeScript twin of
 * GaussianDiffusion.ddim_sample (export/bodiffusion/model/diffusion.py): respaced timesteps, η, the
 * ᾱ schedule, what the network predicts (ε, x̂0 or EDM's F), the motion's standardisation and the x̂0 clip
 * from the model's JSON sidecar. The loop runs on standardised motion and returns raw 6D.
 * tests/fixtures/sampler.json holds the Python sampler's output for the same noise.
 */
export const POSE_DIM = 132;
const CHANNELS_PER_JOINT = 12;

export interface Schedule {
  num_timesteps: number;
  alphas_cumprod: number[];
  /** Per 6D channel (132): the training motion's mean and standard deviation. */
  data_mean: number[];
  data_std: number[];
  /** Each x̂0 is clipped to ± this many deviations (an ε-model's); null: not clipped (an x̂0-model's). */
  clip_x0_deviations: number | null;
  /** What the network's first 6 channels per joint are: the noise ε (the paper's), x̂0 itself, or EDM's F
   * (x̂0 = √ᾱ·x_t + √(1−ᾱ)·F). Absent: ε. */
  prediction?: Prediction;
}

export const PREDICTIONS = ['epsilon', 'x0', 'edm'] as const;
export type Prediction = (typeof PREDICTIONS)[number];

/** The denoiser: x_t (B·W·132), timestep (B), cond (B·W·54) → output (B·W·22·12). */
export type Denoiser = (xT: Float32Array, timestep: Float32Array, cond: Float32Array, batch: number) => Promise<Float32Array>;

/** `steps` timesteps spread evenly over [0, total), ascending, halves rounded up. */
export function ddimTimesteps(steps: number, total: number): number[] {
  if (!Number.isInteger(steps) || steps < 1 || steps > total) throw new Error(`DDIM steps must be 1 … ${total}, got ${steps}`);
  const out: number[] = [];
  for (let i = 0; i < steps; i++) {
    // One step is the top one: sampling starts from pure noise, which only t = total − 1 describes.
    const t = Math.floor((steps === 1 ? total - 1 : (i * (total - 1)) / (steps - 1)) + 0.5);
    if (out[out.length - 1] !== t) out.push(t);
  }
  return out;
}

export interface SampleOptions {
  steps: number;
  eta?: number;
  /** x_T, B·W·132 standard normal values. */
  noise: Float32Array;
  /** Fresh noise of step k (needed when η > 0). */
  stepNoise?: (k: number) => Float32Array;
}

export async function ddimSample(denoise: Denoiser, schedule: Schedule, cond: Float32Array, batch: number,
  opts: SampleOptions): Promise<Float32Array> {
  const eta = opts.eta ?? 0;
  const ac = schedule.alphas_cumprod;
  const ts = ddimTimesteps(opts.steps, schedule.num_timesteps).reverse();
  const { data_mean: mean, data_std: std } = schedule;
  const clip = schedule.clip_x0_deviations ?? Infinity;
  const prediction = schedule.prediction ?? 'epsilon';
  // x̂0 of a channel at x from the network's output there (diffusion.py's predicted_x0): ε, x̂0 itself, or EDM's F.
  const x0Of = (pred: number, x: number, aT: number) => (prediction === 'x0' ? pred
    : prediction === 'edm' ? Math.sqrt(aT) * x + Math.sqrt(1 - aT) * pred : (x - Math.sqrt(1 - aT) * pred) / Math.sqrt(aT));
  let x = Float32Array.from(opts.noise);
  const frames = x.length / POSE_DIM;
  for (let k = 0; k < ts.length; k++) {
    const t = ts[k];
    const aT = ac[t];
    const aPrev = k + 1 < ts.length ? ac[ts[k + 1]] : 1.0;
    const out = await denoise(x, new Float32Array(batch).fill(t), cond, batch);
    const sigma = eta * Math.sqrt((1 - aPrev) / (1 - aT)) * Math.sqrt(1 - aT / aPrev);
    const z = sigma > 0 ? opts.stepNoise?.(k) : undefined;
    if (sigma > 0 && !z) throw new Error('η > 0 needs fresh noise for every step');
    const dirScale = Math.sqrt(Math.max(1 - aPrev - sigma * sigma, 0));
    const next = new Float32Array(x.length);
    for (let f = 0; f < frames; f++) {
      for (let c = 0; c < POSE_DIM; c++) {
        const i = f * POSE_DIM + c;
        // ε (or x̂0) of joint j, channel c: the first 6 of that joint's 12 output channels.
        const pred = out[f * 22 * CHANNELS_PER_JOINT + Math.floor(c / 6) * CHANNELS_PER_JOINT + (c % 6)];
        const x0 = Math.min(clip, Math.max(-clip, x0Of(pred, x[i], aT)));
        const epsClipped = (x[i] - Math.sqrt(aT) * x0) / Math.sqrt(1 - aT);
        next[i] = Math.sqrt(aPrev) * x0 + dirScale * epsClipped + (z ? sigma * z[i] : 0);
      }
    }
    x = next;
  }
  for (let i = 0; i < x.length; i++) x[i] = x[i] * std[i % POSE_DIM] + mean[i % POSE_DIM];
  return x;
}
