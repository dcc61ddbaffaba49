/** Writes a synthesised motion as BVH on the 22-joint skeleton (centimetres, ZXY Euler; opens in Blender). */
import type { Mat3 } from '../../lib/kinematics/rotations';
import type { Skeleton } from '../../lib/kinematics/skeleton';
import type { PoseFrame } from '../../lib/model/synthesis';

const CM = 100;

/** Angles in degrees (z, x, y) with R = Rz · Rx · Ry. */
export function matrixToEulerZXY(m: Mat3): [number, number, number] {
  const x = Math.asin(Math.max(-1, Math.min(1, m[7])));
  const y = Math.atan2(-m[6], m[8]);
  const z = Math.atan2(-m[1], m[4]);
  const deg = 180 / Math.PI;
  return [z * deg, x * deg, y * deg];
}

export function writeBvh(skeleton: Skeleton, poses: PoseFrame[], fps: number): string {
  const lines = ['HIERARCHY'];
  const order: number[] = [];
  const write = (j: number, depth: number) => {
    const pad = '  '.repeat(depth);
    order.push(j);
    const o = j === 0 ? [0, 0, 0] : skeleton.offsets[j].map((v) => v * CM);
    lines.push(`${pad}${j === 0 ? 'ROOT' : 'JOINT'} ${skeleton.names[j]}`, `${pad}{`, `${pad}  OFFSET ${o.map((v) => v.toFixed(4)).join(' ')}`,
      `${pad}  CHANNELS ${j === 0 ? '6 Xposition Yposition Zposition ' : '3 '}Zrotation Xrotation Yrotation`);
    const kids = skeleton.parents.map((p, c) => (p === j ? c : -1)).filter((c) => c >= 0);
    kids.forEach((c) => write(c, depth + 1));
    if (!kids.length) lines.push(`${pad}  End Site`, `${pad}  {`, `${pad}    OFFSET 0 0 0`, `${pad}  }`);
    lines.push(`${pad}}`);
  };
  write(0, 0);
  lines.push('MOTION', `Frames: ${poses.length}`, `Frame Time: ${(1 / fps).toFixed(8)}`);
  for (const pose of poses) {
    const values = pose.rootPos.map((v) => v * CM);
    for (const j of order) values.push(...matrixToEulerZXY(pose.localRot[j]));
    lines.push(values.map((v) => v.toFixed(5)).join(' '));
  }
  return `${lines.join('\n')}\n`;
}
