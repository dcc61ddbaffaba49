/** The three tracked points drawn as a headset and two controllers, posed by the tracking. */
import * as THREE from 'three';
import type { TrackingFrame } from '../../lib/kinematics/features';

export class TrackerMarkers extends THREE.Group {
  private readonly items: THREE.Object3D[];
  private readonly materials: THREE.MeshStandardMaterial[];
  private readonly m4 = new THREE.Matrix4();

  constructor() {
    super();
    this.materials = [0, 1, 2].map(() => new THREE.MeshStandardMaterial({ color: 0x3c8dde, roughness: 0.4, emissive: 0x0b2a4a, transparent: true }));
    const headset = new THREE.Mesh(new THREE.BoxGeometry(0.18, 0.09, 0.1), this.materials[0]);
    headset.geometry.translate(0, 0.04, 0.1); // in front of the eyes, ahead of the head joint
    const controller = (material: THREE.Material) => {
      const g = new THREE.CylinderGeometry(0.018, 0.024, 0.12, 12);
      g.rotateX(Math.PI / 2);
      const ring = new THREE.TorusGeometry(0.04, 0.007, 8, 24);
      ring.translate(0, 0.0, 0.07);
      const group = new THREE.Group();
      group.add(new THREE.Mesh(g, material), new THREE.Mesh(ring, material));
      return group;
    };
    this.items = [headset, controller(this.materials[1]), controller(this.materials[2])];
    this.add(...this.items);
  }

  /** Poses the markers; `confidence` (1 tracked … 0 lost) fades and reddens a marker whose joint is lost. */
  setTracking(frame: TrackingFrame, confidence: ArrayLike<number> = [1, 1, 1]): void {
    this.items.forEach((item, k) => {
      const m = frame.rot[k];
      const p = frame.pos[k];
      this.m4.set(m[0], m[1], m[2], p[0], m[3], m[4], m[5], p[1], m[6], m[7], m[8], p[2], 0, 0, 0, 1);
      this.m4.decompose(item.position, item.quaternion, item.scale);
      const c = confidence[k];
      this.materials[k].opacity = 0.25 + 0.75 * c;
      this.materials[k].color.setHex(c < 1 ? 0xe0552b : 0x3c8dde);
    });
  }
}
