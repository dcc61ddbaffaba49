/**
 * The page's WebXR side: three.js's VR button (and AR button where immersive-ar is offered), the
 * session's lifecycle, and the controller buttons — trigger (or pinch): calibrate; squeeze (grip):
 * switch mirror / first person; A or X: start / stop recording the session. FullBody reads the head
 * and wrists from each XR frame; body tracking is asked for where it is offered (PlatformComparison).
 */
import type * as THREE from 'three';
import { ARButton } from 'three/examples/jsm/webxr/ARButton.js';
import { VRButton } from 'three/examples/jsm/webxr/VRButton.js';
import type { JointSample } from '../../lib/live/TrackingResampler';
import { readXrFrame } from '../../lib/xr/readXrFrame';
import { BODY_TRACKING } from './platformBody';

export interface XrEvents {
  start(mode: 'immersive-vr' | 'immersive-ar'): void;
  end(): void;
  calibrate(): void;
  toggleView(): void;
  toggleRecording(): void;
}

// Body tracking where the browser has it (Meta Quest Browser): the platform's own body, for comparison.
const SESSION_INIT: XRSessionInit = { optionalFeatures: ['hand-tracking', BODY_TRACKING] };
// xr-standard gamepad mapping: button 4 is A on the right controller, X on the left.
const RECORD_BUTTON = 4;

export class XrSession {
  readonly buttons: HTMLElement[] = [];
  private readonly recordButtonDown = new WeakMap<XRInputSource, boolean>();

  constructor(private readonly renderer: THREE.WebGLRenderer, container: HTMLElement, private readonly events: XrEvents) {
    renderer.xr.enabled = true;
    renderer.xr.setReferenceSpaceType('local-floor');
    const vr = VRButton.createButton(renderer, SESSION_INIT);
    container.append(vr);
    this.buttons.push(vr);
    void navigator.xr?.isSessionSupported('immersive-ar').then((ok) => {
      if (!ok) return;
      const ar = ARButton.createButton(renderer, { optionalFeatures: ['local-floor', 'hand-tracking', BODY_TRACKING] });
      ar.style.marginLeft = '130px';
      container.append(ar);
      this.buttons.push(ar);
    }).catch(() => { /* no AR: the VR button alone */ });
    renderer.xr.addEventListener('sessionstart', () => {
      const session = renderer.xr.getSession()!;
      session.addEventListener('select', () => events.calibrate());
      session.addEventListener('squeeze', () => events.toggleView());
      events.start(session.environmentBlendMode === 'opaque' ? 'immersive-vr' : 'immersive-ar');
    });
    renderer.xr.addEventListener('sessionend', () => events.end());
  }

  /** The reference space the session's poses are read in (null outside a session). */
  get space(): XRReferenceSpace | null {
    return this.renderer.xr.getReferenceSpace();
  }

  get active(): boolean {
    return this.renderer.xr.isPresenting;
  }

  /** Fires toggleRecording when A or X went down since the last frame (WebXR has no event for it). */
  pollButtons(frame: XRFrame | undefined): void {
    for (const source of frame?.session.inputSources ?? []) {
      const down = source.gamepad?.buttons[RECORD_BUTTON]?.pressed ?? false;
      if (down && !this.recordButtonDown.get(source)) this.events.toggleRecording();
      this.recordButtonDown.set(source, down);
    }
  }

  /** The head joint in the room, unscaled (for the mirror's place), or null. */
  head(frame: XRFrame | undefined): JointSample | null {
    const space = this.space;
    return frame && space ? readXrFrame(frame, space, 1)[0] : null;
  }
}
