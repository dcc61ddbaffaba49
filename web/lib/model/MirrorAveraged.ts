/**
 * A motion model whose every window is the mean of its motion of the tracking and of the tracking's
 * mirror image (left and right swapped), mirrored back: the twin of export/bodiffusion/synthesis/
 * inference.py's MirrorAveraged, which says why. Twice the inner model's forwards: the mirror images in a
 * call of their own, as Python runs them (an int8 graph scales its activations over a call's whole input).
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
    const own = await this.inner.predict(cond, batch, frames);
    const ofMirror = mirrorMotion(await this.inner.predict(mirrorCondition(cond), batch, frames));
    return own.map((v, i) => (v + ofMirror[i]) / 2);
  }
}
