/**
 * A motion model whose every window is the mean of its motion of the tracking and of the tracking's
 * mirror image (left and right swapped), mirrored back: the twin of export/bodiffusion/synthesis/
 * inference.py's MirrorAveraged, which says why. Twice the inner model's forwards, each window beside its
 * mirror image in the same call (an int8 graph, one window a call, scales its activations over a call's
 * whole input: Python pairs them alike), so that a pair costs what two samples in one batch cost.
 */
import { mirrorCondition, mirrorMotion } from '../kinematics/features';
import type { MotionModel } from './synthesis';

export class MirrorAveraged implements MotionModel {
  readonly window: number;
  readonly fps: number;
  readonly fixedNoise?: boolean;

  constructor(readonly inner: MotionModel) {
    this.window = inner.window;
    this.fps = inner.fps;
    this.fixedNoise = inner.fixedNoise;
  }

  async predict(cond: Float32Array, batch: number, frames: ArrayLike<number>): Promise<Float32Array> {
    const mirrored = mirrorCondition(cond);
    const perWindow = cond.length / batch;
    const framesPer = frames.length / batch;
    const pairs = new Float32Array(2 * cond.length);
    const pairFrames = new Int32Array(2 * frames.length);
    for (let b = 0; b < batch; b++) {  // window b, then its mirror image
      pairs.set(cond.subarray(b * perWindow, (b + 1) * perWindow), 2 * b * perWindow);
      pairs.set(mirrored.subarray(b * perWindow, (b + 1) * perWindow), (2 * b + 1) * perWindow);
      for (let i = 0; i < framesPer; i++) pairFrames[2 * b * framesPer + i] = pairFrames[(2 * b + 1) * framesPer + i] = frames[b * framesPer + i];
    }
    const out = await this.inner.predict(pairs, 2 * batch, pairFrames);
    const perMotion = out.length / (2 * batch);
    const mean = new Float32Array(batch * perMotion);
    for (let b = 0; b < batch; b++) {
      const own = out.subarray(2 * b * perMotion, (2 * b + 1) * perMotion);
      const back = mirrorMotion(out.slice((2 * b + 1) * perMotion, (2 * b + 2) * perMotion));
      for (let i = 0; i < perMotion; i++) mean[b * perMotion + i] = (own[i] + back[i]) / 2;
    }
    return mean;
  }
}
