/**
 * The exported denoiser behind the sampler's Denoiser signature, through any onnxruntime flavour
 * (onnxruntime-web in the page and the worker, onnxruntime-node in benchmarks): they share one API.
 */
import type { InferenceSession, Tensor } from 'onnxruntime-web';
import { type Denoiser, POSE_DIM } from './ddim';

export const CONDITION_DIM = 54;

type TensorCtor = new (type: 'float32', data: Float32Array, dims: readonly number[]) => Tensor;

export function onnxDenoiser(session: InferenceSession, TensorClass: TensorCtor, window: number): Denoiser {
  return async (xT, timestep, cond, batch) => {
    const result = await session.run({
      x_t: new TensorClass('float32', xT, [batch, window, POSE_DIM]),
      timestep: new TensorClass('float32', timestep, [batch]),
      cond: new TensorClass('float32', cond, [batch, window, CONDITION_DIM]),
    });
    return result.output.data as Float32Array;
  };
}
