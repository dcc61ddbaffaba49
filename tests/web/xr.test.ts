// The WebXR mapping (poses → joints, calibration, the mirror) and the live session's recording.
import * as THREE from 'three';
import { describe, expect, it } from 'vitest';
import { apply, eulerToMatrix, identity, type Mat3, multiply, transpose, type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton as skeleton, HEAD } from '../../web/lib/kinematics/skeleton';
import { RollingStats } from '../../web/lib/live/RollingStats';
import { BodyView, MIRROR_DISTANCE_M } from '../../web/lib/xr/BodyView';
import { CalibrationError, calibrationScale, standingHeadHeight } from '../../web/lib/xr/calibration';
import { GRIP_TO_WRIST, HAND_WRIST_TO_WRIST, toJoint, toSource, VIEWER_TO_HEAD } from '../../web/lib/xr/xrPoses';
import { SessionRecorder } from '../../web/src/live/SessionRecorder';
import { parseRecording, RecordingError, writeRecording } from '../../web/src/recording/recording';
import { XrPanel } from '../../web/src/xr/XrPanel';

const column = (m: Mat3, c: number): Vec3 => [m[c], m[3 + c], m[6 + c]];
function expectVec(a: ArrayLike<number>, b: ArrayLike<number>, tol = 1e-9) {
  for (let i = 0; i < b.length; i++) expect(Math.abs(a[i] - b[i])).toBeLessThan(tol);
}

describe('WebXR poses to joints', () => {
  it('every offset is a proper rotation, and toSource inverts toJoint', () => {
    const source = { rot: eulerToMatrix([20, -35, 50], 'XYZ'), pos: [0.3, 1.4, -0.7] as Vec3 };
    for (const offset of [VIEWER_TO_HEAD, GRIP_TO_WRIST.left, GRIP_TO_WRIST.right, HAND_WRIST_TO_WRIST.left, HAND_WRIST_TO_WRIST.right]) {
      expectVec(multiply(offset.rot, transpose(offset.rot)), identity());
      const back = toSource(toJoint(source, offset, 0.9), offset, 0.9);
      expectVec(back.rot, source.rot);
      expectVec(back.pos, source.pos);
    }
  });

  it('the viewer looking down -Z gives a head joint facing -Z, below and behind the eyes', () => {
    const head = toJoint({ rot: identity(), pos: [0, 1.7, 0] }, VIEWER_TO_HEAD);
    expectVec(column(head.rot, 2), [0, 0, -1]);  // the head joint's forward (+Z) is the viewer's -Z
    expectVec(column(head.rot, 1), [0, 1, 0]);
    expect(head.pos[1]).toBeLessThan(1.7);
    expect(head.pos[2]).toBeGreaterThan(0);  // behind: the user faces -Z
  });

  it('the grip axes map to the wrist as the WebXR grip space defines them', () => {
    for (const side of ['left', 'right'] as const) {
      const w = GRIP_TO_WRIST[side].rot;  // wrist axes in grip coordinates
      const fingers = column(w, 0).map((v) => (side === 'left' ? v : -v));  // left fingers +X, right -X
      const backOfHand = column(w, 1);
      const thumb = column(w, 2);
      expectVec(thumb, [0, 0, -1]);  // the thumb lies along the handle, towards -Z
      expectVec(backOfHand, side === 'right' ? [1, 0, 0] : [-1, 0, 0]);  // +X out of the right hand's back
      expectVec(fingers, [0, -1, 0]);  // the knuckles lie across the handle
    }
  });

  it('the hand-tracking wrist joint maps its -Z (towards the fingers) and +Y (back of the hand)', () => {
    for (const side of ['left', 'right'] as const) {
      const w = HAND_WRIST_TO_WRIST[side].rot;
      const fingers = column(w, 0).map((v) => (side === 'left' ? v : -v));
      expectVec(fingers, [0, 0, -1]);
      expectVec(column(w, 1), [0, 1, 0]);
    }
  });
});

describe('calibration', () => {
  it('scales a user to the model by head height, and refuses heights no standing person has', () => {
    const model = standingHeadHeight(skeleton);
    expect(model).toBeGreaterThan(1.2);
    expect(model).toBeLessThan(1.9);
    expect(model).toBeCloseTo(skeleton.restPositions()[HEAD][1] - Math.min(...skeleton.restPositions().map((p) => p[1])), 9);
    expect(calibrationScale(model * 1.1, skeleton)).toBeCloseTo(1 / 1.1, 9);
    expect(() => calibrationScale(0.6, skeleton)).toThrow(CalibrationError);
    expect(() => calibrationScale(0.6, skeleton)).toThrow(/0\.60 m above the floor; stand up straight/);
    expect(() => calibrationScale(NaN, skeleton)).toThrow(/nowhere/);
  });
});

describe('the body in the room', () => {
  it('the mirror reflects the body in a plane in front of the user, at 1 / scale', () => {
    const root = new THREE.Group();
    const view = new BodyView(root);
    view.setScale(0.8);
    view.placeMirror(new THREE.Vector3(1, 1.6, 2), new THREE.Vector3(0, -0.3, -2));  // facing -Z, head tilted down
    view.update();
    const plane = 2 - MIRROR_DISTANCE_M;
    // A point at the user's own feet, in model units, appears behind the mirror by the same distance.
    const feet = new THREE.Vector3(1 * 0.8, 0, 2 * 0.8).applyMatrix4(root.matrix);
    expectVec(feet.toArray(), [1, 0, 2 * plane - 2], 1e-9);
    expect(root.matrix.determinant()).toBeLessThan(0);  // a reflection: left and right swap as in a mirror
    view.toggle();
    view.update();
    expectVec(new THREE.Vector3(0.8, 0.8, 0.8).applyMatrix4(root.matrix).toArray(), [1, 1, 1], 1e-9);
  });

  it('the in-VR panel stands beside the mirror on the side away from the ghost, whichever way the user faces', () => {
    const panel = new THREE.Object3D();  // the placing alone (the panel's canvas needs a DOM)
    const ghost = new THREE.Vector3(1, 0, 0);
    for (const z of [1, -1]) {
      const mirror = new THREE.Vector3(0, 1.5, -1.3 * z);
      XrPanel.prototype.place.call(panel as XrPanel, mirror, new THREE.Vector3(0, 1.5, 0), ghost);
      expect(panel.position.x).toBeCloseTo(-0.75, 9);
      expect(panel.position.z).toBeCloseTo(mirror.z, 9);
    }
  });
});

describe('live session recording', () => {
  it('round-trips tracking and the synthesised body through the recording format', () => {
    const recorder = new SessionRecorder(30);
    const pose = { localRot: skeleton.offsets.map((_, j) => eulerToMatrix([j, 2 * j, -j], 'XYZ')), rootPos: [0.1, 0.9, -0.2] as Vec3 };
    const frame = (t: number) => ({
      rot: [eulerToMatrix([0, 10 * t, 0], 'XYZ'), identity(), eulerToMatrix([0, 0, 90], 'XYZ')] as [Mat3, Mat3, Mat3],
      pos: [[t, 1.6, 0], [0.3, 1.0, t], [-0.3, 1.0, 0]] as [Vec3, Vec3, Vec3],
    });
    recorder.add(frame(0), pose);  // not recording yet: dropped
    recorder.start();
    recorder.add(frame(0.5), null);  // no pose synthesised yet: not kept
    for (let f = 0; f < 5; f++) recorder.add(frame(f / 30), pose);
    const rec = parseRecording(recorder.toJson('test'));
    expect(rec.frames).toBe(5);
    expect(rec.groundTruth).toBeUndefined();
    expectVec(rec.tracking[4].pos[0], frame(4 / 30).pos[0], 1e-5);
    expectVec(apply(rec.tracking[4].rot[0], [0, 0, 1]), apply(frame(4 / 30).rot[0], [0, 0, 1]), 1e-4);
    expectVec(rec.synthesis!.rootPos[2], pose.rootPos, 1e-5);
    rec.synthesis!.localRot[3].forEach((m, j) => expectVec(m, pose.localRot[j], 1e-4));
  });

  it('refuses to write a recording of fewer than two frames', () => {
    expect(() => writeRecording({ fps: 30, source: '', licence: '', tracking: [] })).toThrow(RecordingError);
  });
});

describe('rolling statistics', () => {
  it('gives nearest-rank percentiles of the last N values and ignores non-finite ones', () => {
    const stats = new RollingStats(100);
    for (let i = 1; i <= 200; i++) stats.add(i);
    stats.add(NaN);
    expect(stats.count).toBe(100);
    expect(stats.percentile(50)).toBe(150);
    expect(stats.percentile(95)).toBe(195);
    expect(new RollingStats().percentile(50)).toBeNaN();
  });
});
