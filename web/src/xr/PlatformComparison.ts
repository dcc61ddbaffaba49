/**
 * Each XR frame, the platform's own body against ours: read where the session has body tracking,
 * compared joint for joint with ours in the room (both at the user's size, neither mirrored), and
 * given back as a pose of our skeleton for the second ghost. A body that comes and goes from frame
 * to frame is shown while it is there, and the HUD's line says which it is.
 */
import type { Vec3 } from '../../lib/kinematics/rotations';
import { defaultSkeleton as skeleton, NUM_JOINTS } from '../../lib/kinematics/skeleton';
import type { PoseFrame } from '../../lib/model/synthesis';
import { poseFromPositions } from '../kinematics/poseFromPositions';
import { type BodyFrame, meanJointDistance, offersBody, readPlatformBody } from './platformBody';

const scaled = (p: Vec3, s: number): Vec3 => [p[0] * s, p[1] * s, p[2] * s];

export class PlatformComparison {
  /** Whether the session has body tracking, as of its latest frame. */
  offered = false;
  /** The platform's body and ours this frame, in the room (metres); null where there is none. */
  theirs: Vec3[] | null = null;
  ours: Vec3[] | null = null;
  /** Their mean joint distance this frame (cm); null where either body is missing. */
  distanceCm: number | null = null;

  /** Reads `frame` against our `pose` (in the model's units: the room's times `scale`, the calibration);
   * returns the platform's body as a pose in the same units, to draw, or null. */
  update(frame: XRFrame | undefined, space: XRReferenceSpace | null, pose: PoseFrame | null, scale: number): PoseFrame | null {
    const bodyFrame = frame as (XRFrame & BodyFrame) | undefined;
    if (bodyFrame) this.offered = offersBody(bodyFrame);
    this.theirs = bodyFrame && space && this.offered ? readPlatformBody(bodyFrame, space) : null;
    this.ours = pose && skeleton.forwardKinematics(pose.localRot, pose.rootPos).globalPos.map((p) => scaled(p, 1 / scale));
    this.distanceCm = this.theirs && this.ours ? 100 * meanJointDistance(this.theirs, this.ours) : null;
    return this.theirs && poseFromPositions(skeleton, this.theirs.map((p) => scaled(p, scale)));
  }

  /** The HUD's line: said once, as a steady line, where the browser has no body tracking. */
  get label(): string {
    if (!this.offered) return 'body tracking not offered by this browser';
    if (!this.theirs) return 'body not tracked this frame';
    if (this.distanceCm === null) return 'body tracked; ours not yet synthesised';
    return `body ${this.distanceCm.toFixed(1)} cm from ours (mean of ${NUM_JOINTS} joints)`;
  }
}
