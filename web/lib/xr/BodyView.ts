/**
 * Where the synthesised body stands in the room. Tracking reaches the model scaled to its body
 * (calibration), so the body is drawn at 1 / scale: in first person it then fills the user's own
 * place (look down: your legs); in the mirror it is reflected in a plane in front of the user, as a
 * mirror would show them (raise your right hand, the hand on that side rises).
 */
import * as THREE from 'three';

export type ViewMode = 'mirror' | 'first-person';

/** How far in front of the user's head the mirror stands. */
export const MIRROR_DISTANCE_M = 1.3;

export class BodyView {
  mode: ViewMode = 'mirror';
  private scale = 1;
  private readonly mirrorPoint = new THREE.Vector3(0, 0, -MIRROR_DISTANCE_M);
  private readonly mirrorNormal = new THREE.Vector3(0, 0, -1);

  /** `root` holds the avatar and the markers; its matrix is this view's. */
  constructor(readonly root: THREE.Object3D) {
    root.matrixAutoUpdate = false;
  }

  setScale(scale: number): void {
    this.scale = scale;
  }

  /** Puts the mirror in front of a head at `head` (room metres) facing `forward` (on the floor plane). */
  placeMirror(head: THREE.Vector3, forward: THREE.Vector3): void {
    this.mirrorNormal.set(forward.x, 0, forward.z).normalize();
    if (!(this.mirrorNormal.lengthSq() > 0.5)) this.mirrorNormal.set(0, 0, -1);
    this.mirrorPoint.set(head.x, 0, head.z).addScaledVector(this.mirrorNormal, MIRROR_DISTANCE_M);
  }

  toggle(): ViewMode {
    this.mode = this.mode === 'mirror' ? 'first-person' : 'mirror';
    return this.mode;
  }

  /** The body drawn where tracking puts it, unscaled: outside XR. */
  reset(): void {
    this.root.matrix.identity();
    this.root.matrixWorldNeedsUpdate = true;
  }

  update(): void {
    const m = this.root.matrix.makeScale(1 / this.scale, 1 / this.scale, 1 / this.scale);
    if (this.mode === 'mirror') {
      // Reflection in the plane through p with normal n: x' = x − 2 ((x − p) · n) n.
      const n = this.mirrorNormal;
      const d = 2 * this.mirrorPoint.dot(n);
      const reflect = new THREE.Matrix4().set(
        1 - 2 * n.x * n.x, -2 * n.x * n.y, -2 * n.x * n.z, d * n.x,
        -2 * n.y * n.x, 1 - 2 * n.y * n.y, -2 * n.y * n.z, d * n.y,
        -2 * n.z * n.x, -2 * n.z * n.y, 1 - 2 * n.z * n.z, d * n.z,
        0, 0, 0, 1);
      m.premultiply(reflect);
    }
    this.root.matrixWorldNeedsUpdate = true;
  }
}
