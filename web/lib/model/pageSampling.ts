/**
 * What the page runs on each backend, in one place: the page, its worker and `npm run bench`
 * (which must stream exactly what the page runs) all read it from here.
 */
import type { Backend, Sampling } from '../worker/protocol';

/** WASM threads of a cross-origin isolated page: up to four of the machine's cores. */
export function wasmThreads(hardwareConcurrency: number): number {
  return Math.min(4, Math.max(1, hardwareConcurrency || 1));
}

/** Denoiser forwards a window (steps × samples, twice that mirror-averaged) that the live path keeps up with on WASM: 5, at which a
 * reading was in a pose 52 ms later (median; p95 73 ms) on a 2-core machine (BENCHMARKS.md). */
export const WASM_FORWARDS = 5;

/** The model's defaults where the address named none; on WASM no more samples than WASM_FORWARDS allows at
 * its steps (at least one), so that live modes keep up. */
export function initialSampling(defaults: Sampling, backend: Backend,
  asked: { steps: number | null; samples: number | null; mirror: boolean | null }): Sampling & { note: string } {
  const steps = asked.steps ?? defaults.steps;
  const mirror = asked.mirror ?? defaults.mirror;
  const perSample = steps * (mirror ? 2 : 1);
  const affordable = Math.max(1, Math.floor(WASM_FORWARDS / perSample));
  const fewer = asked.samples === null && backend === 'wasm' && defaults.samples > affordable;
  const samples = fewer ? affordable : asked.samples ?? defaults.samples;
  return { steps, samples, mirror, note: fewer ? `${samples === 1 ? 'One sample' : `${samples} samples`} per window on WASM (the model's default, `
    + `${defaults.samples}, costs ${perSample * defaults.samples} forwards a window).` : '' };
}

/** The HUD's words for a diffusion model's sampling, and the model's own defaults beside it where the user
 * chose other: more steps are not always better (the shipped edm-model's body is worse at 5 than at 1,
 * its card's *Does diffusion earn its steps?*), so the page says what the model was made to run at. */
export function samplingLabel(sampling: Sampling, defaults: Sampling | null): string {
  const words = (s: Sampling) => `${s.steps} step${s.steps === 1 ? '' : 's'} × ${s.samples} sample${s.samples === 1 ? '' : 's'}`
    + (s.mirror ? ', mirror-averaged' : '');
  const own = !defaults || (defaults.steps === sampling.steps && defaults.samples === sampling.samples && defaults.mirror === sampling.mirror);
  return own ? words(sampling) : `${words(sampling)} (the model's default: ${words(defaults)})`;
}
