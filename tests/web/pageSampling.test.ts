import { describe, expect, it } from 'vitest';
import { initialSampling, samplingLabel, WASM_FORWARDS, wasmThreads } from '../../web/lib/model/pageSampling';

const none = { steps: null, samples: null, mirror: null };

describe('the sampling the page starts at', () => {
  it('runs the model\'s defaults where they fit WASM\'s forwards, and fewer samples where they do not', () => {
    expect(initialSampling({ steps: 1, samples: 2, mirror: false }, 'wasm', none)).toEqual({ steps: 1, samples: 2, mirror: false, note: '' });
    expect(initialSampling({ steps: 2, samples: 1, mirror: false }, 'wasm', none)).toEqual({ steps: 2, samples: 1, mirror: false, note: '' });
    const eps = initialSampling({ steps: 5, samples: 4, mirror: false }, 'wasm', none);  // the ε-model's 20 forwards
    expect(eps).toMatchObject({ steps: 5, samples: 1, mirror: false });
    expect(eps.note).toBe('One sample per window on WASM (the model\'s default, 4, costs 20 forwards a window).');
    const two = initialSampling({ steps: 2, samples: 4, mirror: false }, 'wasm', none);
    expect(two.samples * two.steps).toBeLessThanOrEqual(WASM_FORWARDS);
    expect(two).toMatchObject({ steps: 2, samples: 2, mirror: false });
    expect(two.note).toMatch(/^2 samples per window on WASM/);
    expect(initialSampling({ steps: 5, samples: 4, mirror: false }, 'webgpu', none)).toEqual({ steps: 5, samples: 4, mirror: false, note: '' });
  });

  it('runs what the address asks for, counting its steps against the samples it leaves to the default', () => {
    expect(initialSampling({ steps: 5, samples: 4, mirror: false }, 'wasm', { steps: 5, samples: 4, mirror: false })).toEqual({ steps: 5, samples: 4, mirror: false, note: '' });
    expect(initialSampling({ steps: 1, samples: 2, mirror: false }, 'wasm', { steps: 10, samples: null, mirror: null })).toMatchObject({ steps: 10, samples: 1, mirror: false });
    expect(initialSampling({ steps: 1, samples: 2, mirror: false }, 'wasm', { steps: null, samples: 8, mirror: null })).toMatchObject({ steps: 1, samples: 8, mirror: false });
  });

  it('counts a mirror-averaged window as twice its forwards, and mirrors as the model or the address says', () => {
    expect(initialSampling({ steps: 1, samples: 1, mirror: true }, 'wasm', none)).toEqual({ steps: 1, samples: 1, mirror: true, note: '' });
    const two = initialSampling({ steps: 2, samples: 2, mirror: true }, 'wasm', none);  // 8 forwards: one sample is 4
    expect(two).toMatchObject({ steps: 2, samples: 1, mirror: true });
    expect(two.note).toBe('One sample per window on WASM (the model\'s default, 2, costs 8 forwards a window).');
    expect(initialSampling({ steps: 1, samples: 1, mirror: true }, 'wasm', { steps: null, samples: null, mirror: false })).toMatchObject({ mirror: false });
    expect(initialSampling({ steps: 1, samples: 2, mirror: false }, 'wasm', { steps: null, samples: null, mirror: true }))
      .toMatchObject({ mirror: true, samples: 2 });
    expect(samplingLabel({ steps: 1, samples: 1, mirror: true }, { steps: 1, samples: 1, mirror: true })).toBe('1 step × 1 sample, mirror-averaged');
    expect(samplingLabel({ steps: 1, samples: 1, mirror: false }, { steps: 1, samples: 1, mirror: true }))
      .toBe('1 step × 1 sample (the model\'s default: 1 step × 1 sample, mirror-averaged)');
  });

  it('names the model\'s own defaults where the user chose another sampling', () => {
    expect(samplingLabel({ steps: 1, samples: 2, mirror: false }, { steps: 1, samples: 2, mirror: false })).toBe('1 step × 2 samples');
    expect(samplingLabel({ steps: 5, samples: 1, mirror: false }, { steps: 1, samples: 2, mirror: false })).toBe('5 steps × 1 sample (the model\'s default: 1 step × 2 samples)');
    expect(samplingLabel({ steps: 1, samples: 1, mirror: false }, { steps: 1, samples: 2, mirror: false })).toMatch(/default: 1 step × 2 samples/);
    expect(samplingLabel({ steps: 2, samples: 1, mirror: false }, null)).toBe('2 steps × 1 sample');  // before the model is loaded
  });

  it('takes up to four of the machine\'s cores for WASM', () => {
    expect([0, 1, 2, 4, 16].map(wasmThreads)).toEqual([1, 1, 2, 4, 4]);
  });
});
