/**
 * Live from a WebXR headset: each XR frame's headset and controllers (or tracked hands) into the
 * body. At the session's first frame the mirror (and the XR panel beside it) is put in front of the
 * user; on a trigger pull (or pinch) the user's height is calibrated, and their arms where they stand
 * in a T-pose (else the arms are left the model's, and the status says why); A / X are polled (recording);
 * the view (mirror or first person) follows the settings, the avatar's head hidden in first person.
 * Where the browser has body tracking, the platform's own body comes along for comparison.
 */
import * as THREE from 'three';
import type { FullBody } from '../../lib/FullBody';
import { MIRROR_DISTANCE_M } from '../../lib/xr/BodyView';
import { type BodyDisplay, GHOST_OFFSET } from '../app/BodyDisplay';
import type { Settings } from '../app/settings';
import type { StatusLine } from '../app/StatusLine';
import { PlatformComparison } from '../xr/PlatformComparison';
import type { XrPanel } from '../xr/XrPanel';
import type { XrSession } from '../xr/XrSession';
import { LiveSource } from './LiveSource';
import type { SourceFrame } from './Source';

export class XrSource extends LiveSource {
  /** The platform's own body against ours (the HUD's line, the second ghost, the tests). */
  readonly platform = new PlatformComparison();
  private placeMirror = true;
  private calibrating = false;

  constructor(body: FullBody, private readonly xr: XrSession, private readonly display: BodyDisplay, private readonly panel: XrPanel,
    private readonly settings: Settings, private readonly status: StatusLine) {
    super(body);
  }

  /** Calibrates at the next frame that tracks the head. */
  calibrate(): void {
    this.calibrating = true;
  }

  frame(now: number, dt: number, xrFrame?: XRFrame): SourceFrame {
    const shown = super.frame(now, dt, xrFrame);
    const platform = this.platform.update(xrFrame, this.xr.space, shown.pose, this.body.scale);
    return { ...shown, platform, hud: { ...shown.hud, platformBody: this.platform.label, calibration: calibrationLine(this.body) } };
  }

  protected read(now: number, frame?: XRFrame): void {
    // The unscaled head only when asked for: the body reads the frame once more below.
    const head = this.placeMirror || this.calibrating ? this.xr.head(frame) : null;
    if (head) {
      const forward = new THREE.Vector3(head.rot[2], head.rot[5], head.rot[8]);  // the head joint faces its +Z
      const at = new THREE.Vector3(...head.pos);
      this.display.view.placeMirror(at, forward);
      this.panel.place(at.clone().addScaledVector(forward.setY(0).normalize(), MIRROR_DISTANCE_M), at, GHOST_OFFSET);
      this.placeMirror = false;
    }
    if (head && this.calibrating) {
      this.calibrating = false;
      this.calibrateNow();
    }
    this.xr.pollButtons(frame);
    this.display.view.mode = this.settings.view;
    this.display.view.update();
    this.display.setHeadVisible(this.settings.view !== 'first-person');
    if (frame && this.xr.space) this.body.updateFromXRFrame(frame, this.xr.space, now);
    else this.body.update(now);
  }

  /** Height and arms from a T-pose; where it is not one, the height alone, the status saying why the arms were not measured. */
  private calibrateNow(): void {
    let armsNote = '';
    try {
      try {
        this.body.calibrate({ pose: 'T' });
      } catch (err) {
        this.body.calibrate();  // the height's own error, if that is what failed
        armsNote = ` Arms not measured (${(err as Error).message}): left the model's.`;
      }
    } catch (err) {
      this.status.say(`Calibration failed: ${(err as Error).message}`, 'error');
      return;
    }
    const { headHeight, scale, span, armScale } = this.body.calibration;
    const arms = span === null ? '' : `; arm span ${span.toFixed(2)} m, hands' reach scaled by ${armScale.toFixed(3)}`;
    this.status.say(`Calibrated: head joint ${headHeight!.toFixed(2)} m above the floor, tracking scaled by ${scale.toFixed(3)}${arms}.${armsNote}`);
  }
}

/** The HUD's line: what the calibration measured (head joint's height, arm span) and its scales. */
function calibrationLine(body: FullBody): string {
  const { headHeight, scale, span, armScale } = body.calibration;
  if (headHeight === null) return 'none: stand in a T-pose, pull a trigger';
  return `head ${headHeight.toFixed(2)}${span === null ? ' m' : `, span ${span.toFixed(2)} m`}: ×${scale.toFixed(3)}, `
    + (span === null ? 'arms not measured' : `arms ×${armScale.toFixed(3)}`);
}
