/**
 * The platform's own body, for comparison with ours: the WebXR Body Tracking module
 * (https://immersive-web.github.io/body-tracking/; Meta Quest Browser) gives `XRFrame.body`, 83
 * joints the platform infers from the same headset and controllers. Each of our 22 joints takes the
 * platform joint at the same place of the body; only positions are compared (the platform's joint
 * axes are its own). Where the two skeletons differ in how many joints they have (four spine joints
 * to our three, several in each foot), ours takes the joint with the same role: the chest, where the
 * neck and shoulders hang from, is our spine3, and 'spine-upper' is left out.
 */
import type { Vec3 } from '../../lib/kinematics/rotations';
import { defaultSkeleton as skeleton } from '../../lib/kinematics/skeleton';

/** The feature descriptor a session asks for. */
export const BODY_TRACKING = 'body-tracking';

/** Our joint (skeleton.json's names) → the XRBodyJoint at the same place. */
const PLATFORM_JOINT: Record<string, string> = {
  pelvis: 'hips',
  left_hip: 'left-upper-leg', right_hip: 'right-upper-leg',  // the upper leg turns at the hip
  spine1: 'spine-lower',
  left_knee: 'left-lower-leg', right_knee: 'right-lower-leg',
  spine2: 'spine-middle',
  left_ankle: 'left-foot-ankle', right_ankle: 'right-foot-ankle',
  spine3: 'chest',
  left_foot: 'left-foot-ball', right_foot: 'right-foot-ball',  // our foot joint is at the ball of the foot
  neck: 'neck',
  left_collar: 'left-shoulder', right_collar: 'right-shoulder',  // the platform's "shoulder" is the clavicle
  head: 'head',
  left_shoulder: 'left-arm-upper', right_shoulder: 'right-arm-upper',
  left_elbow: 'left-arm-lower', right_elbow: 'right-arm-lower',
  left_wrist: 'left-hand-wrist', right_wrist: 'right-hand-wrist',
};

/** For each of our joints, in our order, its platform joint. */
export const PLATFORM_JOINTS: readonly string[] = skeleton.names.map((name) => PLATFORM_JOINT[name]);

/** What reading the platform's body needs of an XRFrame (its `body` is not in the WebXR typings). */
export interface BodyFrame {
  readonly body?: { get(joint: string): XRSpace | undefined } | null;
  getPose(space: XRSpace, baseSpace: XRSpace): { transform: { position: { x: number; y: number; z: number } } } | null | undefined;
}

/** Whether this session has body tracking: granted, or (where a browser does not list its features) a body there. */
export function offersBody(frame: BodyFrame & { session: XRSession }): boolean {
  return !!frame.session.enabledFeatures?.includes(BODY_TRACKING) || !!frame.body;
}

/** The platform's body on our 22 joints (metres, in `space`), or null when there is no body this
 * frame or any of the joints has no finite position. */
export function readPlatformBody(frame: BodyFrame, space: XRSpace): Vec3[] | null {
  const { body } = frame;
  if (!body) return null;
  const joints: Vec3[] = [];
  for (const name of PLATFORM_JOINTS) {
    const jointSpace = body.get(name);
    const p = jointSpace ? frame.getPose(jointSpace, space)?.transform.position : undefined;
    if (!p || !Number.isFinite(p.x) || !Number.isFinite(p.y) || !Number.isFinite(p.z)) return null;
    joints.push([p.x, p.y, p.z]);
  }
  return joints;
}

/** The mean distance (m) between the joints of two bodies given joint for joint. */
export function meanJointDistance(a: readonly Vec3[], b: readonly Vec3[]): number {
  let sum = 0;
  a.forEach((p, j) => { sum += Math.hypot(p[0] - b[j][0], p[1] - b[j][1], p[2] - b[j][2]); });
  return sum / a.length;
}
