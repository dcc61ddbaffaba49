// The HUD's live jitter: only over four consecutive frames of the synthesis.
import { describe, expect, it } from 'vitest';
import { jitter, JitterWindow } from '../../web/src/app/liveMetrics';
import type { Vec3 } from '../../web/src/kinematics/rotations';

const FPS = 30;
// One joint moving with a constant jerk of 6 m/s³ along x: x(t) = t³ (its third difference × fps³ is 6).
const at = (frame: number): Vec3[] => [[(frame / FPS) ** 3, 0, 0]];

describe('JitterWindow', () => {
  it('gives the jerk of four consecutive frames, and NaN before it has them', () => {
    const w = new JitterWindow();
    expect([0, 1, 2].map((f) => w.push(f, at(f), FPS)).every(Number.isNaN)).toBe(true);
    expect(w.push(3, at(3), FPS)).toBeCloseTo(6, 9);
    expect(w.push(4, at(4), FPS)).toBeCloseTo(6, 9);
    expect(jitter([0, 1, 2, 3].map(at), FPS)).toBeCloseTo(6, 9);
  });

  it('ignores a frame shown twice and starts anew after a gap (a slow page, a loop, a scrub)', () => {
    const w = new JitterWindow();
    [0, 1, 2, 3].forEach((f) => w.push(f, at(f), FPS));
    expect(w.push(3, at(3), FPS)).toBeCloseTo(6, 9);  // the same frame again: no zero-velocity step
    expect(w.push(7, at(7), FPS)).toBeNaN();          // four frames on: not consecutive
    expect(w.newest).toBe(7);
    [8, 9].forEach((f) => w.push(f, at(f), FPS));
    expect(w.push(10, at(10), FPS)).toBeCloseTo(6, 9);
    expect(w.push(0, at(0), FPS)).toBeNaN();          // the loop back to the start
    w.clear();
    expect(w.newest).toBe(-1);
  });
});
