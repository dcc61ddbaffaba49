/**
 * Live: the loaded recording replayed as if it were tracking, read at each display frame (the
 * desktop puppet stands in until a recording is loaded). Joints can be dropped on purpose (tests,
 * demos), as a lost controller would be.
 */
import type { FullBody } from '../../lib/FullBody';
import type { DesktopPuppet } from '../live/DesktopPuppet';
import { recordingSample } from '../live/recordingStream';
import type { Recording } from '../recording/recording';
import { LiveSource } from './LiveSource';

export class StreamSource extends LiveSource {
  constructor(body: FullBody, private readonly recording: () => Recording | null, private readonly dropped: ReadonlySet<number>,
    private readonly puppet: DesktopPuppet) {
    super(body);
  }

  protected read(now: number): void {
    const rec = this.recording();
    this.body.pushSample(rec ? recordingSample(rec, now / 1000, (k) => this.dropped.has(k)) : this.puppet.sample(now / 1000));
    this.body.update(now);
  }
}
