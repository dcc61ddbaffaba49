/**
 * A VRM avatar's humanoid (VRM 1.0's VRMC_vrm or VRM 0.x's VRM extension), read by @pixiv/three-vrm:
 * which bones are our joints comes from the file's own humanoid map, not from their names.
 * GlbAvatar poses the library's normalised bones (one rest frame for every VRM); the mesh is
 * skinned to the raw bones, which follow them here.
 */
import { type VRM, type VRMHumanBoneName, VRMLoaderPlugin, VRMUtils } from '@pixiv/three-vrm';
import * as THREE from 'three';
import type { GLTF, GLTFParser } from 'three/examples/jsm/loaders/GLTFLoader.js';
import type { Skeleton } from '../kinematics/skeleton';

/** Our joint → its VRM humanoid bone. */
const VRM_BONES: Record<string, VRMHumanBoneName> = {
  pelvis: 'hips', left_hip: 'leftUpperLeg', right_hip: 'rightUpperLeg', spine1: 'spine', left_knee: 'leftLowerLeg',
  right_knee: 'rightLowerLeg', spine2: 'chest', left_ankle: 'leftFoot', right_ankle: 'rightFoot', spine3: 'upperChest',
  left_foot: 'leftToes', right_foot: 'rightToes', neck: 'neck', left_collar: 'leftShoulder', right_collar: 'rightShoulder',
  head: 'head', left_shoulder: 'leftUpperArm', right_shoulder: 'rightUpperArm', left_elbow: 'leftLowerArm',
  right_elbow: 'rightLowerArm', left_wrist: 'leftHand', right_wrist: 'rightHand',
};
/** Spring bones move by the time since the last pose; a stall (a hidden tab) counts as this much, or they would fly off. */
const MAX_STEP_S = 0.1;

export class VrmRig {
  /** GLTFLoader's plugin that reads VRM files; a plain glTF loads as it would without it. */
  static readonly plugin = (parser: GLTFParser) => new VRMLoaderPlugin(parser);

  /** The normalised bones of our joints, in our order (null where the file has none): the ones to pose. */
  readonly posed: (THREE.Object3D | null)[];
  /** The raw bones, which the mesh is skinned to, in the same order. */
  readonly skinned: (THREE.Object3D | null)[];
  readonly version: string;
  private lastSeconds: number | null = null;

  private constructor(private readonly vrm: VRM, skeleton: Skeleton) {
    // VRM 0.x faces −Z: turned as its version says (GlbAvatar's turn by the hips then has nothing left to do).
    VRMUtils.rotateVRM0(vrm);
    this.posed = skeleton.names.map((j) => vrm.humanoid.getNormalizedBoneNode(VRM_BONES[j]));
    this.skinned = skeleton.names.map((j) => vrm.humanoid.getRawBoneNode(VRM_BONES[j]));
    this.version = vrm.meta.metaVersion === '0' ? 'VRM 0.x' : 'VRM 1.0';
  }

  /** The VRM that the plugin found in a loaded file; null for a plain glTF. */
  static from(gltf: GLTF, skeleton: Skeleton): VrmRig | null {
    const vrm = gltf.userData.vrm as VRM | undefined;
    return vrm ? new VrmRig(vrm, skeleton) : null;
  }

  /** The library's refusal of a VRM in the page's words; null when the error is not one. */
  static explain(err: Error): string | null {
    const missing = /humanoid bones are required but not exist: (.+)$/.exec(err.message);
    return missing ? `its VRM humanoid map has no bone for ${missing[1]}, which VRM requires` : null;
  }

  /**
   * Once the normalised bones are posed: the library turns the raw bones with them (and moves the
   * hips), each is put where its normalised bone stands (so the mesh takes the body's proportions),
   * then the VRM's own motion runs (spring bones, expressions, look-at). Its update turns the raw
   * bones again, to the same rotations.
   */
  follow(): void {
    this.vrm.humanoid.update();
    const at = new THREE.Vector3();
    this.skinned.forEach((bone, j) => {
      if (!bone) return;
      this.posed[j]!.getWorldPosition(at);
      bone.parent!.updateWorldMatrix(true, false);
      bone.position.copy(bone.parent!.worldToLocal(at));
      bone.updateMatrixWorld(true);
    });
    const seconds = performance.now() / 1000;
    // The first pose put the avatar on the body (moved, turned, scaled): its springs start at rest there.
    if (this.lastSeconds === null) this.vrm.springBoneManager?.reset();
    this.vrm.update(this.lastSeconds === null ? 0 : Math.min(seconds - this.lastSeconds, MAX_STEP_S));
    this.lastSeconds = seconds;
  }
}
