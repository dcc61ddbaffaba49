// The arms' calibration: a T-pose's span against the model's gives the arm scale, each hand is then
// carried along the line from its head-estimated shoulder so that a longer or shorter arm's hand
// lands where the model's reaches; what is not a T-pose is refused by name.
import { describe, expect, it } from 'vitest';
import { axisRotation, type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton as skeleton } from '../../web/lib/kinematics/skeleton';
import { armScaled, measureTPose, modelArms, shouldersOf } from '../../web/lib/xr/armCalibration';
import { CalibrationError } from '../../web/lib/xr/calibration';
import { tPose } from './tPose';

const distance = (a: number[], b: number[]) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);

describe('modelArms', () => {
  it('is the skeleton\'s upper arm and forearm, and its T-pose\'s wrist-to-wrist span', () => {
    const { arm, span } = modelArms(skeleton);
    expect(arm).toBeCloseTo(0.266486 + 0.210914, 9);
    expect(span).toBeCloseTo(2 * (0.011944 + 0.154612 + arm), 9);
  });
});

describe('shouldersOf', () => {
  it('puts the shoulders where the rest pose has them, turned with the head', () => {
    const rest = skeleton.restPositions();
    const [left, right] = shouldersOf({ rot: axisRotation('Y', 0), pos: rest[15] }, skeleton);
    expect(distance(left, rest[16])).toBeLessThan(1e-12);
    expect(distance(right, rest[17])).toBeLessThan(1e-12);
    // Turned half round: the left shoulder on the other side.
    const [turned] = shouldersOf({ rot: axisRotation('Y', Math.PI), pos: rest[15] }, skeleton);
    expect(turned[0]).toBeCloseTo(-rest[16][0], 9);
  });
});

describe('measureTPose', () => {
  it('gives the model\'s own T-pose an arm scale of 1, at any size once scaled by height', () => {
    expect(measureTPose(tPose(), 1, skeleton)).toEqual({ span: expect.closeTo(modelArms(skeleton).span, 9), armScale: expect.closeTo(1, 12) });
    expect(measureTPose(tPose(1.1), 1 / 1.1, skeleton).armScale).toBeCloseTo(1, 12);
  });

  it('measures longer and shorter arms, and the scaled hands land on the model\'s wrists', () => {
    const { arm } = modelArms(skeleton);
    const model = tPose();
    for (const longer of [0.04, -0.04]) {
      const joints = tPose(1, longer);
      const { span, armScale } = measureTPose(joints, 1, skeleton);
      expect(span).toBeCloseTo(modelArms(skeleton).span + 2 * longer, 9);
      expect(armScale).toBeCloseTo(arm / (arm + longer), 12);
      const scaled = armScaled(joints, joints[0], armScale, skeleton);
      expect(distance(scaled[1]!.pos, model[1]!.pos)).toBeLessThan(1e-9);
      expect(distance(scaled[2]!.pos, model[2]!.pos)).toBeLessThan(1e-9);
    }
  });

  it('refuses what is not a T-pose, saying what is wrong', () => {
    const bad = (joints: ReturnType<typeof tPose>, message: RegExp) => {
      expect(() => measureTPose(joints, 1, skeleton)).toThrow(CalibrationError);
      expect(() => measureTPose(joints, 1, skeleton)).toThrow(message);
    };
    const [head, left, right] = tPose();
    bad([head, null, right], /^the left hand is not tracked; hold your arms out \(a T-pose\)/);
    bad([null, left, right], /^the headset is not tracked/);
    // Arms hanging: each wrist 0.48 m under its shoulder.
    bad(tPose(1, 0, { left: [-0.48, -0.48, 0], right: [0.48, -0.48, 0] }), /^not a T-pose: the left hand is 0\.48 m below its shoulder/);
    bad(tPose(1, 0, { right: [0, 0.3, 0] }), /^not a T-pose: the right hand is 0\.30 m above its shoulder/);
    // Arms straight out in front, or the left one; the hands crossed over.
    bad(tPose(1, 0, { left: [-0.48, 0, 0.48], right: [0.48, 0, 0.48] }), /^not a T-pose: the left arm points 90° off straight out to the side; hold/);
    bad(tPose(1, 0, { right: [0.2, 0, 0.4] }), /^not a T-pose: the right arm points 55° off straight out to the side/);
    bad(tPose(1, 0, { left: [-1.1, 0, 0], right: [1.1, 0, 0] }), /^not a T-pose: the left arm points 180° off straight out to the side \(crossed\?\)/);
    // Elbows bent: the hands a third of the arm in.
    bad(tPose(1, -0.16), /^arm span 0\.97 m is not a T-pose's for this height \(from 1\.\d\d to 1\.\d\d m\)/);
    bad(tPose(1, 0.25), /^arm span 1\.79 m is not a T-pose's for this height/);
  });

  it('reads the level and the span in the user\'s metres', () => {
    // A person 1.2 × the model's with their wrists 0.2 m (theirs) under their shoulders: 0.20 m, not 0.17.
    expect(() => measureTPose(tPose(1.2, 0, { left: [0, -0.2, 0] }), 1 / 1.2, skeleton)).toThrow(/left hand is 0\.20 m below/);
  });
});

describe('armScaled', () => {
  it('leaves the joints as they are at an arm scale of 1 or with no head, and turns no hand', () => {
    const joints = tPose(1, 0.05);
    expect(armScaled(joints, joints[0], 1, skeleton)).toBe(joints);
    expect(armScaled(joints, null, 0.9, skeleton)).toBe(joints);
    const scaled = armScaled(joints, joints[0], 0.9, skeleton);
    expect(scaled[0]).toBe(joints[0]);
    expect(scaled[1]!.rot).toBe(joints[1]!.rot);
    expect(armScaled([joints[0], null, joints[2]], joints[0], 0.9, skeleton)[1]).toBeNull();
  });

  it('scales each hand\'s offset from its shoulder, wherever the head has turned', () => {
    const head = { rot: axisRotation('Y', 0.7), pos: [0.3, 1.5, -0.2] as Vec3 };
    const [shoulder] = shouldersOf(head, skeleton);
    const hand = { rot: axisRotation('X', 0.2), pos: [0.1, 1.2, 0.3] as Vec3 };
    const [, left] = armScaled([head, hand, null], head, 0.8, skeleton);
    for (let c = 0; c < 3; c++) expect(left!.pos[c]).toBeCloseTo(shoulder[c] + (hand.pos[c] - shoulder[c]) * 0.8, 12);
  });
});
