// The platform's body (WebXR Body Tracking) on our 22 joints, read from a scripted XRBody, and drawn
// on our skeleton from its positions alone.
import { describe, expect, it } from 'vitest';
import { eulerToMatrix, type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton as skeleton } from '../../web/lib/kinematics/skeleton';
import { poseFromPositions } from '../../web/src/kinematics/poseFromPositions';
import { type BodyFrame, meanJointDistance, offersBody, PLATFORM_JOINTS, readPlatformBody } from '../../web/src/xr/platformBody';
import { PlatformComparison } from '../../web/src/xr/PlatformComparison';
import { generator } from './seeded';

// XRBodyJoint, as the module's IDL lists it (https://immersive-web.github.io/body-tracking/): 83 joints.
const hand = (s: string) => [`${s}-hand-palm`, `${s}-hand-wrist`, ...['thumb-metacarpal', 'thumb-phalanx-proximal', 'thumb-phalanx-distal', 'thumb-tip',
  ...['index', 'middle', 'ring', 'little'].flatMap((f) => [`${f}-metacarpal`, `${f}-phalanx-proximal`, `${f}-phalanx-intermediate`, `${f}-phalanx-distal`, `${f}-tip`])]
  .map((n) => `${s}-hand-${n}`)]
  .map((n) => (n === 'left-hand-middle-metacarpal' ? 'left-hand-middle-phalanx-metacarpal' : n));  // sic: the IDL's left-hand spelling
const SPEC_JOINTS = [
  'hips', 'spine-lower', 'spine-middle', 'spine-upper', 'chest', 'neck', 'head',
  ...['left', 'right'].flatMap((s) => ['shoulder', 'scapula', 'arm-upper', 'arm-lower', 'hand-wrist-twist'].map((n) => `${s}-${n}`)),
  ...hand('left'), ...hand('right'),
  ...['left', 'right'].flatMap((s) => ['upper-leg', 'lower-leg', 'foot-ankle-twist', 'foot-ankle', 'foot-subtalar', 'foot-transverse', 'foot-ball'].map((n) => `${s}-${n}`)),
];

/** A scripted XRFrame with a body: every spec joint a space whose pose is `at(name)` (undefined: no pose). */
function scriptedFrame(at: (joint: string) => Vec3 | undefined, joints = SPEC_JOINTS): BodyFrame & { session: XRSession } {
  const spaces = new Map(joints.map((name) => [name, { jointName: name } as unknown as XRSpace]));
  return {
    body: spaces,
    session: { enabledFeatures: [] } as unknown as XRSession,
    getPose: (space) => {
      const p = at((space as unknown as { jointName: string }).jointName);
      return p && { transform: { position: { x: p[0], y: p[1], z: p[2] } } };
    },
  };
}
const SPACE = {} as XRSpace;
const place = (name: string): Vec3 => [SPEC_JOINTS.indexOf(name), 0.5, -1];

describe('the platform\'s body on our joints', () => {
  it('names 83 joints of the spec, and each of ours takes the platform joint at its place', () => {
    expect(SPEC_JOINTS).toHaveLength(83);
    expect(new Set(SPEC_JOINTS).size).toBe(83);
    expect(Object.fromEntries(skeleton.names.map((n, j) => [n, PLATFORM_JOINTS[j]]))).toEqual({
      pelvis: 'hips', left_hip: 'left-upper-leg', right_hip: 'right-upper-leg', spine1: 'spine-lower',
      left_knee: 'left-lower-leg', right_knee: 'right-lower-leg', spine2: 'spine-middle',
      left_ankle: 'left-foot-ankle', right_ankle: 'right-foot-ankle', spine3: 'chest',
      left_foot: 'left-foot-ball', right_foot: 'right-foot-ball', neck: 'neck',
      left_collar: 'left-shoulder', right_collar: 'right-shoulder', head: 'head',
      left_shoulder: 'left-arm-upper', right_shoulder: 'right-arm-upper',
      left_elbow: 'left-arm-lower', right_elbow: 'right-arm-lower',
      left_wrist: 'left-hand-wrist', right_wrist: 'right-hand-wrist',
    });
    for (const name of PLATFORM_JOINTS) expect(SPEC_JOINTS).toContain(name);
    expect(new Set(PLATFORM_JOINTS).size).toBe(22);
  });

  it('reads each of our joints from its platform joint\'s pose in the reference space', () => {
    const joints = readPlatformBody(scriptedFrame(place), SPACE);
    expect(joints).toEqual(PLATFORM_JOINTS.map(place));
  });

  it('gives null, never NaN, when the body, a joint or a finite pose is missing', () => {
    const frame = scriptedFrame(place);
    expect(readPlatformBody({ ...frame, body: null }, SPACE)).toBeNull();
    expect(readPlatformBody({ getPose: frame.getPose }, SPACE)).toBeNull();
    expect(readPlatformBody(scriptedFrame(place, SPEC_JOINTS.filter((n) => n !== 'left-foot-ball')), SPACE)).toBeNull();
    expect(readPlatformBody(scriptedFrame((n) => (n === 'chest' ? undefined : place(n))), SPACE)).toBeNull();
    for (const bad of [NaN, Infinity]) {
      expect(readPlatformBody(scriptedFrame((n) => (n === 'head' ? [0, bad, 0] : place(n))), SPACE)).toBeNull();
    }
    // A joint we do not use may be missing.
    expect(readPlatformBody(scriptedFrame(place, SPEC_JOINTS.filter((n) => n !== 'spine-upper')), SPACE)).not.toBeNull();
  });

  it('says a session offers body tracking where the feature was granted or a body is there', () => {
    const frame = scriptedFrame(place);
    expect(offersBody(frame)).toBe(true);
    expect(offersBody({ ...frame, body: undefined })).toBe(false);
    expect(offersBody({ ...frame, body: null, session: { enabledFeatures: ['body-tracking'] } as unknown as XRSession })).toBe(true);
  });

  it('measures the mean joint distance', () => {
    const ours = skeleton.restPositions();
    expect(meanJointDistance(ours, ours.map((p) => [p[0] + 0.06, p[1], p[2] + 0.08] as Vec3))).toBeCloseTo(0.1, 12);
  });
});

describe('a body from its joint positions', () => {
  it('puts our skeleton\'s joints back where a pose of it put them', () => {
    const random = generator(16);
    const localRot = skeleton.offsets.map(() => eulerToMatrix([0, 1, 2].map(() => (random() - 0.5) * 120), 'XYZ'));
    const positions = skeleton.forwardKinematics(localRot, [0.2, 0.9, -0.4]).globalPos;
    const fitted = poseFromPositions(skeleton, positions);
    const back = skeleton.forwardKinematics(fitted.localRot, fitted.rootPos).globalPos;
    back.forEach((p, j) => p.forEach((v, i) => expect(Math.abs(v - positions[j][i])).toBeLessThan(1e-9)));
  });

  it('stays finite where joints coincide', () => {
    const fitted = poseFromPositions(skeleton, skeleton.names.map(() => [0, 1, 0] as Vec3));
    for (const m of fitted.localRot) for (const v of m) expect(Number.isFinite(v)).toBe(true);
  });
});

describe('the platform\'s body against ours, frame by frame', () => {
  it('compares in the room at the user\'s size, follows a body that comes and goes, and says which', () => {
    const scale = 0.9;  // the model's body is 0.9 × the user's
    const localRot = skeleton.offsets.map(() => eulerToMatrix([0, 0, 0], 'XYZ'));
    const ours = { localRot, rootPos: [0.1 * scale, 0.95 * scale, 0] as Vec3 };
    const room = skeleton.forwardKinematics(localRot, ours.rootPos).globalPos.map((p) => p.map((v) => v / scale) as Vec3);
    const moved = (name: string) => { const p = room[PLATFORM_JOINTS.indexOf(name)] ?? [0, 0, 0]; return [p[0], p[1] + 0.05, p[2]] as Vec3; };
    const comparison = new PlatformComparison();
    const granted = { enabledFeatures: ['body-tracking'] } as unknown as XRSession;
    const frame = { ...scriptedFrame(moved), session: granted } as unknown as XRFrame;
    const space = {} as XRReferenceSpace;
    const drawn = comparison.update(frame, space, ours, scale);
    expect(comparison.distanceCm).toBeCloseTo(5, 9);
    expect(comparison.label).toBe('body 5.0 cm from ours (mean of 22 joints)');
    // Drawn in the model's units, where ours is: its pelvis 5 cm × scale above ours.
    expect(drawn!.rootPos[1]).toBeCloseTo(ours.rootPos[1] + 0.05 * scale, 9);
    expect(comparison.update({ ...frame, body: null } as unknown as XRFrame, space, ours, scale)).toBeNull();
    expect(comparison.label).toBe('body not tracked this frame');
    expect(comparison.update(undefined, space, ours, scale)).toBeNull();  // no XR frame: still offered
    expect(comparison.label).toBe('body not tracked this frame');
    comparison.update({ ...scriptedFrame(moved), body: undefined } as unknown as XRFrame, space, ours, scale);
    expect(comparison.label).toBe('body tracking not offered by this browser');
    comparison.update(frame, space, null, scale);
    expect(comparison.label).toBe('body tracked; ours not yet synthesised');
  });
});
