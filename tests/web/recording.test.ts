import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { describe, expect, it } from 'vitest';
import { defaultSkeleton, TRACKED } from '../../web/lib/kinematics/skeleton';
import { MAX_BYTES, RecordingError, parseRecording } from '../../web/src/recording/recording';

const dir = join(__dirname, '../../public/recordings');
const walk = readFileSync(join(dir, 'walk.json'), 'utf8');

describe('recordings', () => {
  it('every shipped demo recording parses, and its tracking is the FK of its ground truth', () => {
    const files = readdirSync(dir).filter((f) => f !== 'index.json');
    expect(files.length).toBeGreaterThanOrEqual(5);
    for (const file of files) {
      const rec = parseRecording(readFileSync(join(dir, file), 'utf8'));
      expect(rec.tracking.length).toBe(rec.frames);
      const gt = rec.groundTruth!;
      const { globalPos } = defaultSkeleton.forwardKinematics(gt.localRot[10], gt.rootPos[10]);
      TRACKED.forEach((j, k) => {
        for (let i = 0; i < 3; i++) expect(Math.abs(globalPos[j][i] - rec.tracking[10].pos[k][i])).toBeLessThan(1e-3);
      });
    }
  });

  const broken: [string, (d: any) => unknown, RegExp][] = [
    ['wrong format', (d) => ({ ...d, format: 'something-else' }), /format is "something-else"/],
    ['wrong version', (d) => ({ ...d, version: 2 }), /version 2 is not supported/],
    ['bad fps', (d) => ({ ...d, fps: -3 }), /fps must be a positive number/],
    ['a rate no device has', (d) => ({ ...d, fps: 1e-9 }), /fps 1e-9 is outside the 1–1000 Hz a tracking or capture device can have/],
    ['an absurd rate', (d) => ({ ...d, fps: 1e308 }), /fps 1e\+308 is outside the 1–1000 Hz/],
    ['positions scaled by 1e6', (d) => ({ ...d, tracking: { ...d.tracking, head: { ...d.tracking.head,
      pos: d.tracking.head.pos.map((p: number[]) => p.map((v) => v * 1e6)) } } }), /tracking.head.pos\[0\] is .* m from the origin; positions are metres within 100 m of it/],
    ['a ground truth off in space', (d) => ({ ...d, ground_truth: { ...d.ground_truth,
      root_pos: d.ground_truth.root_pos.map((p: number[]) => p.map((v) => v * 1e30)) } }), /ground_truth.root_pos\[0\] is .* m from the origin/],
    ['frame count mismatch', (d) => ({ ...d, frames: d.frames + 1 }), /tracking.head.pos has 86 entries but there are 87 frames/],
    ['missing joint', (d) => ({ ...d, tracking: { head: d.tracking.head, left_wrist: d.tracking.left_wrist } }), /tracking.right_wrist is missing/],
    ['non-numeric', (d) => { d.tracking.head.pos[5] = [0, 'x', 1]; return d; }, /tracking.head.pos\[5\] holds "x", not a finite number/],
    ['zero quaternion', (d) => { d.tracking.left_wrist.quat[3] = [0, 0, 0, 0]; return d; }, /tracking.left_wrist.quat\[3\] is a zero quaternion/],
    ['bad ground truth joints', (d) => { d.ground_truth.joints = ['hips']; return d; }, /ground_truth.joints is not the 22-joint layout/],
    ['a pose of 21 joints', (d) => { d.ground_truth.local_quat[4].pop(); return d; }, /ground_truth.local_quat\[4\] has 21 entries but there are 22 joints/],
    ['a quaternion too large to normalise', (d) => { d.tracking.head.quat[2] = [1e308, 1e308, 1e308, 1e308]; return d; }, /tracking.head.quat\[2\] is too large to normalise/],
    ['a misspelt key (its ground truth would be dropped unsaid)', (d) => { d.ground_truht = d.ground_truth; delete d.ground_truth; return d; },
      /unknown key ground_truht \(a recording has format, version, fps, frames, tracking, source, licence, ground_truth, synthesis\)/],
    ['an unknown key in a joint', (d) => { d.tracking.head.vel = []; return d; }, /unknown key tracking.head.vel \(tracking.head has pos, quat\)/],
    ['a source that is not text', (d) => ({ ...d, source: 7 }), /source must be text, got 7/],
    ['a missing rate', (d) => { delete d.fps; return d; }, /^fps is missing$/],
    ['over an hour at a low rate', (d) => ({ ...d, fps: 1, frames: 3601 }), /3601 frames at 1 Hz last 1.0 h, over the limit of 1 h/],
  ];
  for (const [name, edit, message] of broken) {
    it(`rejects ${name} with a specific message`, () => {
      const text = JSON.stringify(edit(JSON.parse(walk)));
      expect(() => parseRecording(text)).toThrow(RecordingError);
      expect(() => parseRecording(text)).toThrow(message);
    });
  }

  it('rejects truncated and oversized files', () => {
    expect(() => parseRecording(walk.slice(0, walk.length / 2))).toThrow(/not valid JSON \(the file may be truncated\)/);
    expect(() => parseRecording('{}', MAX_BYTES + 1)).toThrow(/limited to 64 MiB/);
  });
});
