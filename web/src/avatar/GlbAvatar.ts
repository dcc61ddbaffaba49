/**
 * A user's own GLB avatar driven by the 22-joint poses. Its bones are found by name for common
 * rigs (Mixamo, Unreal mannequin / Quaternius, VRM humanoid) and retargeted by rest-relative
 * rotations: each mapped bone's world rotation is ours times its bind rotation, after the bind
 * pose is swung bone by bone onto our T-pose (so A-posed rigs work too).
 */
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import type { Mat3, Vec3 } from '../kinematics/rotations';
import { HEAD, NUM_JOINTS, type Skeleton } from '../kinematics/skeleton';

/** Our joint → bone names used by common rigs, compared lower-case without separators or prefixes. */
const ALIASES: Record<string, string[]> = {
  pelvis: ['hips', 'pelvis', 'hip'],
  left_hip: ['leftupleg', 'thighl', 'leftupperleg', 'leftthigh'],
  right_hip: ['rightupleg', 'thighr', 'rightupperleg', 'rightthigh'],
  spine1: ['spine', 'spine01'],
  left_knee: ['leftleg', 'calfl', 'leftlowerleg', 'leftshin'],
  right_knee: ['rightleg', 'calfr', 'rightlowerleg', 'rightshin'],
  spine2: ['spine1', 'spine02', 'chest'],
  left_ankle: ['leftfoot', 'footl'],
  right_ankle: ['rightfoot', 'footr'],
  spine3: ['spine2', 'spine03', 'upperchest'],
  left_foot: ['lefttoebase', 'balll', 'lefttoes'],
  right_foot: ['righttoebase', 'ballr', 'righttoes'],
  neck: ['neck', 'neck01'],
  left_collar: ['leftshoulder', 'claviclel'],
  right_collar: ['rightshoulder', 'clavicler'],
  head: ['head'],
  left_shoulder: ['leftarm', 'upperarml', 'leftupperarm'],
  right_shoulder: ['rightarm', 'upperarmr', 'rightupperarm'],
  left_elbow: ['leftforearm', 'lowerarml', 'leftlowerarm'],
  right_elbow: ['rightforearm', 'lowerarmr', 'rightlowerarm'],
  left_wrist: ['lefthand', 'handl'],
  right_wrist: ['righthand', 'handr'],
};
const REQUIRED = ['pelvis', 'spine1', 'head', 'left_hip', 'right_hip', 'left_knee', 'right_knee', 'left_ankle',
  'right_ankle', 'left_shoulder', 'right_shoulder', 'left_elbow', 'right_elbow', 'left_wrist', 'right_wrist'];

/** "mixamorig:LeftUpLeg" → "leftupleg", VRoid's "J_Bip_L_UpperLeg" → "leftupperleg", "thigh_l" → "thighl". */
export function normaliseBoneName(name: string): string {
  return name.toLowerCase().replace(/^mixamorig\d*[:_]?/, '').replace(/^j_bip_l_/, 'left').replace(/^j_bip_r_/, 'right')
    .replace(/^(j_bip_c_|def-|bip01)/, '').replace(/[^a-z0-9]/g, '');
}

function mat3ToQuat(m: Mat3, out: THREE.Quaternion): THREE.Quaternion {
  const m4 = new THREE.Matrix4().set(m[0], m[1], m[2], 0, m[3], m[4], m[5], 0, m[6], m[7], m[8], 0, 0, 0, 0, 1);
  return out.setFromRotationMatrix(m4);
}

export class GlbAvatar {
  readonly mappedCount: number;
  readonly rigName: string;
  private readonly bones: (THREE.Bone | null)[];
  private readonly bindWorld: THREE.Quaternion[];
  private readonly hipsBind: THREE.Vector3;
  private readonly scale: number;
  private readonly restRoot: THREE.Vector3;

  private constructor(readonly root: THREE.Object3D, private readonly skeleton: Skeleton, bones: (THREE.Bone | null)[], rigName: string) {
    this.bones = bones;
    this.rigName = rigName;
    this.mappedCount = bones.filter(Boolean).length;
    root.updateMatrixWorld(true);
    const world = (b: THREE.Object3D) => b.getWorldPosition(new THREE.Vector3());
    const rest = skeleton.restPositions().map((p) => new THREE.Vector3(...p));
    // Swing each mapped bone so that it points along our T-pose bone to its first mapped child.
    const swing: THREE.Quaternion[] = [];
    for (let j = 0; j < NUM_JOINTS; j++) {
      const child = firstMappedChild(skeleton, bones, j);
      const b = bones[j];
      if (b && child >= 0) {
        const theirs = world(bones[child]!).sub(world(b)).normalize();
        const ours = rest[child].clone().sub(rest[j]).normalize();
        swing.push(new THREE.Quaternion().setFromUnitVectors(theirs, ours));
      } else {
        swing.push(skeleton.parents[j] >= 0 ? swing[skeleton.parents[j]].clone() : new THREE.Quaternion());
      }
    }
    this.bindWorld = bones.map((b, j) => (b ? swing[j].clone().multiply(b.getWorldQuaternion(new THREE.Quaternion())) : new THREE.Quaternion()));
    const hips = bones[0]!;
    this.hipsBind = world(hips);
    const theirLeg = world(bones[4]!).distanceTo(world(bones[1]!)) + world(bones[7]!).distanceTo(world(bones[4]!));
    const ourLeg = rest[4].distanceTo(rest[1]) + rest[7].distanceTo(rest[4]);
    this.scale = theirLeg / ourLeg;
    this.restRoot = rest[0];
  }

  static async load(data: ArrayBuffer, skeleton: Skeleton): Promise<GlbAvatar> {
    const gltf = await new GLTFLoader().parseAsync(data, '');
    let mesh: THREE.SkinnedMesh | null = null;
    gltf.scene.traverse((o) => { if (!mesh && (o as THREE.SkinnedMesh).isSkinnedMesh) mesh = o as THREE.SkinnedMesh; });
    if (!mesh) throw new Error('the file has no skinned mesh');
    const all = (mesh as THREE.SkinnedMesh).skeleton.bones;
    const byName = new Map(all.map((b) => [normaliseBoneName(b.name), b]));
    const bones = skeleton.names.map((name) => ALIASES[name].map((a) => byName.get(a)).find(Boolean) ?? null);
    const missing = REQUIRED.filter((name) => !bones[skeleton.names.indexOf(name)]);
    if (missing.length) throw new Error(`no bone found for ${missing.join(', ')} (bones: ${all.slice(0, 12).map((b) => b.name).join(', ')}…)`);
    const rig = all.some((b) => /^mixamorig/i.test(b.name)) ? 'Mixamo' : byName.has('thighl') ? 'Unreal mannequin' : 'humanoid';
    gltf.scene.traverse((o) => { if ((o as THREE.Mesh).isMesh) { o.castShadow = true; o.frustumCulled = false; } });
    return new GlbAvatar(gltf.scene, skeleton, bones, rig);
  }

  /** The pose in the space of the avatar's parent (the body's place in the room may mirror it). */
  setPose(localRot: Mat3[], rootPos: Vec3): void {
    const globalRot = this.skeleton.forwardKinematics(localRot, rootPos).globalRot;
    this.root.parent?.updateWorldMatrix(true, false);
    const space = this.root.parent?.matrixWorld ?? new THREE.Matrix4();
    const fromSpace = space.clone().invert();
    const q = new THREE.Quaternion();
    const parentRot = new THREE.Quaternion();
    const relative = new THREE.Matrix4();
    const [p, s] = [new THREE.Vector3(), new THREE.Vector3()];
    for (let j = 0; j < NUM_JOINTS; j++) {
      const bone = this.bones[j];
      if (!bone) continue;
      bone.parent!.updateWorldMatrix(true, false);
      relative.multiplyMatrices(fromSpace, bone.parent!.matrixWorld).decompose(p, parentRot, s);
      mat3ToQuat(globalRot[j], q).multiply(this.bindWorld[j]);
      bone.quaternion.copy(parentRot.invert().multiply(q));
      if (j === 0) {
        const target = new THREE.Vector3(...rootPos).sub(this.restRoot).multiplyScalar(this.scale).add(this.hipsBind).applyMatrix4(space);
        bone.position.copy(bone.parent!.worldToLocal(target));
      }
      bone.updateMatrixWorld(true);
    }
  }

  /** Hides the head (first person: it would fill the view) by shrinking its bone. */
  setHeadVisible(visible: boolean): void {
    this.bones[HEAD]?.scale.setScalar(visible ? 1 : 1e-3);
  }

  /** World positions of the mapped bones, in our joint order (null where unmapped). */
  jointPositions(): (Vec3 | null)[] {
    this.root.updateWorldMatrix(true, true);
    return this.bones.map((b) => (b ? (b.getWorldPosition(new THREE.Vector3()).toArray() as Vec3) : null));
  }
}


/** The child of j along the body's main chain that the rig has (spine before the hips and arms). */
function firstMappedChild(skeleton: Skeleton, bones: (THREE.Bone | null)[], j: number): number {
  const kids = skeleton.parents.map((p, c) => (p === j ? c : -1)).filter((c) => c >= 0);
  const preferred = kids.find((c) => skeleton.names[c].startsWith('spine') || skeleton.names[c] === 'neck') ?? kids[0];
  return preferred !== undefined && bones[preferred] ? preferred : -1;
}
