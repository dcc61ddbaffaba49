/**
 * WebXR's poses → our three tracked joints, scaled to the model's body: the head from the viewer
 * pose, each wrist from the hand-tracking wrist joint when hands are tracked, else from the
 * controller's grip space. A pose the browser does not give (a controller asleep or gone, hands
 * out of view) is null: the live path holds, fades and eases it. Estimated poses
 * (`emulatedPosition`: a controller briefly out of the cameras' view, a 3-DoF headset's neck model)
 * are still the best reading there is, and are used. `readXrPoses` reads a frame; an app that reads
 * its own gives them to `FullBody.push`, and both go through `jointsFromXr`.
 */
import type { LiveSample } from '../live/TrackingResampler';
import { fromTransform, GRIP_TO_WRIST, HAND_WRIST_TO_WRIST, type Side, toJoint, type XrTransform, VIEWER_TO_HEAD } from './xrPoses';

/** A hand as WebXR tracks it: its controller's grip pose, or its tracked hand's wrist joint's pose. */
export type XrHand = { grip: XrTransform } | { wrist: XrTransform };

/** The viewer's and the hands' poses in a reference space; null where the browser gives none. */
export interface XrPoses { viewer: XrTransform | null; left: XrHand | null; right: XrHand | null }

export function readXrPoses(frame: XRFrame, space: XRReferenceSpace): XrPoses {
  const poses: XrPoses = { viewer: frame.getViewerPose(space)?.transform ?? null, left: null, right: null };
  for (const source of frame.session.inputSources) {
    if (source.handedness !== 'left' && source.handedness !== 'right') continue;
    const wristSpace = source.hand?.get('wrist');
    const wrist = wristSpace && frame.getJointPose ? frame.getJointPose(wristSpace, space) : undefined;
    const grip = !wristSpace && source.gripSpace ? frame.getPose(source.gripSpace, space) : undefined;
    if (wrist) poses[source.handedness] = { wrist: wrist.transform };
    else if (grip) poses[source.handedness] = { grip: grip.transform };
  }
  return poses;
}

/** The poses carried through their fixed offsets (xrPoses.ts) to the model's head and wrist joints. */
export function jointsFromXr(poses: XrPoses, scale: number): LiveSample['joints'] {
  const hand = (side: Side): LiveSample['joints'][number] => {
    const h = poses[side];
    if (!h) return null;
    return 'wrist' in h ? toJoint(fromTransform(h.wrist), HAND_WRIST_TO_WRIST[side], scale) : toJoint(fromTransform(h.grip), GRIP_TO_WRIST[side], scale);
  };
  return [poses.viewer && toJoint(fromTransform(poses.viewer), VIEWER_TO_HEAD, scale), hand('left'), hand('right')];
}

export function readXrFrame(frame: XRFrame, space: XRReferenceSpace, scale: number): LiveSample['joints'] {
  return jointsFromXr(readXrPoses(frame, space), scale);
}
