/**
 * The 1€ filter on a stream of poses (22 joints × 6D), the twin of export/bodiffusion/synthesis/smoothing.py,
 * which says why and how; tests/fixtures/synthesis.json pins both.
 */

export interface OneEuro {
  /** Hz, the cutoff of a still joint. */
  minCutoff: number;
  /** Cutoff added per unit of 6D speed (1/s). */
  beta: number;
  /** Hz, the cutoff of the speed estimate. */
  dCutoff: number;
}

/** Python's OneEuro() defaults (smoothing.py says how they were chosen); synthesis.test.ts holds them equal. */
export const DEFAULT_ONE_EURO: OneEuro = { minCutoff: 2.0, beta: 0.5, dCutoff: 1.0 };
/** The settings tests/fixtures/synthesis.json was written with (FIXTURE_ONE_EURO in browser/fixtures.py). */
export const FIXTURE_ONE_EURO: OneEuro = { minCutoff: 1.0, beta: 0.5, dCutoff: 1.0 };

const alpha = (cutoff: number, dt: number) => 1 / (1 + 1 / (2 * Math.PI * cutoff * dt));

export class OneEuroPoseFilter {
  private frame: number | null = null;
  private value: number[][] = [];
  private speed: number[][] = [];

  constructor(private readonly fps: number, private readonly settings: OneEuro = DEFAULT_ONE_EURO) {
    const { minCutoff, beta, dCutoff } = settings;
    if (!(minCutoff > 0 && dCutoff > 0 && beta >= 0)) {
      throw new Error(`1€ filter: cutoffs must be positive and beta not negative, got ${JSON.stringify(settings)}`);
    }
  }

  /** The smoothed pose of frame number `frame`; a number that does not move forward starts afresh. */
  step(sixd: number[][], frame: number): number[][] {
    if (this.frame === null || frame <= this.frame) {
      this.frame = frame;
      this.value = sixd.map((j) => [...j]);
      this.speed = sixd.map((j) => j.map(() => 0));
      return this.value.map((j) => [...j]);
    }
    const { minCutoff, beta, dCutoff } = this.settings;
    const dt = (frame - this.frame) / this.fps;
    const ad = alpha(dCutoff, dt);
    this.value = sixd.map((joint, j) => {
      const speed = this.speed[j];
      joint.forEach((x, c) => { speed[c] += ad * ((x - this.value[j][c]) / dt - speed[c]); });
      const a = alpha(minCutoff + beta * Math.hypot(...speed), dt);
      return joint.map((x, c) => this.value[j][c] + a * (x - this.value[j][c]));
    });
    this.frame = frame;
    return this.value.map((j) => [...j]);
  }
}
