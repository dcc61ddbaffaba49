/**
 * The two shipped models behind MotionModel: the diffusion denoiser sampled with DDIM, and the
 * regression baseline. Both read their window, rate and schedule from the JSON sidecar. Beside
 * them the foot-contact estimator the foot stage plants feet with (ContactModel), which a body
 * model's sidecar names.
 */
import type { InferenceSession, Tensor } from 'onnxruntime-web';
import { CONDITION_DIM } from '../kinematics/features';
import type { Backend } from '../worker/protocol';
import { ddimSample, POSE_DIM, PREDICTIONS, type Schedule } from './ddim';
import { frameNoise } from './frameNoise';
import { onnxDenoiser } from './onnxDenoiser';
import type { ContactEstimator, MotionModel } from './synthesis';

type TensorCtor = new (type: 'float32', data: Float32Array, dims: readonly number[]) => Tensor;

/** A file beside the sidecar and its size in bytes. */
export interface SidecarFile { name: string; bytes: number }

export interface Sidecar {
  format: number;
  /** The exported graph is `<name>.onnx`. */
  name?: string;
  kind: 'diffusion' | 'regression';
  window: number;
  fps: number;
  parameters: number;
  model: Record<string, number>;
  /** `fixed_noise`: the model reads its noise, so every window starts from the same draw (inference.py's
   * FIXED_NOISE; synthesis.ts numbers the frames); absent: each frame its own. */
  /** `default_mirror`: the page runs the models mirror-averaged (MirrorAveraged.ts) unless asked otherwise. */
  diffusion?: Schedule & { default_steps: number; default_samples?: number; default_mirror?: boolean; eta: number; fixed_noise?: boolean };
  skeleton: { fingerprint: string; offsets: number[][] };
  /** The file (beside this one) to load on WASM instead: int8 weights (export/bodiffusion/browser/quantize.py). */
  wasm_variant?: string;
  /** The foot-contact estimator (beside this file, its description the .json of the same name); none: the foot stage does the floor only. */
  contact_model?: string;
  /** Every file beside it that the worker loads on each backend, in order (export_onnx.py's write_sidecar): `filesOn`'s. */
  files?: Record<Backend, SidecarFile[]>;
}

const BACKENDS: Backend[] = ['webgpu', 'wasm'];

/** The files beside the sidecar that the worker loads on `backend`: the graph (on WASM the int8
 * `wasm_variant`), then the contact model's sidecar and graph. */
export function filesOn(s: Sidecar, backend: Backend): string[] {
  const graph = backend === 'wasm' && s.wasm_variant ? s.wasm_variant : `${s.name}.onnx`;
  return s.contact_model ? [graph, s.contact_model.replace(/\.onnx$/, '.json'), s.contact_model] : [graph];
}

/** Windows a graph of this model runs per call offline: 16, but one for its dynamically quantised
 * `wasm_variant`, which scales its activations over the whole input, so that a window batched with
 * others would come out differently from the same window live (one a call; inference.py's load_predictor
 * runs it so too). `graph`: the file's name or URL. */
export function windowsPerCall(s: Sidecar, graph: string): number {
  return s.wasm_variant !== undefined && graph.split(/[/?#]/).includes(s.wasm_variant) ? 1 : 16;
}

/** The foot-contact estimator's description (export/bodiffusion/browser/export_onnx.py, export_contact). */
export interface ContactSidecar {
  format: number;
  kind: 'contact';
  window: number;
  fps: number;
  condition_dim: number;
  output: { name: string; joints: string[] };
}

/** The joints whose contact the estimator gives, in its output's order (the foot stage reads them so). */
export const CONTACT_JOINTS = ['left_ankle', 'right_ankle', 'left_foot', 'right_foot'];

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
    if (!(d.clip_x0_deviations === null || d.clip_x0_deviations > 0)) {
      throw new Error('model description: the x̂0 clip must be a positive number of deviations, or null for none');
    }
    if (d.prediction !== undefined && !PREDICTIONS.includes(d.prediction))
      throw new Error(`model description: prediction must be ${PREDICTIONS.join(' or ')}, got ${JSON.stringify(d.prediction)}`);
    if (d.default_samples !== undefined && !(Number.isInteger(d.default_samples) && d.default_samples >= 1))
      throw new Error(`model description: default_samples must be a whole number ≥ 1, got ${JSON.stringify(d.default_samples)}`);
    if (d.default_mirror !== undefined && typeof d.default_mirror !== 'boolean')
      throw new Error(`model description: default_mirror must be true or false, got ${JSON.stringify(d.default_mirror)}`);
    if (d.fixed_noise !== undefined && typeof d.fixed_noise !== 'boolean')
      throw new Error(`model description: fixed_noise must be true or false, got ${JSON.stringify(d.fixed_noise)}`);
  }
  if (s.wasm_variant !== undefined && !(typeof s.wasm_variant === 'string' && /^[\w.-]+\.onnx$/.test(s.wasm_variant)))
    throw new Error(`model description: wasm_variant must name an .onnx file beside it, got ${JSON.stringify(s.wasm_variant)}`);
  if (s.contact_model !== undefined && !(typeof s.contact_model === 'string' && /^[\w.-]+\.onnx$/.test(s.contact_model)))
    throw new Error(`model description: contact_model must name an .onnx file beside it, got ${JSON.stringify(s.contact_model)}`);
  if (s.files !== undefined) checkFiles(s);
  return s;
}

/** `files` lists what the worker loads (its graph, its int8 variant and contact model as named above), each with its size. */
function checkFiles(s: Sidecar): void {
  for (const backend of BACKENDS) {
    const listed = s.files?.[backend];
    const names = Array.isArray(listed) ? listed.map((f) => f?.name) : listed;
    if (JSON.stringify(names) !== JSON.stringify(filesOn(s, backend)))
      throw new Error(`model description: files.${backend} must list ${filesOn(s, backend).join(', ')}, got ${JSON.stringify(names)}`);
    const bad = (listed as SidecarFile[]).find((f) => !(Number.isInteger(f.bytes) && f.bytes > 0));
    if (bad) throw new Error(`model description: files.${backend}: ${bad.name} must have its size in bytes, got ${JSON.stringify(bad.bytes)}`);
  }
}

export function checkContactSidecar(value: unknown): ContactSidecar {
  const s = value as ContactSidecar;
  if (typeof s !== 'object' || s === null || s.format !== SIDECAR_FORMAT) throw new Error(`contact model description: format ${JSON.stringify(s?.format)}, expected ${SIDECAR_FORMAT}`);
  if (s.kind !== 'contact') throw new Error(`contact model description: kind ${JSON.stringify(s.kind)}, expected "contact"`);
  if (!(s.window > 1) || !(s.fps > 0)) throw new Error('contact model description: window and fps must be positive');
  if (s.condition_dim !== CONDITION_DIM) throw new Error(`contact model description: its condition has ${JSON.stringify(s.condition_dim)} numbers a frame, expected ${CONDITION_DIM}`);
  if (s.output?.name !== 'contact' || JSON.stringify(s.output.joints) !== JSON.stringify(CONTACT_JOINTS))
    throw new Error(`contact model description: its output must be "contact" of ${CONTACT_JOINTS.join(', ')}, got ${JSON.stringify(s.output)}`);
  return s;
}

export class DiffusionModel implements MotionModel {
  readonly window: number;
  readonly fps: number;
  steps: number;
  eta: number;
  /** Each window's motion is the mean of this many samples (export/bodiffusion/synthesis/inference.py). */
  samples: number;
  readonly fixedNoise: boolean;

  /** The same seed, frame numbers and conditions give the same motion. */
  constructor(private readonly session: InferenceSession, private readonly TensorClass: TensorCtor,
    private readonly sidecar: Sidecar, readonly seed = 0) {
    this.window = sidecar.window;
    this.fps = sidecar.fps;
    this.steps = sidecar.diffusion!.default_steps;
    this.eta = sidecar.diffusion!.eta;
    this.samples = sidecar.diffusion!.default_samples ?? 1;
    this.fixedNoise = sidecar.diffusion!.fixed_noise ?? false;
  }

  /** Motions for `batch` windows: the mean of the samples. */
  async predict(cond: Float32Array, batch: number, frames: ArrayLike<number>): Promise<Float32Array> {
    const all = await this.predictSamples(cond, batch, frames);
    const mean = new Float32Array(all[0].length);
    for (const sample of all) for (let i = 0; i < mean.length; i++) mean[i] += sample[i] / all.length;
    return mean;
  }

  /** Each of the `samples` motions for `batch` windows, not averaged (the page's spread view draws them). */
  async predictSamples(cond: Float32Array, batch: number, frames: ArrayLike<number>): Promise<Float32Array[]> {
    if (frames.length !== batch * this.window) throw new Error(`${batch} windows need ${batch * this.window} frame numbers, got ${frames.length}`);
    const k = this.samples;
    if (!Number.isInteger(k) || k < 1) throw new Error(`samples must be a whole number ≥ 1, got ${k}`);
    // Sample s of every window, one after the other in one batch: x_T, then fresh noise per step when η > 0.
    const draws = Array.from({ length: k }, (_, s) => frameNoise(this.seed, frames, this.eta > 0 ? 1 + this.steps : 1, s));
    const stacked = (d: number) => concat(draws.map((sample) => sample[d]));
    const repeated = concat(Array(k).fill(cond));
    const out = await ddimSample(onnxDenoiser(this.session, this.TensorClass, this.window), this.sidecar.diffusion!, repeated,
      k * batch, { steps: this.steps, eta: this.eta, noise: stacked(0), stepNoise: (step) => stacked(step + 1) });
    const size = out.length / k;
    return Array.from({ length: k }, (_, s) => out.subarray(s * size, (s + 1) * size));
  }
}

function concat(parts: Float32Array[]): Float32Array {
  const out = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
  parts.reduce((at, p) => (out.set(p, at), at + p.length), 0);
  return out;
}

/** A model that reads only the conditions (B · W · 54): one run of its session, one named output. */
abstract class ConditionModel {
  readonly window: number;
  readonly fps: number;

  constructor(private readonly session: InferenceSession, private readonly TensorClass: TensorCtor, sidecar: { window: number; fps: number }) {
    this.window = sidecar.window;
    this.fps = sidecar.fps;
  }

  protected async run(cond: Float32Array, batch: number, output: string): Promise<Float32Array | undefined> {
    const out = await this.session.run({ cond: new this.TensorClass('float32', cond, [batch, this.window, CONDITION_DIM]) });
    return out[output]?.data as Float32Array | undefined;
  }
}

export class RegressionModel extends ConditionModel implements MotionModel {
  async predict(cond: Float32Array, batch: number): Promise<Float32Array> {
    return (await this.run(cond, batch, 'motion')) as Float32Array;
  }
}

/** The foot-contact estimator: conditions (B · W · 54, the body models' own) → per window, the probability
 * that each of CONTACT_JOINTS is planted at its last frame (B · 4). */
export class ContactModel extends ConditionModel implements ContactEstimator {
  async predict(cond: Float32Array, batch: number): Promise<Float32Array> {
    const contact = await this.run(cond, batch, 'contact');
    if (contact?.length !== batch * CONTACT_JOINTS.length) throw new Error(`the contact model gave ${contact?.length ?? 'no'} numbers for ${batch} windows, expected ${batch * CONTACT_JOINTS.length}`);
    return contact;
  }
}
