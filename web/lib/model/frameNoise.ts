/**
 * The diffusion model's noise for numbered frames, the same generator as
 * export/bodiffusion/model/noise.py (which says how it works; tests/fixtures/sampler.json pins both).
 */
import { POSE_DIM } from './ddim';

const GOLDEN = 0x9e3779b9;

/** murmur3's 32-bit finaliser, as an unsigned 32-bit integer. */
function mix32(h: number): number {
  h = Math.imul(h ^ (h >>> 16), 0x85ebca6b);
  h = Math.imul(h ^ (h >>> 13), 0xc2b2ae35);
  return (h ^ (h >>> 16)) >>> 0;
}

/** `count` standard normal values of the frame with this key: splitmix32 uniforms through Box–Muller. */
function frameValues(key: number, count: number): Float32Array {
  const uniform = (i: number) => mix32(key + Math.imul(i + 1, GOLDEN)) / 4294967296;
  const out = new Float32Array(count);
  for (let i = 0; i < count; i += 2) {
    const radius = Math.sqrt(-2 * Math.log(1 - uniform(i)));
    const angle = 2 * Math.PI * uniform(i + 1);
    out[i] = radius * Math.cos(angle);
    out[i + 1] = radius * Math.sin(angle);
  }
  return out;
}

/**
 * For frames numbered `numbers` (B·W of them: each window's frames in turn), `draws` arrays of B·W·132
 * standard normal values: a frame's depend on (seed, sample, frame number) only, so they are the same in
 * every window and batch that holds it (export/bodiffusion/synthesis/inference.py says why).
 */
export function frameNoise(seed: number, numbers: ArrayLike<number>, draws: number, sample = 0): Float32Array[] {
  const stream = mix32(mix32(seed) + sample);
  const perFrame = new Map<number, Float32Array>();
  const of = (f: number) => {
    let z = perFrame.get(f);
    if (!z) perFrame.set(f, z = frameValues(mix32(stream + f), draws * POSE_DIM));
    return z;
  };
  return Array.from({ length: draws }, (_, d) => {
    const out = new Float32Array(numbers.length * POSE_DIM);
    for (let i = 0; i < numbers.length; i++) out.set(of(numbers[i]).subarray(d * POSE_DIM, (d + 1) * POSE_DIM), i * POSE_DIM);
    return out;
  });
}
