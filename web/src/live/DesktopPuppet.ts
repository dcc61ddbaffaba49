/**
 * Live tracking without a headset: the keyboard walks and turns the head (W/S forward and back,
 * A/D sideways, Q/E turn, C crouch), the mouse (with the button held) reaches with the right hand,
 * and both arms swing while walking.
 */
import { type Mat3, type Vec3, apply, eulerToMatrix, multiply, yawRotation } from '../../lib/kinematics/rotations';
import type { LiveSample } from '../../lib/live/TrackingResampler';

const HEAD_HEIGHT = 1.45;
const WALK_SPEED = 1.2;
const TURN_SPEED = 1.5;
const HANG = [[0.2, -0.7, 0.02], [-0.2, -0.7, 0.02]];
const HAND_ROT = [eulerToMatrix([0, 0, -80], 'XYZ'), eulerToMatrix([0, 0, 80], 'XYZ')];

export class DesktopPuppet {
  private readonly keys = new Set<string>();
  private x = 0;
  private z = 0;
  private yaw = 0;
  private crouch = 0;
  private phase = 0;
  private reach: [number, number] | null = null;
  private last = -1;

  constructor(target: HTMLElement) {
    window.addEventListener('keydown', (e) => this.keys.add(e.key.toLowerCase()));
    window.addEventListener('keyup', (e) => this.keys.delete(e.key.toLowerCase()));
    target.addEventListener('pointermove', (e) => {
      if (!(e.buttons & 1) || !e.shiftKey) return;
      const r = target.getBoundingClientRect();
      this.reach = [(e.clientX - r.left) / r.width * 2 - 1, 1 - (e.clientY - r.top) / r.height * 2];
    });
    target.addEventListener('pointerup', () => { this.reach = null; });
  }

  /** Presses keys as a person would (for tests and demos). */
  press(key: string, down: boolean): void {
    if (down) this.keys.add(key); else this.keys.delete(key);
  }

  sample(time: number): LiveSample {
    const dt = this.last < 0 ? 0 : Math.min(0.1, time - this.last);
    this.last = time;
    const k = (c: string) => (this.keys.has(c) ? 1 : 0);
    this.yaw += (k('q') - k('e')) * TURN_SPEED * dt;
    const forward = k('w') - k('s');
    const side = k('a') - k('d');
    const move = apply(yawRotation(this.yaw), [side, 0, forward]);
    const speed = Math.hypot(forward, side) ? WALK_SPEED / Math.hypot(forward, side) : 0;
    this.x += move[0] * speed * dt;
    this.z += move[2] * speed * dt;
    this.crouch += ((k('c') ? 0.45 : 0) - this.crouch) * Math.min(1, 6 * dt);
    this.phase += (forward || side ? 2 * Math.PI * 0.9 : 0) * dt;
    const yawRot = yawRotation(this.yaw);
    const head: Vec3 = [this.x, HEAD_HEIGHT - this.crouch + 0.015 * Math.abs(Math.sin(this.phase)), this.z];
    const hand = (i: number): { rot: Mat3; pos: Vec3 } => {
      const swing = (i === 0 ? 1 : -1) * 0.18 * Math.sin(this.phase);
      let local = [HANG[i][0], HANG[i][1] + this.crouch * 0.2, HANG[i][2] + swing];
      if (i === 1 && this.reach) local = [-0.25 + 0.35 * this.reach[0], -0.35 + 0.75 * this.reach[1], 0.4];
      const o = apply(yawRot, local);
      return { rot: multiply(yawRot, HAND_ROT[i]), pos: [head[0] + o[0], head[1] + o[1], head[2] + o[2]] };
    };
    return { time, joints: [{ rot: yawRot, pos: head }, hand(0), hand(1)] };
  }
}
