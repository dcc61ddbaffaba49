/**
 * The body in the scene: the synthesised body on the mannequin (or on a loaded avatar), the ghost
 * beside it (in XR, where the browser has body tracking, the platform's own body is a second one,
 * in another colour, in the same place), the spread view's faint bodies around it and the tracked
 * points' markers, in one group that BodyView places in the room (mirrored or first person in XR).
 * Draws each frame a source yields, error colours included, and keeps the orbit camera on the body.
 */
import * as THREE from 'three';
import type { GlbAvatar } from '../../lib/avatar/GlbAvatar';
import { Mannequin } from '../../lib/avatar/Mannequin';
import { defaultSkeleton as skeleton } from '../../lib/kinematics/skeleton';
import type { PoseFrame } from '../../lib/model/synthesis';
import { BodyView } from '../../lib/xr/BodyView';
import { FaintBodies } from '../avatar/FaintBodies';
import { TrackerMarkers } from '../avatar/TrackerMarkers';
import type { SourceFrame } from '../sources/Source';
import type { Settings } from './settings';
import type { Stage } from './Stage';

/** Where a ghost stands beside the body (model metres, the room's axes). */
export const GHOST_OFFSET = new THREE.Vector3(1.0, 0, 0);

export class BodyDisplay {
  readonly mannequin = new Mannequin(skeleton);
  /** The avatar loaded in place of the mannequin, if any. */
  avatar: GlbAvatar | null = null;
  readonly view: BodyView;
  /** The spread view's samples (SpreadView draws them). */
  readonly faint = new FaintBodies();
  private readonly ghost = new Mannequin(skeleton, { color: 0x8fb8ff, opacity: 0.35 });
  /** The platform's own body (WebXR body tracking), for comparison. */
  readonly platformGhost = new Mannequin(skeleton, { color: 0x7fe0a0, opacity: 0.35 });
  private readonly markers = new TrackerMarkers();
  private readonly root = new THREE.Group();
  // Recolouring touches every vertex: only when the shown pose or the switch changes, not every render frame.
  private coloured: { pose: PoseFrame | null; on: boolean } = { pose: null, on: true };

  constructor(private readonly stage: Stage) {
    // The body and its markers share one place in the room.
    this.root.add(this.mannequin, this.ghost, this.platformGhost, this.faint, this.markers);
    stage.scene.add(this.root);
    this.view = new BodyView(this.root);
  }

  /** Draws the body on `avatar` instead (of the mannequin, or of the avatar before it). */
  setAvatar(avatar: GlbAvatar): void {
    if (this.avatar) this.root.remove(this.avatar.root);
    this.avatar = avatar;
    this.root.add(avatar.root);
    this.mannequin.visible = false;
  }

  /** In first person the head is hidden: it would fill the view. */
  setHeadVisible(visible: boolean): void {
    this.mannequin.setHeadVisible(visible);
    this.platformGhost.setHeadVisible(visible);
    this.avatar?.setHeadVisible(visible);
  }

  /** Draws `frame`; with `follow`, the orbit camera's target moves with the body. */
  show(frame: SourceFrame, settings: Pick<Settings, 'ghost' | 'errorColours'>, follow: boolean): void {
    if (frame.tracking) this.markers.setTracking(frame.tracking, frame.confidence);
    const offset = settings.ghost === 'beside' ? GHOST_OFFSET : new THREE.Vector3();
    this.ghost.visible = !!frame.ghost && settings.ghost !== 'hidden';
    if (frame.ghost) {
      this.ghost.position.copy(offset);
      this.ghost.setPose(frame.ghost.localRot, frame.ghost.rootPos);
    }
    this.platformGhost.visible = !!frame.platform && settings.ghost !== 'hidden';
    if (frame.platform) {
      this.platformGhost.position.copy(offset);
      this.platformGhost.setPose(frame.platform.localRot, frame.platform.rootPos);
    }
    const { pose } = frame;
    this.mannequin.visible = !!pose && !this.avatar;
    if (!pose) return;
    this.mannequin.setPose(pose.localRot, pose.rootPos);
    this.avatar?.setPose(pose.localRot, pose.rootPos);
    if (frame.errors !== undefined) this.colour(frame.errors ? pose : null, frame.errors, settings.errorColours);
    if (follow) this.stage.follow(new THREE.Vector3(pose.rootPos[0] + (this.ghost.visible ? offset.x / 2 : 0), 0, pose.rootPos[2]));
  }

  /** Error colours for `pose` (null: plain colours), when they are not already on. */
  private colour(pose: PoseFrame | null, errors: number[] | null, on: boolean): void {
    if (pose !== this.coloured.pose || on !== this.coloured.on) this.mannequin.setErrors(on ? errors : null);
    this.coloured = { pose, on };
  }
}
