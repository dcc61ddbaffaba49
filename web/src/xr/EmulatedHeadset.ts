/**
 * An emulated Quest 3 (iwer, the Immersive Web Emulation Runtime) for the WebXR path without a
 * headset: `?xr=emulate` installs it, and its headset and controllers then follow a recording's
 * head and wrists (through the inverse of the offsets that readXrFrame applies), as a person of
 * `userScale` times the model's size would move. Tests and `npm run bench:xr` drive it.
 */
import { metaQuest3, XRDevice } from 'iwer';
import { matrixToQuat } from '../kinematics/rotations';
import { recordingSample } from '../live/recordingStream';
import type { JointSample } from '../live/TrackingResampler';
import type { Recording } from '../recording/recording';
import { GRIP_TO_WRIST, type Side, toSource, VIEWER_TO_HEAD } from './xrPoses';

export class EmulatedHeadset {
  readonly device = new XRDevice(metaQuest3);
  private recording: Recording | null = null;
  private startMs = 0;
  userScale = 1;

  constructor() {
    this.device.installRuntime({ forceInstall: true });
  }

  /** From now on the headset and controllers replay `recording` (looping) from its start. */
  follow(recording: Recording, now = performance.now()): void {
    this.recording = recording;
    this.startMs = now;
  }

  /** Stops replaying: the headset and controllers stay where they are. */
  freeze(): void {
    this.recording = null;
  }

  /** Switches a controller off (out of view, asleep) or back on. */
  setConnected(side: Side, connected: boolean): void {
    this.controller(side).connected = connected;
  }

  /** Presses and releases the trigger (a WebXR select): the page calibrates. */
  pullTrigger(side: Side): void {
    const controller = this.controller(side);
    controller.updateButtonValue('trigger', 1);
    setTimeout(() => controller.updateButtonValue('trigger', 0), 150);
  }

  /** Squeezes and releases the grip: the page switches views. */
  squeeze(side: Side): void {
    const controller = this.controller(side);
    controller.updateButtonValue('squeeze', 1);
    setTimeout(() => controller.updateButtonValue('squeeze', 0), 150);
  }

  /** Moves the device to where the recording is at `now` (page frame clock, ms). */
  update(now: number): void {
    if (!this.recording) return;
    const sample = recordingSample(this.recording, (now - this.startMs) / 1000);
    const place = (target: { position: { set(x: number, y: number, z: number): unknown }; quaternion: { set(x: number, y: number, z: number, w: number): unknown } }, s: JointSample) => {
      target.position.set(s.pos[0], s.pos[1], s.pos[2]);
      const q = matrixToQuat(s.rot);
      target.quaternion.set(q[0], q[1], q[2], q[3]);
    };
    const [head, left, right] = sample.joints;
    place(this.device, toSource(head!, VIEWER_TO_HEAD, 1 / this.userScale));
    place(this.controller('left'), toSource(left!, GRIP_TO_WRIST.left, 1 / this.userScale));
    place(this.controller('right'), toSource(right!, GRIP_TO_WRIST.right, 1 / this.userScale));
  }

  controller(side: Side) {
    const controller = this.device.controllers[side];
    if (!controller) throw new Error(`the emulated device has no ${side} controller`);
    return controller;
  }
}
