/**
 * Placeholder demo until the model and avatar land: plays one real captured window through the
 * TypeScript forward kinematics and draws it as a stick figure, with the three tracked points.
 */
import clip from '../../tests/fixtures/features.json';
import { condition, type TrackingFrame } from './kinematics/features';
import { type Mat3, type Vec3, fromRows } from './kinematics/rotations';
import { TRACKED, defaultSkeleton } from './kinematics/skeleton';

const canvas = document.querySelector<HTMLCanvasElement>('#view')!;
const status = document.querySelector<HTMLParagraphElement>('#status')!;
const ctx = canvas.getContext('2d')!;

const poses = clip.local_rot.map((frame, f) => {
  const localRot: Mat3[] = frame.map((rows) => fromRows(rows));
  return defaultSkeleton.forwardKinematics(localRot, clip.root_pos[f]);
});
const tracking: TrackingFrame[] = poses.map((p) => ({
  rot: TRACKED.map((j) => p.globalRot[j]) as TrackingFrame['rot'],
  pos: TRACKED.map((j) => p.globalPos[j]) as TrackingFrame['pos'],
}));
const { frame } = condition(tracking, clip.fps);
status.textContent = `${poses.length} frames at ${clip.fps} Hz · canonical frame: head at ` +
  `(${frame.trans[0].toFixed(2)}, ${frame.trans[2].toFixed(2)}) m · source: ${clip.source}`;

// Three-quarter view: x to the right, depth foreshortened, y up; centred on the first pelvis.
const centre = poses[0].globalPos[0];
function project(p: Vec3): [number, number] {
  const x = p[0] - centre[0];
  const z = p[2] - centre[2];
  return [canvas.width / 2 + 260 * (x + 0.5 * z), canvas.height - 40 - 260 * (p[1] + 0.25 * z)];
}

function draw(f: number): void {
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  ctx.strokeStyle = '#3a3f4b';
  ctx.beginPath();
  ctx.moveTo(0, canvas.height - 40);
  ctx.lineTo(canvas.width, canvas.height - 40);
  ctx.stroke();
  const pos = poses[f].globalPos;
  ctx.strokeStyle = '#f0a04b';
  ctx.lineWidth = 4;
  defaultSkeleton.parents.forEach((p, j) => {
    if (p < 0) return;
    const [x0, y0] = project(pos[p]);
    const [x1, y1] = project(pos[j]);
    ctx.beginPath();
    ctx.moveTo(x0, y0);
    ctx.lineTo(x1, y1);
    ctx.stroke();
  });
  ctx.fillStyle = '#5ab0ff';
  for (const j of TRACKED) {
    const [x, y] = project(pos[j]);
    ctx.beginPath();
    ctx.arc(x, y, 8, 0, 2 * Math.PI);
    ctx.fill();
  }
}

let start = performance.now();
function tick(now: number): void {
  const f = Math.floor(((now - start) / 1000) * clip.fps);
  if (f >= poses.length) start = now;
  draw(Math.min(f, poses.length - 1));
  requestAnimationFrame(tick);
}
requestAnimationFrame(tick);
