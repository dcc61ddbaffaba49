/**
 * A user's own GLB or VRM avatar driven by the 22-joint poses. A VRM's bones are those its humanoid
 * map names (VrmRig); other files' are found by name for common rigs (Mixamo, Unreal mannequin /
 * Quaternius, VRM humanoid names). They are retargeted by rest-relative rotations: each mapped
 * bone's world rotation is ours times its bind rotation, after the bind pose is swung bone by bone
 * onto our T-pose (so A-posed rigs work too). Each mapped bone is also put at our joint, so the
 * avatar takes the body's proportions (its hands where the tracked hands are, its feet on the
 * floor); one uniform scale brings the rest of it (girth, hands, head) to the body's size, whatever
 * units and node transforms the file has.
 */
import * as THREE from 'three';
import { type GLTF, GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { identity, type Mat3, type Vec3 } from '../kinematics/rotations';
import { HEAD, NUM_JOINTS, type Skeleton } from '../kinematics/skeleton';
import { readGltfFile } from './gltfFile';
import type { VrmRig } from './VrmRig';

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
/** How far a T-posed avatar's mesh may reach from its pelvis (a body, with hair or props, reaches about 1.3 m). */
const MAX_REACH_M = 3;
export const REQUIRED_JOINTS = ['pelvis', 'spine1', 'head', 'left_hip', 'right_hip', 'left_knee', 'right_knee', 'left_ankle',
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
  private readonly bones: (THREE.Object3D | null)[];
  /** The bones the mesh follows: the posed ones, or a VRM's raw bones. */
  private readonly skinned: (THREE.Object3D | null)[];
  private readonly bindWorld: THREE.Quaternion[];

  private constructor(readonly root: THREE.Object3D, private readonly skeleton: Skeleton, bones: (THREE.Object3D | null)[], rigName: string,
    private readonly vrm: VrmRig | null) {
    this.bones = bones;
    this.skinned = vrm?.skinned ?? bones;
    this.rigName = rigName;
    this.mappedCount = bones.filter(Boolean).length;
    const world = (b: THREE.Object3D) => b.getWorldPosition(new THREE.Vector3());
    // glTF faces +Z, but some files (VRM 0.x) face −Z: turn the avatar about the vertical so that its
    // left hip is on our left (+X) before its bones are swung onto ours.
    root.updateMatrixWorld(true);
    const left = world(bones[1]!).sub(world(bones[2]!));
    root.rotateY(Math.atan2(left.z, left.x));
    root.updateMatrixWorld(true);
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
    // The file's units and node transforms all end in the bones' world positions: one uniform scale
    // brings its height (ankle to head along the mapped bones) to the body's.
    const chain = heightChain(skeleton, bones);
    const height = (at: (j: number) => THREE.Vector3) => chain.slice(1).reduce((sum, j, i) => sum + at(j).distanceTo(at(chain[i])), 0);
    const scale = height((j) => rest[j]) / height((j) => world(bones[j]!));
    if (!(scale > 0 && Number.isFinite(scale))) throw new Error('its skeleton has no height: the bones from ankle to head are at one point');
    root.scale.multiplyScalar(scale);
  }

  /** Reads a user's avatar file; throws what is wrong with it, in words for the page's status line. */
  static async load(file: Blob, skeleton: Skeleton): Promise<GlbAvatar> {
    const data = await readGltfFile(file);
    // The VRM library is loaded with the first avatar, not with the page.
    const { VrmRig } = await import('./VrmRig');
    let gltf: GLTF;
    try {
      gltf = await new GLTFLoader().register(VrmRig.plugin).parseAsync(data, '');
    } catch (err) {
      throw new Error(VrmRig.explain(err as Error) ?? `three.js's glTF loader stopped on it: ${(err as Error).message}`);
    }
    checkLoaded(gltf.scene);
    let mesh: THREE.SkinnedMesh | null = null;
    gltf.scene.traverse((o) => { if (!mesh && (o as THREE.SkinnedMesh).isSkinnedMesh) mesh = o as THREE.SkinnedMesh; });
    if (!mesh) throw new Error('the file has no skinned mesh');
    const all = (mesh as THREE.SkinnedMesh).skeleton.bones;
    const outside = all.find((b) => { let o: THREE.Object3D | null = b; while (o && o !== gltf.scene) o = o.parent; return !o; });
    if (outside) throw new Error(`its bone ${outside.name} is not in its scene (no node has it as a child)`);
    const vrm = VrmRig.from(gltf, skeleton);
    const byName = new Map(all.map((b) => [normaliseBoneName(b.name), b]));
    const bones = vrm?.posed ?? skeleton.names.map((name) => ALIASES[name].map((a) => byName.get(a)).find(Boolean) ?? null);
    const missing = REQUIRED_JOINTS.filter((name) => !bones[skeleton.names.indexOf(name)]);
    if (missing.length) throw new Error(`no bone found for ${missing.join(', ')} (bones: ${all.slice(0, 12).map((b) => b.name).join(', ')}…)`);
    const rig = vrm?.version ?? (all.some((b) => /^mixamorig/i.test(b.name)) ? 'Mixamo' : byName.has('thighl') ? 'Unreal mannequin' : 'humanoid');
    gltf.scene.traverse((o) => { if ((o as THREE.Mesh).isMesh) { o.castShadow = true; o.frustumCulled = false; } });
    const avatar = new GlbAvatar(gltf.scene, skeleton, bones, rig, vrm);
    avatar.checkDrivable();
    return avatar;
  }

  /**
   * Throws unless, in our T-pose, every mapped bone is on its joint (a node transform that collapses
   * space would keep it off) and the skinned mesh stays near the body (vertices or inverse bind
   * matrices that do not fit the skeleton would scatter it).
   */
  private checkDrivable(): void {
    const rest = this.skeleton.restPositions();
    this.setPose(rest.map(() => identity()), rest[0]);
    this.root.updateMatrixWorld(true);
    const j = this.jointPositions().findIndex((p, j) => p && !(Math.hypot(...p.map((v, i) => v - rest[j][i])) < 1e-3));
    if (j >= 0) throw new Error(`its bone ${this.skinned[j]!.name} cannot be put on the body's ${this.skeleton.names[j]}: a node transform above it collapses it`);
    const pelvis = new THREE.Vector3(...rest[0]);
    this.root.traverse((o) => {
      const mesh = o as THREE.SkinnedMesh;
      if (!mesh.isSkinnedMesh) return;
      mesh.computeBoundingBox();
      const box = mesh.boundingBox!.clone().applyMatrix4(mesh.matrixWorld);
      const reach = Math.max(box.min.distanceTo(pelvis), box.max.distanceTo(pelvis));
      if (!(reach < MAX_REACH_M)) throw new Error(`its skinned mesh ${mesh.name} reaches ${reach.toPrecision(3)} m from the pelvis: its vertices or inverse bind matrices do not fit its skeleton`);
    });
  }

  /** The pose in the space of the avatar's parent (the body's place in the room may mirror it). */
  setPose(localRot: Mat3[], rootPos: Vec3): void {
    const { globalRot, globalPos } = this.skeleton.forwardKinematics(localRot, rootPos);
    this.root.parent?.updateWorldMatrix(true, false);
    const space = this.root.parent?.matrixWorld ?? new THREE.Matrix4();
    const fromSpace = space.clone().invert();
    const q = new THREE.Quaternion();
    const parentRot = new THREE.Quaternion();
    const relative = new THREE.Matrix4();
    const [p, s, at] = [new THREE.Vector3(), new THREE.Vector3(), new THREE.Vector3()];
    for (let j = 0; j < NUM_JOINTS; j++) {
      const bone = this.bones[j];
      if (!bone) continue;
      bone.parent!.updateWorldMatrix(true, false);
      relative.multiplyMatrices(fromSpace, bone.parent!.matrixWorld).decompose(p, parentRot, s);
      mat3ToQuat(globalRot[j], q).multiply(this.bindWorld[j]);
      bone.quaternion.copy(parentRot.invert().multiply(q));
      bone.position.copy(bone.parent!.worldToLocal(at.set(...globalPos[j]).applyMatrix4(space)));
      bone.updateMatrixWorld(true);
    }
    this.vrm?.follow();
  }

  /** Hides the head (first person: it would fill the view) by shrinking its bone. */
  setHeadVisible(visible: boolean): void {
    this.skinned[HEAD]?.scale.setScalar(visible ? 1 : 1e-3);
  }

  /** World positions of the mapped bones, in our joint order (null where unmapped). */
  jointPositions(): (Vec3 | null)[] {
    this.root.updateWorldMatrix(true, true);
    return this.skinned.map((b) => (b ? (b.getWorldPosition(new THREE.Vector3()).toArray() as Vec3) : null));
  }
}


/** The child of j along the body's main chain that the rig has (spine before the hips and arms). */
function firstMappedChild(skeleton: Skeleton, bones: (THREE.Object3D | null)[], j: number): number {
  const kids = skeleton.parents.map((p, c) => (p === j ? c : -1)).filter((c) => c >= 0);
  const preferred = kids.find((c) => skeleton.names[c].startsWith('spine') || skeleton.names[c] === 'neck') ?? kids[0];
  return preferred !== undefined && bones[preferred] ? preferred : -1;
}

/**
 * What the loader takes as it comes but would leave parts of the avatar missing or scattered: a NaN
 * or infinity in a transform, vertex or bind matrix, or a vertex weighted to a joint its skin lacks.
 */
function checkLoaded(scene: THREE.Object3D): void {
  scene.updateMatrixWorld(true);
  scene.traverse((o) => {
    const { geometry, skeleton } = o as THREE.SkinnedMesh;
    const finite = o.matrixWorld.elements.every(Number.isFinite) && Object.values(geometry?.attributes ?? {}).every((a) => everyComponent(a, Number.isFinite))
      && (skeleton?.boneInverses ?? []).every((m) => m.elements.every(Number.isFinite));
    if (!finite) throw new Error(`${o.name || 'a node'} has numbers that are not finite (NaN or infinite)`);
    const joints = skeleton && geometry.getAttribute('skinIndex');
    if (joints && !everyComponent(joints, (j) => j < skeleton.bones.length)) throw new Error(`${o.name || 'a mesh'} has vertices weighted to joints its skin (${skeleton.bones.length} joints) does not have`);
  });
}

/** Read through the attribute, not its array: an interleaved attribute shares its array with others. */
function everyComponent(a: THREE.BufferAttribute | THREE.InterleavedBufferAttribute, ok: (v: number) => boolean): boolean {
  for (let i = 0; i < a.count; i++) for (let c = 0; c < a.itemSize; c++) if (!ok(a.getComponent(i, c))) return false;
  return true;
}

/** The mapped joints from the left ankle up to the pelvis and on to the head. */
function heightChain(skeleton: Skeleton, bones: (THREE.Object3D | null)[]): number[] {
  const up = (j: number) => { const path = []; for (; j >= 0; j = skeleton.parents[j]) if (bones[j]) path.push(j); return path; };
  return [...up(skeleton.names.indexOf('left_ankle')), ...up(HEAD).reverse().slice(1)];
}
