import { describe, expect, it } from 'vitest';
import { initialSampling, samplingLabel, WASM_FORWARDS, wasmThreads } from '../../web/lib/model/pageSampling';

const none = { steps: null, samples: null };

describe('the sampling the page starts at', () => {
  it('runs the model\'s defaults where they fit WASM\'s forwards, and fewer samples where they do not', () => {
    expect(initialSampling({ steps: 1, samples: 2 }, 'wasm', none)).toEqual({ steps: 1, samples: 2, note: '' });
    expect(initialSampling({ steps: 2, samples: 1 }, 'wasm', none)).toEqual({ steps: 2, samples: 1, note: '' });
    const eps = initialSampling({ steps: 5, samples: 4 }, 'wasm', none);  // the ε-model's 20 forwards
    expect(eps).toMatchObject({ steps: 5, samples: 1 });
    expect(eps.note).toBe('One sample per window on WASM (the model\'s default, 4, costs 20 forwards a window).');
    const two = initialSampling({ steps: 2, samples: 4 }, 'wasm', none);
    expect(two.samples * two.steps).toBeLessThanOrEqual(WASM_FORWARDS);
    expect(two).toMatchObject({ steps: 2, samples: 2 });
    expect(two.note).toMatch(/^2 samples per window on WASM/);
    expect(initialSampling({ steps: 5, samples: 4 }, 'webgpu', none)).toEqual({ steps: 5, samples: 4, note: '' });
  });

  it('runs what the address asks for, counting its steps against the samples it leaves to the default', () => {
    expect(initialSampling({ steps: 5, samples: 4 }, 'wasm', { steps: 5, samples: 4 })).toEqual({ steps: 5, samples: 4, note: '' });
    expect(initialSampling({ steps: 1, samples: 2 }, 'wasm', { steps: 10, samples: null })).toMatchObject({ steps: 10, samples: 1 });
    expect(initialSampling({ steps: 1, samples: 2 }, 'wasm', { steps: null, samples: 8 })).toMatchObject({ steps: 1, samples: 8 });
  });

  it('names the model\'s own defaults where the user chose another sampling', () => {
    expect(samplingLabel({ steps: 1, samples: 2 }, { steps: 1, samples: 2 })).toBe('1 step × 2 samples');
    expect(samplingLabel({ steps: 5, samples: 1 }, { steps: 1, samples: 2 })).toBe('5 steps × 1 sample (the model\'s default: 1 step × 2 samples)');
    expect(samplingLabel({ steps: 1, samples: 1 }, { steps: 1, samples: 2 })).toMatch(/default: 1 step × 2 samples/);
    expect(samplingLabel({ steps: 2, samples: 1 }, null)).toBe('2 steps × 1 sample');  // before the model is loaded
  });

  it('takes up to four of the machine\'s cores for WASM', () => {
    expect([0, 1, 2, 4, 16].map(wasmThreads)).toEqual([1, 1, 2, 4, 4]);
  });
});
