/**
 * A body known only by its joints' positions (the platform's body tracking) as a pose of our
 * skeleton, so that the mannequin can draw it: each joint turns by the smallest rotation that points
 * its bone at its child; where several bones leave a joint (the pelvis, the chest), the bone up the
 * middle and the line between the two side bones fix all three axes. Bone lengths stay the
 * skeleton's own, so on the same skeleton the positions come back exactly; a joint without a child
 * (head, wrists, feet) keeps its parent's axes.
 */
import { type Mat3, type Vec3, apply, cross, fromRows, identity, multiply, rotationBetween, transpose } from '../../lib/kinematics/rotations';
import type { Skeleton } from '../../lib/kinematics/skeleton';

const sub = (a: ArrayLike<number>, b: ArrayLike<number>): Vec3 => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
const norm = (a: ArrayLike<number>) => Math.hypot(a[0], a[1], a[2]);
const TINY = 1e-6;

/** The rotation whose columns are `up` and `across` made orthonormal, and their cross product; null when degenerate. */
function frame(up: Vec3, across: Vec3): Mat3 | null {
  const nu = norm(up);
  if (nu < TINY) return null;
  const e1 = up.map((v) => v / nu) as Vec3;
  const d = across[0] * e1[0] + across[1] * e1[1] + across[2] * e1[2];
  const side = sub(across, e1.map((v) => v * d));
  const ns = norm(side);
  if (ns < TINY) return null;
  const e2 = side.map((v) => v / ns) as Vec3;
  const e3 = cross(e1, e2);
  return transpose(fromRows([e1, e2, e3]));
}

/** Local rotations (the pelvis's: the world's) and the root position that put `skeleton`'s joints at `positions`. */
export function poseFromPositions(skeleton: Skeleton, positions: readonly Vec3[]): { localRot: Mat3[]; rootPos: Vec3 } {
  const { parents, offsets } = skeleton;
  const children = parents.map((_, j) => parents.flatMap((p, c) => (p === j ? [c] : []))
    .sort((a, b) => Math.abs(offsets[a][0]) - Math.abs(offsets[b][0])));  // the middle bone first
  const globalRot: Mat3[] = [];
  const localRot: Mat3[] = [];
  parents.forEach((p, j) => {
    const parentRot = p < 0 ? identity() : globalRot[p];
    const [main, ...sides] = children[j];
    let rot = parentRot;
    const bone = main === undefined ? null : sub(positions[main], positions[j]);
    if (bone && sides.length >= 2) {
      // Both frames in the same terms: the rest bones in the joint's own axes, the seen ones in the world's.
      const rest = frame(offsets[main], sub(offsets[sides[0]], offsets[sides[1]]));
      const seen = frame(bone, sub(positions[sides[0]], positions[sides[1]]));
      if (rest && seen) rot = multiply(seen, transpose(rest));
    } else if (bone && norm(bone) > TINY && norm(offsets[main]) > TINY) {
      rot = multiply(rotationBetween(apply(parentRot, offsets[main]), bone), parentRot);
    }
    globalRot.push(rot);
    localRot.push(multiply(transpose(parentRot), rot));
  });
  return { localRot, rootPos: [positions[0][0], positions[0][1], positions[0][2]] };
}
