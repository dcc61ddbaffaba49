// A scripted WebXR body (the Body Tracking module's XRFrame.body) for the emulated headset, which
// has none: iwer does not implement body tracking, so these patch its XRFrame in the page. Passed to
// page.evaluate, so each function stands alone.

export interface ScriptedBodyOptions {
  /** The platform joints to give, in our joints' order (PLATFORM_JOINTS). */
  joints: readonly string[];
  /** Where each joint stands: the page's own body's joint (its last frame's, in the room) moved by this. */
  offset: [number, number, number];
}

/** Gives the emulated device 'body-tracking' (so that a session asking for it gets it) and each XR
 * frame a body; `window.__scriptedBody.present = false` takes it away (`frame.body` null). */
export function installScriptedBody({ joints, offset }: ScriptedBodyOptions): void {
  const w = window as any;
  w.__bodiffusion.emulator().device.supportedFeatures.push('body-tracking');
  const spaces = new Map<string, object>(joints.map((name) => [name, { jointName: name }]));
  const index = new Map([...spaces.values()].map((space, j) => [space, j]));
  const proto = w.XRFrame.prototype;
  const getPose = proto.getPose;
  const state = { present: true, getPose };
  w.__scriptedBody = state;
  Object.defineProperty(proto, 'body', { configurable: true, get: () => (state.present ? spaces : null) });
  proto.getPose = function (space: object, base: object) {
    const j = index.get(space);
    if (j === undefined) return getPose.call(this, space, base);
    const ours = w.__bodiffusion.platformBody()?.ours?.[j];
    if (!ours) return undefined;
    const [x, y, z] = [0, 1, 2].map((i) => ours[i] + offset[i]);
    return { transform: { position: { x, y, z, w: 1 }, orientation: { x: 0, y: 0, z: 0, w: 1 } }, emulatedPosition: false };
  };
}

export function uninstallScriptedBody(): void {
  const w = window as any;
  const features: string[] = w.__bodiffusion.emulator().device.supportedFeatures;
  features.splice(features.indexOf('body-tracking'), 1);
  const proto = w.XRFrame.prototype;
  delete proto.body;
  proto.getPose = w.__scriptedBody.getPose;
  delete w.__scriptedBody;
}
