/**
 * The project's own avatar: an artist's-mannequin SkinnedMesh on the 22-joint skeleton, built by
 * code. Limbs are tapered tubes, the body's joints are balls (so bending never opens a seam),
 * and every vertex is skinned by linear blending: near a joint, half to each bone meeting there.
 */
import * as THREE from 'three';
import { mergeGeometries } from 'three/examples/jsm/utils/BufferGeometryUtils.js';
import type { Mat3, Vec3 } from '../kinematics/rotations';
import { defaultSkeleton, HEAD, NUM_JOINTS, type Skeleton } from '../kinematics/skeleton';

/** Radii (m) at the start and end of the bone from each joint's parent to it. */
const LIMB_RADII: Record<string, [number, number]> = {
  left_hip: [0, 0], right_hip: [0, 0], spine1: [0.115, 0.105], spine2: [0.105, 0.115], spine3: [0.12, 0.13],
  left_knee: [0.072, 0.052], right_knee: [0.072, 0.052], left_ankle: [0.05, 0.036], right_ankle: [0.05, 0.036],
  left_foot: [0.036, 0.03], right_foot: [0.036, 0.03], neck: [0.13, 0.06], left_collar: [0, 0], right_collar: [0, 0],
  head: [0.05, 0.045], left_shoulder: [0.05, 0.05], right_shoulder: [0.05, 0.05],
  left_elbow: [0.047, 0.038], right_elbow: [0.047, 0.038], left_wrist: [0.037, 0.029], right_wrist: [0.037, 0.029],
};
/** Ball radii at joints (m). */
const BALLS: Record<string, number> = {
  left_hip: 0.075, right_hip: 0.075, left_knee: 0.054, right_knee: 0.054, left_ankle: 0.038, right_ankle: 0.038,
  left_shoulder: 0.052, right_shoulder: 0.052, left_elbow: 0.041, right_elbow: 0.041, left_wrist: 0.031,
  right_wrist: 0.031, neck: 0.055, spine1: 0.11, spine2: 0.112, spine3: 0.125,
};
const BLEND = 0.18; // fraction of a limb's length over which it blends with the next bone

export const ERROR_FULL_SCALE_M = 0.15; // joint error that shows as full red

interface Part {
  geometry: THREE.BufferGeometry;
  bone: number;
  /** Bones to blend towards at the part's start and end (or −1), along `axis` from `from`. */
  startBone: number;
  endBone: number;
  from: THREE.Vector3;
  axis: THREE.Vector3;
  length: number;
  errorJoint: number;
}


function tube(a: THREE.Vector3, b: THREE.Vector3, r0: number, r1: number): THREE.BufferGeometry {
  const dir = new THREE.Vector3().subVectors(b, a);
  const g = new THREE.CylinderGeometry(r1, r0, dir.length(), 20, 8, true);
  g.applyQuaternion(new THREE.Quaternion().setFromUnitVectors(new THREE.Vector3(0, 1, 0), dir.clone().normalize()));
  g.translate((a.x + b.x) / 2, (a.y + b.y) / 2, (a.z + b.z) / 2);
  return g;
}

function ellipsoid(centre: THREE.Vector3, radii: Vec3): THREE.BufferGeometry {
  const g = new THREE.SphereGeometry(1, 24, 16);
  g.scale(...radii);
  g.translate(centre.x, centre.y, centre.z);
  return g;
}

function skin(part: Part): THREE.BufferGeometry {
  const g = part.geometry.index ? part.geometry.toNonIndexed() : part.geometry;
  g.deleteAttribute('uv');
  const pos = g.getAttribute('position');
  const index = new Uint16Array(pos.count * 4);
  const weight = new Float32Array(pos.count * 4);
  const v = new THREE.Vector3();
  for (let i = 0; i < pos.count; i++) {
    v.fromBufferAttribute(pos, i).sub(part.from);
    const s = part.length > 0 ? THREE.MathUtils.clamp(v.dot(part.axis) / part.length, 0, 1) : 0.5;
    let other = -1;
    let w = 0;
    if (s < BLEND && part.startBone >= 0) [other, w] = [part.startBone, 0.5 * (1 - s / BLEND)];
    else if (s > 1 - BLEND && part.endBone >= 0) [other, w] = [part.endBone, 0.5 * (1 - (1 - s) / BLEND)];
    index.set([part.bone, Math.max(other, 0), 0, 0], i * 4);
    weight.set([1 - w, w, 0, 0], i * 4);
  }
  g.setAttribute('skinIndex', new THREE.Uint16BufferAttribute(index, 4));
  g.setAttribute('skinWeight', new THREE.Float32BufferAttribute(weight, 4));
  g.setAttribute('errorJoint', new THREE.Float32BufferAttribute(new Float32Array(pos.count).fill(part.errorJoint), 1));
  return g;
}

function buildParts(skeleton: Skeleton): Part[] {
  const rest = skeleton.restPositions().map((p) => new THREE.Vector3(...p));
  const idx = (name: string) => skeleton.names.indexOf(name);
  const parts: Part[] = [];
  const zero = new THREE.Vector3();
  const up = new THREE.Vector3(0, 1, 0);
  const add = (geometry: THREE.BufferGeometry, bone: number, errorJoint = bone, blend?: { from: THREE.Vector3; to: THREE.Vector3; start: number; end: number }) => {
    const axis = blend ? new THREE.Vector3().subVectors(blend.to, blend.from) : up.clone();
    const length = blend ? axis.length() : 0;
    parts.push({ geometry, bone, errorJoint, startBone: blend?.start ?? -1, endBone: blend?.end ?? -1,
      from: blend?.from ?? zero, axis: axis.normalize(), length });
  };
  skeleton.parents.forEach((p, j) => {
    const radii = LIMB_RADII[skeleton.names[j]];
    if (p < 0 || !radii || radii[0] === 0) return;
    // The bone p → j turns with joint p; it blends into p's parent at its start and into j at its end.
    const startBone = skeleton.parents[p] >= 0 ? skeleton.parents[p] : -1;
    add(tube(rest[p], rest[j], radii[0], radii[1]), p, j, { from: rest[p], to: rest[j], start: startBone, end: j });
  });
  for (const [name, r] of Object.entries(BALLS)) {
    const j = idx(name);
    add(ellipsoid(rest[j], name.startsWith('spine') ? [r * 1.25, r * 0.75, r * 0.85] : [r, r, r]), j);
  }
  const pelvis = rest[0].clone().add(new THREE.Vector3(0, -0.04, 0.0));
  add(ellipsoid(pelvis, [0.145, 0.1, 0.1]), 0);
  const head = idx('head');
  add(ellipsoid(rest[head].clone().add(new THREE.Vector3(0, 0.085, 0.012)), [0.082, 0.108, 0.095]), head);
  for (const side of ['left', 'right']) {
    const sign = side === 'left' ? 1 : -1;
    const wrist = idx(`${side}_wrist`);
    add(ellipsoid(rest[wrist].clone().add(new THREE.Vector3(sign * 0.085, 0, 0)), [0.085, 0.022, 0.045]), wrist);
    const ankle = idx(`${side}_ankle`);
    const foot = idx(`${side}_foot`);
    const heel = rest[ankle].clone().add(new THREE.Vector3(0, -0.045, -0.03));
    const toe = rest[foot].clone().add(new THREE.Vector3(0, -0.01, 0.05));
    add(tube(heel, toe, 0.042, 0.034), ankle, foot, { from: heel, to: toe, start: -1, end: foot });
    add(ellipsoid(toe, [0.036, 0.03, 0.036]), foot);
  }
  return parts;
}

export interface MannequinOptions {
  color?: THREE.ColorRepresentation;
  opacity?: number;
}

/** A skinned mannequin whose bones follow poses of the 22-joint skeleton. */
export class Mannequin extends THREE.Group {
  readonly mesh: THREE.SkinnedMesh;
  readonly bones: THREE.Bone[];
  private readonly baseColor: THREE.Color;
  private readonly errorJoint: Float32Array;
  private readonly m4 = new THREE.Matrix4();

  constructor(skeleton: Skeleton = defaultSkeleton, options: MannequinOptions = {}) {
    super();
    this.bones = skeleton.offsets.map((o, j) => {
      const bone = new THREE.Bone();
      bone.name = skeleton.names[j];
      bone.position.set(...o);
      return bone;
    });
    skeleton.parents.forEach((p, j) => { if (p >= 0) this.bones[p].add(this.bones[j]); });
    const geometry = mergeGeometries(buildParts(skeleton).map(skin));
    geometry.computeVertexNormals();
    this.errorJoint = geometry.getAttribute('errorJoint').array as Float32Array;
    this.baseColor = new THREE.Color(options.color ?? 0xd8c3a5);
    const colors = new Float32Array(this.errorJoint.length * 3);
    for (let i = 0; i < this.errorJoint.length; i++) this.baseColor.toArray(colors, i * 3);
    geometry.setAttribute('color', new THREE.Float32BufferAttribute(colors, 3));
    const opacity = options.opacity ?? 1;
    const material = new THREE.MeshStandardMaterial({ vertexColors: true, roughness: 0.55, metalness: 0.05,
      transparent: opacity < 1, opacity, depthWrite: opacity >= 1 });
    this.mesh = new THREE.SkinnedMesh(geometry, material);
    this.mesh.castShadow = opacity >= 1;
    this.mesh.receiveShadow = true;
    this.mesh.add(this.bones[0]);
    this.mesh.bind(new THREE.Skeleton(this.bones));
    this.mesh.frustumCulled = false;
    this.add(this.mesh);
  }

  /** Local rotations (pelvis: world) and the pelvis position, as the model and FK define them. */
  setPose(localRot: Mat3[], rootPos: Vec3): void {
    for (let j = 0; j < NUM_JOINTS; j++) {
      const m = localRot[j];
      this.m4.set(m[0], m[1], m[2], 0, m[3], m[4], m[5], 0, m[6], m[7], m[8], 0, 0, 0, 0, 1);
      this.bones[j].quaternion.setFromRotationMatrix(this.m4);
    }
    this.bones[0].position.set(rootPos[0], rootPos[1], rootPos[2]);
  }

  /** Colours each part by its joint's position error (m): base colour at 0, red at full scale; null: none. */
  setErrors(errors: ArrayLike<number> | null): void {
    const color = this.mesh.geometry.getAttribute('color') as THREE.BufferAttribute;
    const red = new THREE.Color(0xe0352b);
    const c = new THREE.Color();
    for (let i = 0; i < this.errorJoint.length; i++) {
      const t = errors ? Math.min(1, errors[this.errorJoint[i]] / ERROR_FULL_SCALE_M) : 0;
      c.copy(this.baseColor).lerp(red, t).toArray(color.array as Float32Array, i * 3);
    }
    color.needsUpdate = true;
  }

  /** Hides the head (first person: it would fill the view) by shrinking its bone. */
  setHeadVisible(visible: boolean): void {
    this.bones[HEAD].scale.setScalar(visible ? 1 : 1e-3);
  }

  /** World positions of the 22 joints as three.js computes them (for tests and markers). */
  jointPositions(): Vec3[] {
    this.updateWorldMatrix(true, true);
    const v = new THREE.Vector3();
    return this.bones.map((b) => b.getWorldPosition(v).toArray() as Vec3);
  }
}
