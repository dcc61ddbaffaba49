/**
 * An emulated Quest 3 (iwer, the Immersive Web Emulation Runtime) for the WebXR path without a
 * headset: `?xr=emulate` installs it, and its headset and controllers then follow a recording's
 * head and wrists (through the inverse of the offsets that readXrFrame applies), as a person of
 * `userScale` times the model's size would move. Each controller is placed so that its grip
 * space, and each tracked hand so that its wrist joint, carries to the recording's wrist (iwer puts
 * those at an offset from the input's own origin, measured from the first XR frame that has them).
 * Tests and `npm run bench:xr` drive it.
 */
import { metaQuest3, XRDevice } from 'iwer';
import { matrixToQuat, quatToMatrix, type Vec3 } from '../../lib/kinematics/rotations';
import type { JointSample } from '../../lib/live/TrackingResampler';
import { compose, fromTransform, GRIP_TO_WRIST, HAND_WRIST_TO_WRIST, invert, type Side, toSource, VIEWER_TO_HEAD } from '../../lib/xr/xrPoses';
import { recordingSample } from '../live/recordingStream';
import type { Recording } from '../recording/recording';

type Placeable = { position: { x: number; y: number; z: number; set(x: number, y: number, z: number): unknown };
  quaternion: { x: number; y: number; z: number; w: number; set(x: number, y: number, z: number, w: number): unknown } };

const poseOf = (o: Placeable): JointSample => ({ rot: quatToMatrix([o.quaternion.x, o.quaternion.y, o.quaternion.z, o.quaternion.w]), pos: [o.position.x, o.position.y, o.position.z] });

export class EmulatedHeadset {
  readonly device = new XRDevice(metaQuest3);
  private recording: Recording | null = null;
  private startMs = 0;
  /** Seconds into the recording to stand still at, or null while it plays. */
  private heldAt: number | null = null;
  /** Per input kind and side: the read space (grip, wrist joint) in the input's own frame. */
  private readonly offsets: Record<'controller' | 'hand', Partial<Record<Side, JointSample>>> = { controller: {}, hand: {} };
  /** Where the last update meant each wrist joint to be (room metres). */
  readonly wristTargets: Partial<Record<Side, JointSample>> = {};
  /** Seconds into the recording at the last update (not wrapped at its end). */
  time = 0;
  userScale = 1;

  constructor() {
    this.device.installRuntime({ forceInstall: true });
  }

  /** From now on the headset and controllers replay `recording` (looping) from its start. */
  follow(recording: Recording, now = performance.now()): void {
    this.recording = recording;
    this.startMs = now;
    this.heldAt = null;
  }

  /** Stands still at `seconds` into `recording` (the person stops there). */
  holdAt(recording: Recording, seconds: number): void {
    this.recording = recording;
    this.heldAt = seconds;
  }

  /** Tracked hands instead of controllers (or back). */
  useHands(on: boolean): void {
    this.device.primaryInputMode = on ? 'hand' : 'controller';
  }

  /** Switches a controller off (out of view, asleep) or back on. */
  setConnected(side: Side, connected: boolean): void {
    this.controller(side).connected = connected;
  }

  /** Presses and releases the trigger (a WebXR select): the page calibrates. */
  pullTrigger(side: Side): void {
    this.click(side, 'trigger');
  }

  /** Squeezes and releases the grip: the page switches views. */
  squeeze(side: Side): void {
    this.click(side, 'squeeze');
  }

  /** Presses and releases A (right) or X (left): the page starts or stops recording the session. */
  pressRecordButton(side: Side): void {
    this.click(side, side === 'right' ? 'a-button' : 'x-button');
  }

  private click(side: Side, button: string): void {
    const controller = this.controller(side);
    controller.updateButtonValue(button, 1);
    setTimeout(() => controller.updateButtonValue(button, 0), 150);
  }

  /** Moves the device to where the recording is at `now` (page frame clock, ms); `frame` and its
   * reference space let it measure the hands' wrist joints. */
  update(now: number, frame?: XRFrame, space?: XRReferenceSpace | null): void {
    if (frame && space) this.measureOffsets(frame, space);
    if (!this.recording) return;
    this.time = this.heldAt ?? (now - this.startMs) / 1000;
    const sample = recordingSample(this.recording, this.time);
    const place = (target: Placeable, s: JointSample) => {
      target.position.set(s.pos[0], s.pos[1], s.pos[2]);
      const q = matrixToQuat(s.rot);
      target.quaternion.set(q[0], q[1], q[2], q[3]);
    };
    const [head, left, right] = sample.joints;
    const size = 1 / this.userScale;
    place(this.device, toSource(head!, VIEWER_TO_HEAD, size));
    const kind = this.device.primaryInputMode;
    for (const [side, wrist] of [['left', left], ['right', right]] as const) {
      this.wristTargets[side] = { rot: wrist!.rot, pos: wrist!.pos.map((v) => v * this.userScale) as Vec3 };
      const input = kind === 'hand' ? this.device.hands[side] : this.controller(side);
      const target = toSource(wrist!, (kind === 'hand' ? HAND_WRIST_TO_WRIST : GRIP_TO_WRIST)[side], size);
      const offset = this.offsets[kind][side];
      if (input) place(input, offset ? compose(target, invert(offset)) : target);
    }
  }

  private measureOffsets(frame: XRFrame, space: XRReferenceSpace): void {
    const kind = this.device.primaryInputMode;
    for (const source of frame.session.inputSources) {
      const side = source.handedness;
      if ((side !== 'left' && side !== 'right') || this.offsets[kind][side]) continue;
      const input = kind === 'hand' ? this.device.hands[side] : this.device.controllers[side];
      const joint = source.hand?.get('wrist');
      const pose = kind === 'hand' ? (joint && frame.getJointPose?.(joint, space)) : source.gripSpace && frame.getPose(source.gripSpace, space);
      if (input && pose) this.offsets[kind][side] = compose(invert(poseOf(input)), fromTransform(pose.transform));
    }
  }

  controller(side: Side) {
    const controller = this.device.controllers[side];
    if (!controller) throw new Error(`the emulated device has no ${side} controller`);
    return controller;
  }
}
