/**
 * What the page runs on each backend, in one place: the page, its worker and `npm run bench`
 * (which must stream exactly what the page runs) all read it from here.
 */
import type { Backend, Sampling } from '../worker/protocol';

/** WASM threads of a cross-origin isolated page: up to four of the machine's cores. */
export function wasmThreads(hardwareConcurrency: number): number {
  return Math.min(4, Math.max(1, hardwareConcurrency || 1));
}

/** The model's defaults where the address named none; on WASM one sample, so that live modes keep up. */
export function initialSampling(defaults: Sampling, backend: Backend,
  asked: { steps: number | null; samples: number | null }): Sampling & { note: string } {
  const fewer = asked.samples === null && backend === 'wasm' && defaults.samples > 1;
  return { steps: asked.steps ?? defaults.steps, samples: fewer ? 1 : asked.samples ?? defaults.samples,
    note: fewer ? `One sample per window on WASM (the model's default, ${defaults.samples}, costs ${defaults.samples}× as much).` : '' };
}
