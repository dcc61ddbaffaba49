/**
 * One WebXR frame → our three tracked joints, scaled to the model's body: the head from the viewer
 * pose, each wrist from the hand-tracking wrist joint when hands are tracked, else from the
 * controller's grip space. A pose the browser does not give (a controller asleep or gone, hands
 * out of view) is null: the live path holds, fades and eases it. Estimated poses
 * (`emulatedPosition`: a controller briefly out of the cameras' view, a 3-DoF headset's neck model)
 * are still the best reading there is, and are used.
 */
import type { LiveSample } from '../live/TrackingResampler';
import { fromTransform, GRIP_TO_WRIST, HAND_WRIST_TO_WRIST, type Side, toJoint, VIEWER_TO_HEAD } from './xrPoses';

export function readXrFrame(frame: XRFrame, space: XRReferenceSpace, scale: number): LiveSample['joints'] {
  const viewer = frame.getViewerPose(space);
  const joints: LiveSample['joints'] = [
    viewer ? toJoint(fromTransform(viewer.transform), VIEWER_TO_HEAD, scale) : null, null, null];
  for (const source of frame.session.inputSources) {
    if (source.handedness !== 'left' && source.handedness !== 'right') continue;
    const side: Side = source.handedness;
    const wristSpace = source.hand?.get('wrist');
    const pose = wristSpace && frame.getJointPose ? frame.getJointPose(wristSpace, space)
      : source.gripSpace ? frame.getPose(source.gripSpace, space) : undefined;
    if (!pose) continue;
    const offset = wristSpace ? HAND_WRIST_TO_WRIST[side] : GRIP_TO_WRIST[side];
    joints[side === 'left' ? 1 : 2] = toJoint(fromTransform(pose.transform), offset, scale);
  }
  return joints;
}
