// A user's GLB avatar, read in node by three's own GLTFLoader: placed on the body whatever the file's
// units and node transforms (issue 15 §6), VRM 1.0 and 0.x files by their humanoid map (issue 16 §2),
// and a seeded fuzz of bad files (issue 15 §3), each of which must be refused with a message saying
// what is wrong, or load as a whole, drivable avatar.
import { existsSync, readFileSync } from 'node:fs';
import * as THREE from 'three';
import { describe, expect, it, vi } from 'vitest';
import { GlbAvatar, REQUIRED_JOINTS } from '../../web/lib/avatar/GlbAvatar';
import { MAX_AVATAR_BYTES } from '../../web/lib/avatar/gltfFile';
import { Mannequin } from '../../web/lib/avatar/Mannequin';
import { identity, type Vec3 } from '../../web/lib/kinematics/rotations';
import { defaultSkeleton as skeleton, HEAD, NUM_JOINTS } from '../../web/lib/kinematics/skeleton';
import { BodyView } from '../../web/lib/xr/BodyView';
import { parseRecording } from '../../web/src/recording/recording';
import { generator, pick } from './seeded';

// Node has no image decoder: a texture becomes a 1×1 placeholder (what is tested is the skeleton
// and the mesh). GLTFLoader also reads URL from `self`, which in node is globalThis, and its
// FileLoader (data: URIs) reports progress with the DOM's ProgressEvent, which node lacks.
vi.stubGlobal('self', globalThis);
vi.stubGlobal('createImageBitmap', async () => ({ width: 1, height: 1, close() {} }));
vi.stubGlobal('ProgressEvent', class extends Event {
  readonly lengthComputable: boolean;
  readonly loaded: number;
  readonly total: number;
  constructor(type: string, init: ProgressEventInit = {}) {
    super(type);
    [this.lengthComputable, this.loaded, this.total] = [init.lengthComputable ?? false, init.loaded ?? 0, init.total ?? 0];
  }
});

const QUATERNIUS = '../shared/avatar/quaternius-human-male.glb';
// Its bones for our 22 joints, in our order (../shared/avatar/README.md).
const QUATERNIUS_BONES = ['pelvis', 'thigh_l', 'thigh_r', 'spine_01', 'calf_l', 'calf_r', 'spine_02', 'foot_l', 'foot_r', 'spine_03',
  'ball_l', 'ball_r', 'neck_01', 'clavicle_l', 'clavicle_r', 'head', 'upperarm_l', 'upperarm_r', 'lowerarm_l', 'lowerarm_r', 'hand_l', 'hand_r'];
const MIXAMO_BONES = ['Hips', 'LeftUpLeg', 'RightUpLeg', 'Spine', 'LeftLeg', 'RightLeg', 'Spine1', 'LeftFoot', 'RightFoot', 'Spine2',
  'LeftToeBase', 'RightToeBase', 'Neck', 'LeftShoulder', 'RightShoulder', 'Head', 'LeftArm', 'RightArm', 'LeftForeArm', 'RightForeArm',
  'LeftHand', 'RightHand'].map((n) => `mixamorig:${n}`);
// Each mapped bone is put on its joint, so what is left is rounding (measured: under 1e-15 m; 97 to
// 117 cm before the fix). 2 mm, as the mannequin's own bones are held to in the browser test.
const BONE_TOLERANCE_M = 0.002;
// The avatar's soles against the mannequin's in the same frame: its shoes are not the mannequin's
// feet (measured 0.2 to 3.5 cm apart over the idle and salsa clips; 99 to 106 cm before the fix).
const SOLE_TOLERANCE_M = 0.05;
// A VRM's bones, turned through the library's normalised rig, against the same rig's read by names:
// rounding and the file's own slight non-uniform scales (measured: under 5e-8 rad on the built rig,
// 6e-6 on the Quaternius avatar, whose bones are scaled by up to 1 ± 6e-6).
const TURN_TOLERANCE_RAD = 1e-4;
const CASE_TIMEOUT_MS = 10_000;

const recording = (name: string) => parseRecording(readFileSync(`public/recordings/${name}`, 'utf8')).groundTruth!;
const distance = (a: ArrayLike<number>, b: ArrayLike<number>) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
const load = (file: Uint8Array | Blob) => GlbAvatar.load(file instanceof Blob ? file : new Blob([file as Uint8Array<ArrayBuffer>]), skeleton);

// --- GLB files: written and read back, as the spec lays them out ---

type Json = any;
const GLB_MAGIC = 0x46546c67;

function writeGlb(json: Json, bin?: Uint8Array): Uint8Array {
  const text = new TextEncoder().encode(JSON.stringify(json));
  const padded = (n: number) => Math.ceil(n / 4) * 4;
  const jsonBytes = padded(text.length);
  const binBytes = bin ? padded(bin.length) : 0;
  const out = new Uint8Array(20 + jsonBytes + (bin ? 8 + binBytes : 0));
  const view = new DataView(out.buffer);
  view.setUint32(0, GLB_MAGIC, true);
  view.setUint32(4, 2, true);
  view.setUint32(8, out.length, true);
  view.setUint32(12, jsonBytes, true);
  view.setUint32(16, 0x4e4f534a, true);
  out.set(text, 20);
  out.fill(0x20, 20 + text.length, 20 + jsonBytes);
  if (bin) {
    view.setUint32(20 + jsonBytes, binBytes, true);
    view.setUint32(24 + jsonBytes, 0x004e4942, true);
    out.set(bin, 28 + jsonBytes);
  }
  return out;
}

function readGlb(bytes: Uint8Array): { json: Json; bin: Uint8Array } {
  const view = new DataView(bytes.buffer, bytes.byteOffset);
  const jsonBytes = view.getUint32(12, true);
  const json = JSON.parse(new TextDecoder().decode(bytes.subarray(20, 20 + jsonBytes)));
  return { json, bin: bytes.subarray(28 + jsonBytes, 28 + jsonBytes + view.getUint32(20 + jsonBytes, true)) };
}

/** glTF requires a POSITION accessor's bounds (positions are the only VEC3 here). */
function bounds(positions: Float32Array): { min: number[]; max: number[] } {
  const axis = (c: number) => positions.filter((_, k) => k % 3 === c);
  return { min: [0, 1, 2].map((c) => Math.min(...axis(c))), max: [0, 1, 2].map((c) => Math.max(...axis(c))) };
}

/** Accessors over consecutive views of one buffer: [componentType, type, count, data]. */
function buffers(json: Json, arrays: [number, string, number, ArrayBufferView][]): Uint8Array {
  const bin = new Uint8Array(arrays.reduce((n, [, , , a]) => n + a.byteLength, 0));
  let at = 0;
  json.bufferViews = [];
  json.accessors = arrays.map(([componentType, type, count, a], i) => {
    bin.set(new Uint8Array(a.buffer, a.byteOffset, a.byteLength), at);
    json.bufferViews.push({ buffer: 0, byteOffset: at, byteLength: a.byteLength });
    at += a.byteLength;
    return { bufferView: i, componentType, type, count, ...(type === 'VEC3' ? bounds(a as Float32Array) : {}) };
  });
  json.buffers = [{ byteLength: bin.length }];
  return bin;
}

/**
 * A Mixamo-named avatar on our skeleton, as FBX conversions often come: modelled in centimetres
 * under an Armature node scaled by 0.01, and facing −Z (turned 180°). One triangle per bone.
 */
function mixamoAvatar(): Uint8Array {
  const rest = skeleton.restPositions().map((p) => p.map((v) => v * 100));
  const positions = new Float32Array(rest.flatMap((p) => [p[0] - 3, p[1], p[2], p[0] + 3, p[1], p[2], p[0], p[1] + 4, p[2]]));
  const joints = new Uint16Array(rest.flatMap((_, j) => [j, 0, 0, 0, j, 0, 0, 0, j, 0, 0, 0]));
  const weights = new Float32Array(rest.flatMap(() => [1, 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0]));
  const inverseBinds = new Float32Array(rest.flatMap((p) => new THREE.Matrix4().makeTranslation(-p[0], -p[1], -p[2]).toArray()));
  const nodes: Json[] = skeleton.names.map((_, j) => ({ name: MIXAMO_BONES[j], translation: skeleton.offsets[j].map((v) => v * 100) }));
  skeleton.parents.forEach((p, j) => { if (p >= 0) (nodes[p].children ??= []).push(j); });
  nodes.push({ name: 'Body', mesh: 0, skin: 0 }, { name: 'Armature', scale: [0.01, 0.01, 0.01], rotation: [0, 1, 0, 0], children: [NUM_JOINTS, 0] });
  const json: Json = { asset: { version: '2.0' }, scene: 0, scenes: [{ nodes: [NUM_JOINTS + 1] }], nodes,
    meshes: [{ primitives: [{ attributes: { POSITION: 0, JOINTS_0: 1, WEIGHTS_0: 2 }, material: 0 }] }],
    materials: [{ name: 'skin', pbrMetallicRoughness: { baseColorFactor: [0.8, 0.6, 0.5, 1] } }],
    skins: [{ joints: skeleton.names.map((_, j) => j), inverseBindMatrices: 3 }] };
  const bin = buffers(json, [[5126, 'VEC3', positions.length / 3, positions], [5123, 'VEC4', joints.length / 4, joints],
    [5126, 'VEC4', weights.length / 4, weights], [5126, 'MAT4', NUM_JOINTS, inverseBinds]]);
  return writeGlb(json, bin);
}

/** A valid GLB with one triangle and no skeleton. */
function triangle(r: () => number): Uint8Array {
  const json: Json = { asset: { version: '2.0' }, scenes: [{ nodes: [0] }], nodes: [{ mesh: 0 }], meshes: [{ primitives: [{ attributes: { POSITION: 0 } }] }] };
  const positions = new Float32Array(Array.from({ length: 9 }, () => r() * 2 - 1));
  return writeGlb(json, buffers(json, [[5126, 'VEC3', 3, positions]]));
}

/** The file with its scene root given other units and a turn and offset, as exporters leave them. */
function reframed(bytes: Uint8Array, scale: number, yawDeg: number): Uint8Array {
  const { json, bin } = readGlb(bytes);
  const root = json.nodes[json.scenes[0].nodes[0]];
  const s = root.scale?.[0] ?? 1;
  root.scale = [s * scale, s * scale, s * scale];
  const turn = new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), (yawDeg * Math.PI) / 180);
  root.rotation = turn.multiply(new THREE.Quaternion(...(root.rotation ?? [0, 0, 0, 1]))).toArray();
  root.translation = [3, -1, 2];
  return writeGlb(json, bin);
}

// --- placement ---

/** The box around the skinned meshes under `root`, in the room. */
function meshBox(root: THREE.Object3D): THREE.Box3 {
  root.updateMatrixWorld(true);
  const box = new THREE.Box3();
  root.traverse((o) => {
    const mesh = o as THREE.SkinnedMesh;
    if (!mesh.isSkinnedMesh) return;
    mesh.computeBoundingBox();
    box.union(mesh.boundingBox!.clone().applyMatrix4(mesh.matrixWorld));
  });
  return box;
}

/**
 * The largest distance of a mapped bone from its joint, with the body in `place` (null: the room's
 * origin); with `names`, each joint's bone is the file's node of that name.
 */
function worstBone(avatar: GlbAvatar, localRot: Float64Array[], rootPos: Vec3, place: THREE.Object3D | null = null, names?: string[]): { m: number; joint: string } {
  avatar.setPose(localRot, rootPos);
  const joints = skeleton.forwardKinematics(localRot, rootPos).globalPos.map((p) => new THREE.Vector3(...p).applyMatrix4(place?.matrixWorld ?? new THREE.Matrix4()));
  let worst = { m: 0, joint: '' };
  const bones = names ? names.map((n) => avatar.root.getObjectByName(n)!.getWorldPosition(new THREE.Vector3()).toArray()) : avatar.jointPositions();
  bones.forEach((p, j) => {
    const d = p ? distance(p, joints[j].toArray()) : 0;
    if (!(d <= worst.m)) worst = { m: d, joint: skeleton.names[j] };
  });
  return worst;
}


/** `roots` in the body's place in the room as the XR mirror puts it: scaled 1.1×, turned and moved. */
function inXrMirror(...roots: THREE.Object3D[]): THREE.Group {
  const place = new THREE.Group();
  place.add(...roots);
  const view = new BodyView(place);
  view.setScale(1.1);
  view.placeMirror(new THREE.Vector3(0.4, 1.6, -0.3), new THREE.Vector3(1, 0, -1));
  view.update();
  place.updateMatrixWorld(true);
  return place;
}
describe('a loaded avatar stands where the body is', () => {
  it.skipIf(!existsSync(QUATERNIUS))('the Quaternius avatar: every mapped bone on its joint, its soles where the mannequin\'s are (idle, salsa)', async () => {
    const avatar = await load(readFileSync(QUATERNIUS));
    expect(avatar.mappedCount).toBe(22);
    new THREE.Group().add(avatar.root);
    const mannequin = new Mannequin(skeleton);
    for (const name of ['idle.json', 'salsa.json']) {
      const gt = recording(name);
      for (let f = 0; f < gt.rootPos.length; f += 3) {
        const worst = worstBone(avatar, gt.localRot[f], gt.rootPos[f]);
        expect(worst.m, `${name} frame ${f}: ${worst.joint}`).toBeLessThan(BONE_TOLERANCE_M);
        mannequin.setPose(gt.localRot[f], gt.rootPos[f]);
        expect(Math.abs(meshBox(avatar.root).min.y - meshBox(mannequin).min.y), `${name} frame ${f}: soles`).toBeLessThan(SOLE_TOLERANCE_M);
      }
    }
  });

  it.skipIf(!existsSync(QUATERNIUS))('the same avatar in centimetres, or turned, or moved in its file is the same avatar', async () => {
    const original = readFileSync(QUATERNIUS);
    const gt = recording('salsa.json');
    const poseOf = async (bytes: Uint8Array) => {
      const avatar = await load(bytes);
      new THREE.Group().add(avatar.root);
      avatar.setPose(gt.localRot[40], gt.rootPos[40]);
      return { joints: avatar.jointPositions(), box: meshBox(avatar.root) };
    };
    const reference = await poseOf(original);
    for (const [scale, yaw] of [[100, 0], [0.01, 180], [2.54, 37]]) {
      const other = await poseOf(reframed(original, scale, yaw));
      other.joints.forEach((p, j) => expect(distance(p!, reference.joints[j]!), `×${scale}, ${yaw}°: ${skeleton.names[j]}`).toBeLessThan(BONE_TOLERANCE_M));
      for (const corner of ['min', 'max'] as const) {
        expect(distance(other.box[corner].toArray(), reference.box[corner].toArray()), `×${scale}, ${yaw}°: mesh ${corner}`).toBeLessThan(BONE_TOLERANCE_M);
      }
    }
  });

  it('a Mixamo avatar in centimetres, facing −Z, follows the body in the XR mirror', async () => {
    const avatar = await load(mixamoAvatar());
    expect([avatar.mappedCount, avatar.rigName]).toEqual([22, 'Mixamo']);
    const place = inXrMirror(avatar.root);
    const gt = recording('walk.json');
    for (let f = 0; f < gt.rootPos.length; f += 5) {
      const worst = worstBone(avatar, gt.localRot[f], gt.rootPos[f], place);
      expect(worst.m, `frame ${f}: ${worst.joint}`).toBeLessThan(BONE_TOLERANCE_M);
    }
  });
});

// --- VRM files ---

// The VRM humanoid bone of each of our joints, in our order (VRM 1.0 and 0.x name these alike).
const VRM_HUMAN_BONES = ['hips', 'leftUpperLeg', 'rightUpperLeg', 'spine', 'leftLowerLeg', 'rightLowerLeg', 'chest', 'leftFoot', 'rightFoot',
  'upperChest', 'leftToes', 'rightToes', 'neck', 'leftShoulder', 'rightShoulder', 'head', 'leftUpperArm', 'rightUpperArm', 'leftLowerArm',
  'rightLowerArm', 'leftHand', 'rightHand'];

/**
 * `bytes` (its bones for our joints named `boneNames`) as a VRM 1.0 or 0.x file whose humanoid map
 * names them, less the humanoid bones in `omit`. The bones are renamed to nonsense, so that only the
 * map can find them; `names` are their new names, in our joint order.
 */
function asVrm(bytes: Uint8Array, boneNames: string[], version: '1.0' | '0.x', omit: string[] = []): { bytes: Uint8Array; names: string[] } {
  const { json, bin } = readGlb(bytes);
  const nodes = boneNames.map((name) => json.nodes.findIndex((n: Json) => n.name === name));
  const names = nodes.map((i, j) => (json.nodes[i].name = `qz${(j * 7 + 3) % 22}w${j}`));
  const mapped = VRM_HUMAN_BONES.map((bone, j) => [bone, nodes[j]] as const).filter(([bone]) => !omit.includes(bone));
  json.extensionsUsed = [version === '1.0' ? 'VRMC_vrm' : 'VRM'];
  json.extensions = version === '1.0'
    ? { VRMC_vrm: { specVersion: '1.0', meta: { name: 'test', authors: ['bodiffusion-web'], licenseUrl: 'https://vrm.dev/licenses/1.0/' },
      humanoid: { humanBones: Object.fromEntries(mapped.map(([bone, node]) => [bone, { node }])) } } }
    : { VRM: { specVersion: '0.0', meta: { title: 'test', author: 'bodiffusion-web', licenseName: 'CC0' },
      humanoid: { humanBones: mapped.map(([bone, node]) => ({ bone, node, useDefaultValues: true })) } } };
  return { bytes: writeGlb(json, bin), names };
}

/** A VRM 1.0 file with a strand of hair under its head: a spring bone 20 cm long (VRMC_springBone). */
function withHair(bytes: Uint8Array): Uint8Array {
  const { json, bin } = readGlb(bytes);
  const head = json.extensions.VRMC_vrm.humanoid.humanBones.head.node;
  const root = json.nodes.length;
  // In the file's centimetres: from the back of the head, hanging.
  json.nodes.push({ name: 'hairRoot', translation: [0, 10, -8], children: [root + 1] }, { name: 'hairTip', translation: [0, -20, 0] });
  (json.nodes[head].children ??= []).push(root);
  json.extensionsUsed.push('VRMC_springBone');
  json.extensions.VRMC_springBone = { specVersion: '1.0',
    springs: [{ name: 'hair', joints: [{ node: root, hitRadius: 0, stiffness: 1, gravityPower: 0, dragForce: 0.4 }, { node: root + 1 }] }] };
  return writeGlb(json, bin);
}

/**
 * The largest angle between the world rotations of two avatars' bones for our joints, found by their
 * names (as three.js keeps them). Normalised: a world matrix's decomposition is off unit length by
 * the file's float32 rounding (3e-7), which angleTo (an arccos near 1) would read as a milliradian.
 */
function worstTurn(a: GlbAvatar, aNames: string[], b: GlbAvatar, bNames: string[]): { rad: number; joint: string } {
  const turn = (avatar: GlbAvatar, name: string) => avatar.root.getObjectByName(THREE.PropertyBinding.sanitizeNodeName(name))!.getWorldQuaternion(new THREE.Quaternion()).normalize();
  let worst = { rad: 0, joint: '' };
  aNames.forEach((name, j) => {
    const rad = turn(a, name).angleTo(turn(b, bNames[j]));
    if (!(rad <= worst.rad)) worst = { rad, joint: skeleton.names[j] };
  });
  return worst;
}

describe('VRM avatars: their bones are those their humanoid map names', () => {
  // VRM 1.0 faces +Z, VRM 0.x −Z; the built Mixamo rig faces −Z, the Quaternius avatar +Z.
  const facing = (bytes: Uint8Array, faces: '+Z' | '-Z', version: '1.0' | '0.x') => ((faces === '+Z') === (version === '1.0') ? bytes : reframed(bytes, 1, 180));

  it('a VRM 1.0 and a VRM 0.x built here, in centimetres, follow the body in the XR mirror, turned as the rig read by its names is', async () => {
    for (const version of ['1.0', '0.x'] as const) {
      const { bytes, names } = asVrm(facing(mixamoAvatar(), '-Z', version), MIXAMO_BONES, version);
      const [avatar, byNames] = [await load(bytes), await load(mixamoAvatar())];
      expect([avatar.mappedCount, avatar.rigName]).toEqual([22, `VRM ${version}`]);
      const place = inXrMirror(avatar.root, byNames.root);
      const gt = recording('walk.json');
      for (let f = 0; f < gt.rootPos.length; f += 5) {
        const worst = worstBone(avatar, gt.localRot[f], gt.rootPos[f], place, names);
        expect(worst.m, `VRM ${version} frame ${f}: ${worst.joint}`).toBeLessThan(BONE_TOLERANCE_M);
        byNames.setPose(gt.localRot[f], gt.rootPos[f]);
        const turned = worstTurn(avatar, names, byNames, MIXAMO_BONES);
        expect(turned.rad, `VRM ${version} frame ${f}: ${turned.joint} turned`).toBeLessThan(TURN_TOLERANCE_RAD);
      }
    }
  });

  it.skipIf(!existsSync(QUATERNIUS))('the Quaternius avatar as VRM 1.0 and 0.x: every bone on its joint and turned as by names, its soles where the mannequin\'s are (idle, salsa)', async () => {
    const mannequin = new Mannequin(skeleton);
    const byNames = await load(readFileSync(QUATERNIUS));
    new THREE.Group().add(byNames.root);
    for (const version of ['1.0', '0.x'] as const) {
      const { bytes, names } = asVrm(facing(readFileSync(QUATERNIUS), '+Z', version), QUATERNIUS_BONES, version);
      const avatar = await load(bytes);
      expect([avatar.mappedCount, avatar.rigName]).toEqual([22, `VRM ${version}`]);
      new THREE.Group().add(avatar.root);
      for (const name of ['idle.json', 'salsa.json']) {
        const gt = recording(name);
        for (let f = 0; f < gt.rootPos.length; f += 3) {
          const worst = worstBone(avatar, gt.localRot[f], gt.rootPos[f], null, names);
          expect(worst.m, `VRM ${version}, ${name} frame ${f}: ${worst.joint}`).toBeLessThan(BONE_TOLERANCE_M);
          byNames.setPose(gt.localRot[f], gt.rootPos[f]);
          const turned = worstTurn(avatar, names, byNames, QUATERNIUS_BONES);
          expect(turned.rad, `VRM ${version}, ${name} frame ${f}: ${turned.joint} turned`).toBeLessThan(TURN_TOLERANCE_RAD);
          mannequin.setPose(gt.localRot[f], gt.rootPos[f]);
          expect(Math.abs(meshBox(avatar.root).min.y - meshBox(mannequin).min.y), `VRM ${version}, ${name} frame ${f}: soles`).toBeLessThan(SOLE_TOLERANCE_M);
        }
      }
    }
  }, 60_000);

  it('without the humanoid map the same bones are not found: their names say nothing', async () => {
    const { json, bin } = readGlb(asVrm(mixamoAvatar(), MIXAMO_BONES, '0.x').bytes);
    delete json.extensions;
    delete json.extensionsUsed;
    await expect(load(writeGlb(json, bin))).rejects.toThrow(/^no bone found for pelvis, spine1, head, left_hip, /);
  });

  it('its spring bones swing when the body moves and settle once it stops: each pose moves them by the time since the last', async () => {
    let ms = 0;
    const clock = vi.spyOn(performance, 'now').mockImplementation(() => ms);
    try {
      // Facing −Z, as exporters leave some VRM 1.0 files: loading turns it, and its springs must start at rest after that.
      const { bytes, names } = asVrm(mixamoAvatar(), MIXAMO_BONES, '1.0');
      const avatar = await load(withHair(bytes));
      new THREE.Group().add(avatar.root);
      const [head, tip] = [avatar.root.getObjectByName(names[HEAD])!, avatar.root.getObjectByName('hairTip')!];
      const hanging = () => tip.getWorldPosition(new THREE.Vector3()).sub(head.getWorldPosition(new THREE.Vector3()));
      const rest = skeleton.restPositions();
      const still = rest.map(() => identity());
      const pose = (x: number) => { ms += 1000 / 30; avatar.setPose(still, [rest[0][0] + x, rest[0][1], rest[0][2]]); };
      pose(0);
      const before = hanging();
      pose(0.3);  // a step of 30 cm sideways in one frame
      const swung = hanging().distanceTo(before);
      for (let f = 0; f < 150; f++) pose(0.3);  // 5 s standing
      const settled = hanging().distanceTo(before);
      expect(swung).toBeGreaterThan(0.02);
      expect(settled).toBeLessThan(0.001);
    } finally {
      clock.mockRestore();
    }
  });

  it('a humanoid map naming a node the file does not have is refused, naming the bone', async () => {
    for (const version of ['1.0', '0.x'] as const) {
      const { json, bin } = readGlb(asVrm(mixamoAvatar(), MIXAMO_BONES, version).bytes);
      const bones = json.extensions[version === '1.0' ? 'VRMC_vrm' : 'VRM'].humanoid.humanBones;
      (version === '1.0' ? bones.leftHand : bones[20]).node = 999;
      await expect(load(writeGlb(json, bin)), `VRM ${version}`).rejects.toThrow(version === '1.0'
        ? /^extensions\.VRMC_vrm\.humanoid\.humanBones\.leftHand\.node refers to nodes\[999\], which the file does not have$/
        : /^extensions\.VRM\.humanoid\.humanBones\[20\]\.node refers to nodes\[999\], which the file does not have$/);
    }
  });

  it('a humanoid map without a bone VRM requires is refused, naming it', async () => {
    for (const version of ['1.0', '0.x'] as const) {
      await expect(load(asVrm(mixamoAvatar(), MIXAMO_BONES, version, ['leftHand']).bytes), `VRM ${version}`)
        .rejects.toThrow(/^its VRM humanoid map has no bone for leftHand, which VRM requires$/);
    }
  });
});

describe('glTF JSON files', () => {
  it('load with their data inline, and are refused, saying so, when it is in another file', async () => {
    const { json, bin } = readGlb(mixamoAvatar());
    const text = (uri: string) => new TextEncoder().encode(JSON.stringify({ ...json, buffers: [{ byteLength: bin.length, uri }] }));
    expect((await load(text(`data:application/octet-stream;base64,${Buffer.from(bin).toString('base64')}`))).mappedCount).toBe(22);
    await expect(load(text('avatar.bin'))).rejects.toThrow(/^buffers\[0\] is in another file \(avatar\.bin\); load a \.glb/);
  });
});

// --- the fuzz ---

const int = (r: () => number, below: number) => Math.floor(r() * below);

/**
 * What a bad file may be told: where the file is wrong, in its own terms, or the loader's own
 * message — never a bare TypeError or RangeError from inside the loader.
 */
const CLEAR = [
  /^it is (truncated: |neither a GLB|GLB version |not glTF 2\.0|\d+\.\d MiB; avatar files are limited)/,
  /^its (chunks are not those of a GLB|glTF JSON does not parse|\w+ are not a list of objects|scene refers to|skeleton has no height|bone .* (cannot be put on|is not in its scene)|skinned mesh .* reaches)/,
  /^it has no scene$/,
  /^(scenes|nodes|meshes|skins|accessors|bufferViews|buffers|images|textures|samplers|materials|animations|cameras)\[\d+\][\w.[\]]* (refers to|is |has |reads |ends at |holds )/,
  /^the file has no skinned mesh$/,
  /^no bone found for /,
  / has (numbers that are not finite|vertices weighted to joints its skin)/,
  /^three\.js's glTF loader stopped on it: THREE\.GLTFLoader: /,
];

/** Cases per file: 50 truncated, 50 random, 20 without a skeleton, 50 with renamed bones, 30 huge, 80 JSON values, 60 byte changes. */
const CASES = 340;

/** What a case must give: refused with a message matching `refused`, loaded with `mapped` joints, or either. */
interface Case { what: string; file: Uint8Array | Blob; refused?: RegExp; mapped?: number }

function cases(base: Uint8Array, boneNames: string[], seed: number): Case[] {
  const r = generator(seed);
  const { json: original, bin } = readGlb(base);
  const copy = (): Json => structuredClone(original);
  const out: Case[] = [];
  const jsonEnd = 20 + new DataView(base.buffer, base.byteOffset).getUint32(12, true);

  for (let i = 0; i < 50; i++) {
    const n = i % 2 ? int(r, jsonEnd) : int(r, base.length);
    out.push({ what: `truncated to ${n} bytes`, file: base.slice(0, n), refused: n < 4 ? /^it is neither a GLB/ : /^it is truncated: / });
  }
  for (let i = 0; i < 50; i++) {
    const noise = Uint8Array.from({ length: int(r, 4096) }, () => int(r, 256));
    // A third start with a sound GLB header, so that the chunks are what is random.
    if (i % 3 === 0 && noise.length >= 12) [GLB_MAGIC, 2, noise.length].forEach((v, k) => new DataView(noise.buffer).setUint32(4 * k, v, true));
    out.push({ what: `${noise.length} random bytes${i % 3 ? '' : ' after a GLB header'}`, file: noise, refused: /^it is |^its (chunks|glTF JSON)/ });
  }
  for (let i = 0; i < 20; i++) {
    const json = copy();
    const variant = i % 4;
    if (variant === 0) { json.nodes.forEach((n: Json) => delete n.skin); if (r() < 0.5) delete json.skins; }
    if (variant === 1) json.scenes[0].nodes = [];
    if (variant === 2) { const mesh = json.nodes.findIndex((n: Json) => n.mesh !== undefined); json.scenes[0].nodes = [mesh]; json.nodes.forEach((n: Json) => delete n.children); delete json.nodes[mesh].skin; }
    out.push({ what: `no skeleton (variant ${variant})`, file: variant === 3 ? triangle(r) : writeGlb(json, bin), refused: /^the file has no skinned mesh$/ });
  }
  for (let i = 0; i < 50; i++) {
    const json = copy();
    const renamed = skeleton.names.filter(() => r() < 0.15);
    for (const joint of renamed) {
      const node = json.nodes.find((n: Json) => n.name === boneNames[skeleton.names.indexOf(joint)]);
      node.name = `bone_${int(r, 2 ** 30).toString(36)}`;
    }
    const missing = REQUIRED_JOINTS.filter((j) => renamed.includes(j));
    out.push({ what: `bones renamed: ${renamed.join(', ') || 'none'}`, file: writeGlb(json, bin),
      ...(missing.length ? { refused: new RegExp(`^no bone found for ${missing.join(', ')} \\(bones: `) } : { mapped: 22 - renamed.length }) });
  }
  for (let i = 0; i < 30; i++) {
    const json = copy();
    const huge = 2 ** 20 + int(r, 2 ** 32 - 2 ** 20);
    const variant = i % 5;
    if (variant === 0) {
      out.push({ what: 'a file over the limit', file: new Blob([base as Uint8Array<ArrayBuffer>, new Uint8Array(MAX_AVATAR_BYTES - base.length + 1 + int(r, 2 ** 20))]), refused: /^it is \d+\.\d MiB; avatar files are limited to 64\.0 MiB$/ });
      continue;
    }
    if (variant === 4) {
      const file = base.slice();
      new DataView(file.buffer).setUint32(pick(r, [8, 12]), huge, true);
      out.push({ what: `a GLB length field of ${huge}`, file, refused: /^it is truncated: / });
      continue;
    }
    const [collection, field, refused] = ([
      ['accessors', 'count', /^accessors\[\d+\] (reads|holds) /],
      ['bufferViews', 'byteLength', /^bufferViews\[\d+\] ends at byte /],
      ['buffers', 'byteLength', /^buffers\[\d+\] is \d+ bytes, the file holds /],
    ] as const)[variant - 1];
    json[collection][int(r, json[collection].length)][field] = huge;
    out.push({ what: `a ${collection} ${field} of ${huge}`, file: writeGlb(json, bin), refused });
  }
  const ODD: Json[] = [null, true, 'x', -1, 0, 2.5, 1e9, 2 ** 32, [], {}, [1, 2, 3], { index: 0 }];
  for (let i = 0; i < 80; i++) {
    const json = copy();
    // A random walk down to some value, which is replaced, or removed.
    let holder: Json = json;
    let key: string | number = pick(r, Object.keys(json));
    const path: (string | number)[] = [key];
    while (typeof holder[key] === 'object' && holder[key] !== null && Object.keys(holder[key]).length && r() < 0.8) {
      holder = holder[key];
      key = Array.isArray(holder) ? int(r, holder.length) : pick(r, Object.keys(holder));
      path.push(key);
    }
    const old = holder[key];
    const value = r() < 0.15 ? undefined : Number.isInteger(old) && r() < 0.4 ? old + 1 + int(r, 100) : pick(r, ODD);
    if (value === undefined && !Array.isArray(holder)) delete holder[key];
    else holder[key] = value ?? null;
    out.push({ what: `${path.join('.')}: ${JSON.stringify(old)?.slice(0, 40)} → ${value === undefined ? 'removed' : JSON.stringify(value)}`, file: writeGlb(json, bin) });
  }
  for (let i = 0; i < 60; i++) {
    const file = base.slice();
    const flips = 1 + int(r, 16);
    // Half in the header and JSON, which are a few percent of the file.
    for (let f = 0; f < flips; f++) file[i % 2 ? int(r, jsonEnd) : int(r, file.length)] = int(r, 256);
    out.push({ what: `${flips} bytes changed${i % 2 ? ' in the header or JSON' : ''}`, file });
  }
  return out;
}

async function outcome(file: Uint8Array | Blob): Promise<GlbAvatar | Error> {
  let timer: ReturnType<typeof setTimeout> | undefined;
  const hung = new Promise<Error>((resolve) => { timer = setTimeout(() => resolve(new Error(`hung for ${CASE_TIMEOUT_MS} ms`)), CASE_TIMEOUT_MS); });
  try {
    return await Promise.race([load(file).catch((err: unknown) => err as Error), hung]);
  } finally {
    clearTimeout(timer);
  }
}

async function fuzz(base: Uint8Array, boneNames: string[], seed: number): Promise<void> {
  const pose = recording('walk.json');
  const all = cases(Uint8Array.from(base), boneNames, seed);  // a copy: node's Buffer.slice() would share its bytes
  expect(all.length).toBe(CASES);
  const tally = { refused: 0, loaded: 0 };
  for (const c of all) {
    const result = await outcome(c.file);
    if (result instanceof Error) {
      tally.refused++;
      expect(result.message, `${c.what}: refused with a clear message`).toSatisfy((m: string) => CLEAR.some((re) => re.test(m)));
      if (c.refused) expect(result.message, c.what).toMatch(c.refused);
      expect(c.mapped, `${c.what}: should have loaded`).toBeUndefined();
      continue;
    }
    tally.loaded++;
    expect(c.refused, `${c.what}: should have been refused (${c.refused})`).toBeUndefined();
    if (c.mapped !== undefined) expect(result.mappedCount, c.what).toBe(c.mapped);
    // Loaded means whole: every mapped bone follows the body.
    new THREE.Group().add(result.root);
    const worst = worstBone(result, pose.localRot[20], pose.rootPos[20]);
    expect(worst.m, `${c.what}: ${worst.joint}`).toBeLessThan(BONE_TOLERANCE_M);
  }
  // Both outcomes occur: the fuzz reaches files that load as well as ones that are refused.
  expect(tally.loaded).toBeGreaterThan(5);
  expect(tally.refused).toBeGreaterThan(200);
}

describe('bad avatar files are refused with a clear message (seeded fuzz)', () => {
  it(`a Mixamo avatar built here, and ${CASES} mutations of it`, async () => fuzz(mixamoAvatar(), MIXAMO_BONES, 15), 120_000);

  it.skipIf(!existsSync(QUATERNIUS))(`the Quaternius avatar, and ${CASES} mutations of it`, async () => fuzz(readFileSync(QUATERNIUS), QUATERNIUS_BONES, 1506), 120_000);
});
