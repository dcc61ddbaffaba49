/**
 * WebXR poses → our tracked joints. WebXR reports the viewer (between the eyes, looking down -Z),
 * each controller's grip space (the fist's centre; X out of the palm's back for the right hand and
 * out of the palm for the left, -Z along the handle towards the thumb) and, for tracked hands,
 * the wrist joint (-Z towards the fingers, +Y out of the back of the hand). Our head joint sits
 * behind and below the eyes facing +Z, and our wrists have the T-pose's axes (fingers along the
 * arm, back of the hand up, thumb forward). Each mapping is a fixed rigid offset in the source's
 * own frame; `toSource` inverts it (the emulated headset is driven from joint trajectories).
 */
import { type Mat3, type Vec3, apply, axisRotation, fromRows, multiply, quatToMatrix, transpose } from '../kinematics/rotations';
import type { JointSample } from '../live/TrackingResampler';

export interface RigidOffset {
  /** The joint's axes in the source's frame (joint rotation = source rotation · rot). */
  rot: Mat3;
  /** Where the joint is, in the source's frame, metres. */
  pos: Vec3;
}

export type Side = 'left' | 'right';

/** Head joint: 10 cm below and 7 cm behind the eyes, turned to face the viewer's -Z. */
export const VIEWER_TO_HEAD: RigidOffset = { rot: axisRotation('Y', Math.PI), pos: [0, -0.1, 0.07] };

/** Wrist from the grip: 7 cm from the fist's centre back towards the forearm (grip +Y). */
export const GRIP_TO_WRIST: Record<Side, RigidOffset> = {
  left: { rot: fromRows([[0, -1, 0], [-1, 0, 0], [0, 0, -1]]), pos: [0, 0.07, 0] },
  right: { rot: fromRows([[0, 1, 0], [1, 0, 0], [0, 0, -1]]), pos: [0, 0.07, 0] },
};

/** Wrist from the hand-tracking wrist joint: the same point, other axes. */
export const HAND_WRIST_TO_WRIST: Record<Side, RigidOffset> = {
  left: { rot: fromRows([[0, 0, 1], [0, 1, 0], [-1, 0, 0]]), pos: [0, 0, 0] },
  right: { rot: fromRows([[0, 0, -1], [0, 1, 0], [1, 0, 0]]), pos: [0, 0, 0] },
};

/** Rigid transform `b`, given in `a`'s frame, in `a`'s parent's frame. */
export function compose(a: RigidOffset, b: RigidOffset): JointSample {
  const o = apply(a.rot, b.pos);
  return { rot: multiply(a.rot, b.rot), pos: [a.pos[0] + o[0], a.pos[1] + o[1], a.pos[2] + o[2]] };
}

export function invert(a: RigidOffset): JointSample {
  const rot = transpose(a.rot);
  return { rot, pos: apply(rot, a.pos).map((v) => -v) as Vec3 };
}

/** A joint with its position multiplied by `scale` (the calibration), its rotation as it is. */
export const scaledJoint = (s: JointSample, scale: number): JointSample => ({ rot: s.rot, pos: s.pos.map((v) => v * scale) as Vec3 });

/** A source pose (rotation and position in the world) carried through an offset to the joint. */
export function toJoint(source: JointSample, offset: RigidOffset, scale = 1): JointSample {
  return scaledJoint(compose(source, offset), scale);
}

/** The inverse of `toJoint`: where the device must be for the joint to be at `joint`. */
export function toSource(joint: JointSample, offset: RigidOffset, scale = 1): JointSample {
  return compose(scaledJoint(joint, 1 / scale), invert(offset));
}

/** A rigid pose as WebXR gives it (an XRRigidTransform: metres, and a unit quaternion), or as three.js
 * holds one (an Object3D's `position` and `quaternion`). */
export interface XrTransform {
  position: { x: number; y: number; z: number };
  orientation: { x: number; y: number; z: number; w: number };
}

/** A rigid transform as WebXR gives it (position and [x, y, z, w] orientation), as a joint sample. */
export function fromTransform(t: XrTransform): JointSample {
  const q = t.orientation;
  return { rot: quatToMatrix([q.x, q.y, q.z, q.w]), pos: [t.position.x, t.position.y, t.position.z] };
}
