/** Live: the desktop puppet (W/A/S/D walk, Q/E turn, C crouch, shift-drag reaches with the right hand). */
import type { FullBody } from '../../lib/FullBody';
import type { DesktopPuppet } from '../live/DesktopPuppet';
import { LiveSource } from './LiveSource';

export class PuppetSource extends LiveSource {
  constructor(body: FullBody, private readonly puppet: DesktopPuppet) {
    super(body);
  }

  protected read(now: number): void {
    this.body.pushSample(this.puppet.sample(now / 1000));
    this.body.update(now);
  }
}
