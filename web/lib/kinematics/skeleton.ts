/**
 * The project's 22-joint skeleton, read from the same skeleton.json as Python
 * (export/bodiffusion/core/skeleton.py): T-pose facing +Z, left at +X, +Y up, metres.
 */
import skeletonJson from '../../../export/bodiffusion/skeleton.json';
import { type Mat3, type Vec3, apply, identity, multiply } from './rotations';

export const SKELETON_FORMAT = 1;
export const NUM_JOINTS = 22;
export const HEAD = 15;
export const TRACKED = [15, 20, 21] as const;

interface SkeletonJson {
  format: number;
  joints: { name: string; parent: number; offset: number[] }[];
}

export interface Pose {
  globalRot: Mat3[];
  globalPos: Vec3[];
}

export class Skeleton {
  readonly names: string[];
  readonly parents: number[];
  readonly offsets: Vec3[];

  constructor(json: SkeletonJson) {
    if (json.format !== SKELETON_FORMAT) throw new Error(`skeleton format ${json.format}, expected ${SKELETON_FORMAT}`);
    if (json.joints.length !== NUM_JOINTS) throw new Error(`skeleton has ${json.joints.length} joints, expected ${NUM_JOINTS}`);
    this.names = json.joints.map((j) => j.name);
    this.parents = json.joints.map((j) => j.parent);
    this.offsets = json.joints.map((j) => [j.offset[0], j.offset[1], j.offset[2]] as Vec3);
  }

  /** Global rotations and positions of all joints from local rotations and the root position. */
  forwardKinematics(localRot: Mat3[], rootPos: ArrayLike<number>): Pose {
    const globalRot: Mat3[] = [];
    const globalPos: Vec3[] = [];
    for (let j = 0; j < NUM_JOINTS; j++) {
      const p = this.parents[j];
      if (p < 0) {
        globalRot.push(localRot[j]);
        globalPos.push([rootPos[0], rootPos[1], rootPos[2]]);
      } else {
        globalRot.push(multiply(globalRot[p], localRot[j]));
        const o = apply(globalRot[p], this.offsets[j]);
        globalPos.push([globalPos[p][0] + o[0], globalPos[p][1] + o[1], globalPos[p][2] + o[2]]);
      }
    }
    return { globalRot, globalPos };
  }

  /** Joint positions of the T-pose with the pelvis at the origin. */
  restPositions(): Vec3[] {
    return this.forwardKinematics(this.offsets.map(() => identity()), [0, 0, 0]).globalPos;
  }

  /** Vector from the head to the pelvis given the global rotations of the chain between them. */
  headToPelvis(globalRot: Mat3[]): Vec3 {
    const v: Vec3 = [0, 0, 0];
    for (let j = HEAD; this.parents[j] >= 0; j = this.parents[j]) {
      const o = apply(globalRot[this.parents[j]], this.offsets[j]);
      v[0] -= o[0];
      v[1] -= o[1];
      v[2] -= o[2];
    }
    return v;
  }
}

export const defaultSkeleton = new Skeleton(skeletonJson as SkeletonJson);

/** Each joint's mirror joint (left_… ↔ right_…; itself on the spine and head), by the skeleton file's names. */
export const MIRROR_JOINTS: number[] = defaultSkeleton.names.map((name) => {
  const other = name.startsWith('left_') ? `right_${name.slice(5)}` : name.startsWith('right_') ? `left_${name.slice(6)}` : name;
  return defaultSkeleton.names.indexOf(other);
});
