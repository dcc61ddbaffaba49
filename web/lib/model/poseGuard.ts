/**
 * The last line before the avatar: a pose with a non-finite number in it (from the model, the IK
 * or the filter) is never drawn; the last good pose is held for that frame instead, and counted,
 * so that the HUD can say so.
 */
import type { PoseFrame } from './synthesis';

export function isFinitePose(pose: PoseFrame): boolean {
  return pose.rootPos.every(Number.isFinite) && pose.localRot.every((m) => m.every(Number.isFinite));
}

export class PoseGuard {
  private lastGood: PoseFrame | null = null;
  /** Frames whose pose was not finite (the last good one was shown, or none before there was one). */
  held = 0;
  /** Frames whose pose was finite and drawn. */
  passed = 0;

  pass(pose: PoseFrame | null): PoseFrame | null {
    if (!pose) return null;
    if (isFinitePose(pose)) {
      this.lastGood = pose;
      this.passed++;
      return pose;
    }
    this.held++;
    return this.lastGood;
  }

  /** For the HUD: empty while every pose has been finite. */
  note(): string {
    return this.held ? `held the last good pose for ${this.held} frame${this.held === 1 ? '' : 's'} (non-finite output)` : '';
  }
}
