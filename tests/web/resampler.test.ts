import { describe, expect, it } from 'vitest';
import type { TrackingFrame } from '../../web/lib/kinematics/features';
import { type Vec3, yawRotation } from '../../web/lib/kinematics/rotations';
import { type JointSample, type LiveSample, TrackingResampler } from '../../web/lib/live/TrackingResampler';

// A known motion: walking forward at 1 m/s while turning at 1 rad/s; hands at fixed offsets.
function truth(t: number): [JointSample, JointSample, JointSample] {
  const at = (x: number, y: number): JointSample => ({ rot: yawRotation(t), pos: [x + t, y, 0.5 * t] as Vec3 });
  return [at(0, 1.6), at(0.4, 1.2), at(-0.4, 1.2)];
}

function irregular(seconds: number, seed = 1): number[] {
  let a = seed;
  const rand = () => ((a = (a * 16807) % 2147483647) / 2147483647);
  const times = [0];
  while (times[times.length - 1] < seconds) times.push(times[times.length - 1] + 1 / (72 + 48 * rand()));
  return times;
}

function run(r: TrackingResampler, times: number[], drop: (k: number, t: number) => boolean = () => false) {
  const frames: TrackingFrame[] = [];
  for (const t of times) {
    const s = truth(t);
    frames.push(...r.push({ time: t, joints: s.map((j, k) => (drop(k, t) ? null : j)) as LiveSample['joints'] }));
  }
  return frames;
}

const finite = (f: TrackingFrame) => f.pos.flat().every(Number.isFinite) && f.rot.every((m) => Array.from(m).every(Number.isFinite));

describe('live tracking resampler', () => {
  it('turns 72–120 Hz readings into exact 30 Hz frames', () => {
    const frames = run(new TrackingResampler(), irregular(2));
    expect(frames.length).toBe(61);  // 0 … 2 s inclusive
    frames.forEach((f, i) => {
      const want = truth(i / 30);
      for (let k = 0; k < 3; k++) {
        want[k].pos.forEach((v, c) => expect(Math.abs(f.pos[k][c] - v)).toBeLessThan(1e-9));
        Array.from(want[k].rot).forEach((v, c) => expect(Math.abs(f.rot[k][c] - v)).toBeLessThan(1e-6));
      }
    });
  });

  it('holds a lost controller, then eases it to a hanging arm, then recovers', () => {
    const r = new TrackingResampler();
    const lost = (k: number, t: number) => k === 1 && t > 1 && t < 2.5;
    const frames = run(r, irregular(3), lost);
    expect(frames.every(finite)).toBe(true);
    const at = (t: number) => frames[Math.round(t * 30)];
    const held = at(1.0).pos[1];
    expect(at(1.3).pos[1]).toEqual(held);  // within half a second: held where it was
    // After hold + ease, it hangs beside the head, about 0.7 m lower.
    const head = at(2.3).pos[0];
    expect(head[1] - at(2.3).pos[1][1]).toBeGreaterThan(0.6);
    expect(Math.hypot(at(2.3).pos[1][0] - head[0], at(2.3).pos[1][2] - head[2])).toBeLessThan(0.3);
    // Tracked again: exact after the recovery blend.
    const want = truth(2.9)[1].pos;
    at(2.9).pos[1].forEach((v, c) => expect(Math.abs(v - want[c])).toBeLessThan(1e-9));
    expect(r.state[1]).toBe('tracked');
  });

  it('reports the state and a fading confidence while a joint is lost', () => {
    const r = new TrackingResampler();
    run(r, irregular(1.25), (k, t) => k === 2 && t > 1);
    expect(r.state[2]).toBe('holding');
    expect(r.confidence[2]).toBeLessThan(1);
    expect(r.confidence[2]).toBeGreaterThan(0.5);
    run(r, irregular(3).filter((t) => t > 1.25), (k) => k === 2);
    expect(r.state[2]).toBe('neutral');
    expect(r.confidence[2]).toBe(0);
  });

  it('treats non-finite readings as lost and ignores repeated timestamps', () => {
    const r = new TrackingResampler();
    const bad: JointSample = { rot: yawRotation(0), pos: [NaN, 1, 0] };
    const frames = [
      ...r.push({ time: 0, joints: truth(0) }),
      ...r.push({ time: 0.05, joints: [truth(0.05)[0], bad, truth(0.05)[2]] }),
      ...r.push({ time: 0.05, joints: truth(0.05) }),
      ...r.push({ time: 0.1, joints: truth(0.1) }),
    ];
    expect(frames.length).toBe(4);
    expect(frames.every(finite)).toBe(true);
    expect(r.push({ time: 0.02, joints: truth(0.02) })).toEqual([]);
  });

  it('moves the window forward to the newest reading, its frames still a 30 Hz frame apart', () => {
    const r = new TrackingResampler();
    const frames = run(r, irregular(2, 7));
    const reading = r.readingTime!;
    const past = reading * 30 - (frames.length - 1);  // how far into the next frame the newest reading is
    expect(past).toBeGreaterThan(0.05);  // this seed's readings stop between two frames
    const moved = r.atNewestReading(frames);
    expect(moved.length).toBe(frames.length);
    moved.forEach((f, i) => {
      // The motion is linear in position and turns at a constant rate: the interpolated frames are exact.
      const want = truth(reading - (moved.length - 1 - i) / 30);
      for (let k = 0; k < 3; k++) {
        want[k].pos.forEach((v, c) => expect(Math.abs(f.pos[k][c] - v)).toBeLessThan(1e-9));
        Array.from(want[k].rot).forEach((v, c) => expect(Math.abs(f.rot[k][c] - v)).toBeLessThan(1e-6));
      }
    });
    expect(frames[frames.length - 1].pos[0][0]).toBeLessThan(moved[moved.length - 1].pos[0][0] - 0.001);  // the 30 Hz frame is older
  });

  it('leaves a window whose newest frame is at the newest reading as it is', () => {
    const r = new TrackingResampler();
    const frames = run(r, [0, 1 / 90, 2 / 90, 1 / 30]);
    expect(r.atNewestReading(frames)).toEqual(frames);
  });

  it('waits for the head before producing anything', () => {
    const r = new TrackingResampler();
    expect(r.push({ time: 0, joints: [null, truth(0)[1], truth(0)[2]] })).toEqual([]);
    expect(r.push({ time: 0.1, joints: truth(0.1) }).length).toBe(1);
  });
});
