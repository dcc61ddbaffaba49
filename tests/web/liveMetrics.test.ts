// The HUD's live jitter: only over four consecutive frames of the synthesis; its foot skating and floor penetration.
import { describe, expect, it } from 'vitest';
import type { Vec3 } from '../../web/lib/kinematics/rotations';
import { FootMetrics, jitter, JitterWindow } from '../../web/src/app/liveMetrics';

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

describe('FootMetrics', () => {
  /** 22 joints at the origin, the ankles and toes at `feet` (x, y). */
  const body = (feet: [number, number]): Vec3[] => Array.from({ length: 22 }, (_, j) => ([7, 8, 10, 11].includes(j) ? [feet[0], feet[1], 0] : [0, 1, 0]));

  it('gives the shown feet\'s horizontal speed where the true ones are planted, and their depth under the floor, with the truth\'s', () => {
    const m = new FootMetrics();
    expect(m.values().skatingCmS.every(Number.isNaN)).toBe(true);
    // Frames 0–2: the truth stands, the shown feet slide 1 cm a frame, 2 cm under the floor.
    for (let f = 0; f <= 2; f++) m.push(f, body([0.01 * f, -0.02]), body([0, 0.05]), FPS);
    expect(m.values().skatingCmS[0]).toBeCloseTo(30, 9);  // 1 cm × 30 Hz
    expect(m.values().skatingCmS[1]).toBeCloseTo(0, 9);
    expect(m.values().floorCm[0]).toBeCloseTo(2, 9);
    expect(m.values().floorCm[1]).toBe(0);
    m.push(2, body([0.5, -0.02]), body([0, 0.05]), FPS);  // the same frame again (paused): counted once
    expect(m.values().floorCm[0]).toBeCloseTo(2, 9);
    // Frame 3: the true feet swing (1 m/s): no pair counts; a shown frame two on (a slow page) does.
    m.push(3, body([0.03, 0.1]), body([1 / FPS, 0.05]), FPS);
    m.push(5, body([0.07, 0.1]), body([1 / FPS, 0.05]), FPS);
    expect(m.values().skatingCmS[0]).toBeCloseTo((8 * 30 + 4 * 60) / 12, 9);  // 4 cm over 2 frames: 60 cm/s
    m.push(9, body([1, 0.1]), body([1 / FPS, 0.05]), FPS);  // four frames on: a scrub, no pair
    expect(m.values().skatingCmS[0]).toBeCloseTo(40, 9);
    expect(m.newest).toBe(9);
    m.clear();
    expect(m.newest).toBe(-1);
    expect(m.values().floorCm.every(Number.isNaN)).toBe(true);
  });
});
