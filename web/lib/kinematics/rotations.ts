/**
 * Rotation conversions, the TypeScript twin of export/bodiffusion/core/rotations.py.
 * A Mat3 is 9 numbers, row-major, acting on column vectors; quaternions are [x, y, z, w].
 * tests/fixtures/rotations.json keeps both sides equal.
 */
export type Vec3 = [number, number, number];
export type Quat = [number, number, number, number];
export type Mat3 = Float64Array;

export function identity(): Mat3 {
  return Float64Array.of(1, 0, 0, 0, 1, 0, 0, 0, 1);
}

export function fromRows(rows: number[][]): Mat3 {
  return Float64Array.from(rows.flat());
}

export function multiply(a: Mat3, b: Mat3): Mat3 {
  const out = new Float64Array(9);
  for (let r = 0; r < 3; r++) {
    for (let c = 0; c < 3; c++) {
      out[r * 3 + c] = a[r * 3] * b[c] + a[r * 3 + 1] * b[3 + c] + a[r * 3 + 2] * b[6 + c];
    }
  }
  return out;
}

export function transpose(m: Mat3): Mat3 {
  return Float64Array.of(m[0], m[3], m[6], m[1], m[4], m[7], m[2], m[5], m[8]);
}

export function apply(m: Mat3, v: ArrayLike<number>): Vec3 {
  return [
    m[0] * v[0] + m[1] * v[1] + m[2] * v[2],
    m[3] * v[0] + m[4] * v[1] + m[5] * v[2],
    m[6] * v[0] + m[7] * v[1] + m[8] * v[2],
  ];
}

export function axisRotation(axis: 'X' | 'Y' | 'Z', rad: number): Mat3 {
  const c = Math.cos(rad);
  const s = Math.sin(rad);
  if (axis === 'X') return Float64Array.of(1, 0, 0, 0, c, -s, 0, s, c);
  if (axis === 'Y') return Float64Array.of(c, 0, s, 0, 1, 0, -s, 0, c);
  return Float64Array.of(c, -s, 0, s, c, 0, 0, 0, 1);
}

/** Intrinsic Euler angles as BVH writes them: order "ZXY" means R = Rz · Rx · Ry. */
export function eulerToMatrix(deg: number[], order: string): Mat3 {
  let out = identity();
  for (let k = 0; k < order.length; k++) {
    out = multiply(out, axisRotation(order[k] as 'X' | 'Y' | 'Z', (deg[k] * Math.PI) / 180));
  }
  return out;
}

export function yawRotation(rad: number): Mat3 {
  return axisRotation('Y', rad);
}

/** First two columns: [m00, m10, m20, m01, m11, m21]. */
export function matrixTo6d(m: Mat3): number[] {
  return [m[0], m[3], m[6], m[1], m[4], m[7]];
}

const DEGENERATE = 1e-8;

/** b without its component along unit x, normalised; null where nothing is left. */
function orthonormalTo(x: number[], b: number[]): number[] | null {
  const dot = x[0] * b[0] + x[1] * b[1] + x[2] * b[2];
  const o = b.map((v, i) => v - dot * x[i]);
  const n = Math.hypot(o[0], o[1], o[2]);
  return n < DEGENERATE ? null : o.map((v) => v / n);
}

/**
 * Gram–Schmidt back to a rotation matrix (Zhou et al. 2019). Degenerate input (a zero first
 * column, or a second column parallel to it) still gives a rotation: the missing direction is
 * taken from +X, then +Y or +Z, never a NaN.
 */
export function sixdToMatrix(d: ArrayLike<number>, offset = 0): Mat3 {
  const a = [d[offset], d[offset + 1], d[offset + 2]];
  const b = [d[offset + 3], d[offset + 4], d[offset + 5]];
  const an = Math.hypot(a[0], a[1], a[2]);
  const x = an < DEGENERATE ? [1, 0, 0] : a.map((v) => v / an);
  const y = orthonormalTo(x, b) ?? orthonormalTo(x, [0, 1, 0]) ?? (orthonormalTo(x, [0, 0, 1]) as number[]);
  const z = [x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]];
  return Float64Array.of(x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]);
}

/** Unit quaternion [x, y, z, w] with w ≥ 0, by the numerically largest of four formulas. */
export function matrixToQuat(m: Mat3): Quat {
  const [m00, m01, m02, m10, m11, m12, m20, m21, m22] = m;
  const trace = m00 + m11 + m22;
  const candidates: Quat[] = [
    [m21 - m12, m02 - m20, m10 - m01, 1 + trace],
    [1 + m00 - m11 - m22, m01 + m10, m02 + m20, m21 - m12],
    [m01 + m10, 1 - m00 + m11 - m22, m12 + m21, m02 - m20],
    [m02 + m20, m12 + m21, 1 - m00 - m11 + m22, m10 - m01],
  ];
  let best = candidates[0];
  let bestNorm = -1;
  for (const c of candidates) {
    const n = Math.hypot(...c);
    if (n > bestNorm) {
      best = c;
      bestNorm = n;
    }
  }
  const sign = best[3] < 0 ? -1 : 1;
  return best.map((v) => (sign * v) / bestNorm) as Quat;
}

export function quatToMatrix(q: ArrayLike<number>): Mat3 {
  const n = Math.hypot(q[0], q[1], q[2], q[3]);
  const [x, y, z, w] = [q[0] / n, q[1] / n, q[2] / n, q[3] / n];
  return Float64Array.of(
    1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w),
    2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w),
    2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y),
  );
}

/** Shortest-path spherical interpolation. */
export function quatSlerp(q0: ArrayLike<number>, q1In: ArrayLike<number>, t: number): Quat {
  let dot = q0[0] * q1In[0] + q0[1] * q1In[1] + q0[2] * q1In[2] + q0[3] * q1In[3];
  const flip = dot < 0 ? -1 : 1;
  const q1 = [0, 1, 2, 3].map((i) => flip * q1In[i]);
  dot = Math.abs(dot);
  const theta = Math.acos(Math.min(1, Math.max(-1, dot)));
  const s = Math.sin(theta);
  const w0 = s < 1e-6 ? 1 - t : Math.sin((1 - t) * theta) / s;
  const w1 = s < 1e-6 ? t : Math.sin(t * theta) / s;
  const q = [0, 1, 2, 3].map((i) => w0 * q0[i] + w1 * q1[i]);
  const n = Math.hypot(...q);
  return q.map((v) => v / n) as Quat;
}

/** The rotation `u` of the way from a to b (shortest path): what the live path and recordings interpolate. */
export const slerp = (a: Mat3, b: Mat3, u: number): Mat3 => quatToMatrix(quatSlerp(matrixToQuat(a), matrixToQuat(b), u));

/** The point `u` of the way from a to b, the positions' twin of slerp. */
export const lerp = (a: ArrayLike<number>, b: ArrayLike<number>, u: number): Vec3 =>
  [a[0] + (b[0] - a[0]) * u, a[1] + (b[1] - a[1]) * u, a[2] + (b[2] - a[2]) * u];

/** Rotation vector (axis × angle in radians), angle in [0, π]. */
export function matrixToAxisAngle(m: Mat3): Vec3 {
  const q = matrixToQuat(m);
  const sinHalf = Math.hypot(q[0], q[1], q[2]);
  if (sinHalf < 1e-12) return [2 * q[0], 2 * q[1], 2 * q[2]];
  const scale = (2 * Math.atan2(sinHalf, q[3])) / sinHalf;
  return [q[0] * scale, q[1] * scale, q[2] * scale];
}

/** Rotation vector (axis × angle in radians) → matrix. */
export function axisAngleToMatrix(v: ArrayLike<number>): Mat3 {
  const angle = Math.hypot(v[0], v[1], v[2]);
  const scale = angle < 1e-12 ? 0 : Math.sin(angle / 2) / angle;
  return quatToMatrix([v[0] * scale, v[1] * scale, v[2] * scale, Math.cos(angle / 2)]);
}

export const cross = (a: ArrayLike<number>, b: ArrayLike<number>): Vec3 =>
  [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/** Smallest rotation taking direction u onto direction v (any lengths). */
export function rotationBetween(uIn: ArrayLike<number>, vIn: ArrayLike<number>): Mat3 {
  const nu = Math.hypot(uIn[0], uIn[1], uIn[2]);
  const nv = Math.hypot(vIn[0], vIn[1], vIn[2]);
  const u = [uIn[0] / nu, uIn[1] / nu, uIn[2] / nu];
  const v = [vIn[0] / nv, vIn[1] / nv, vIn[2] / nv];
  const cos = u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
  let axis = cross(u, v);
  let angle: number;
  if (cos < -1 + 1e-9) {  // antiparallel: π about any axis perpendicular to u
    axis = cross(u, Math.abs(u[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0]);
    angle = Math.PI;
  } else {
    angle = Math.atan2(Math.hypot(...axis), cos);
  }
  const n = Math.hypot(...axis);
  const s = n < 1e-12 ? 0 : angle / n;
  return axisAngleToMatrix([axis[0] * s, axis[1] * s, axis[2] * s]);
}
