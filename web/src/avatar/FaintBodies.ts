/**
 * The spread view's bodies: one faint Mannequin per sample, coloured by each joint's spread on the
 * error colours' scale (ERROR_FULL_SCALE_M is full red), drawn in the body's group so that they
 * stand where it stands (and overlay it in XR).
 */
import * as THREE from 'three';
import { Mannequin } from '../../lib/avatar/Mannequin';
import { defaultSkeleton as skeleton } from '../../lib/kinematics/skeleton';
import type { PoseFrame } from '../../lib/model/synthesis';

const COLOR = 0xc8c0ff;
const OPACITY = 0.2;

export class FaintBodies extends THREE.Group {
  private readonly bodies: Mannequin[] = [];

  /** One body per pose (made at the first need, then kept), coloured by `spread` (m per joint). */
  setPoses(poses: PoseFrame[], spread: number[]): void {
    while (this.bodies.length < poses.length) {
      const body = new Mannequin(skeleton, { color: COLOR, opacity: OPACITY });
      this.bodies.push(body);
      this.add(body);
    }
    this.bodies.forEach((body, i) => {
      body.visible = i < poses.length;
      if (!body.visible) return;
      body.setPose(poses[i].localRot, poses[i].rootPos);
      body.setErrors(spread);
    });
    this.visible = true;
  }

  /** Moves them along the floor by (dx, dz): the shown body has walked on since their frame. */
  carry(dx: number, dz: number): void {
    this.position.set(dx, 0, dz);
  }

  hide(): void {
    this.visible = false;
  }

  /** How many are drawn. */
  drawn(): number {
    return this.visible ? this.bodies.filter((b) => b.visible).length : 0;
  }
}
