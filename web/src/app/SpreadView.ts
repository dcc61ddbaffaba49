/**
 * The spread view: what diffusion can show and regression cannot. At most once a second (one request
 * at a time) it asks the worker for K samples of the source's current tracking window from BoDiffusion,
 * the shown model, at SPREAD_STEPS DDIM steps (their spread ranks where the shown body errs better than the
 * paper-recipe ε-model's that the view drew before: public/models/eval/spread/bodiffusion-int8.json against
 * epsilon-paper.json), draws them as faint bodies around the shown one,
 * and gives the HUD their per-joint spread and what they cost.
 */
import type { Engine } from '../../lib/Engine';
import type { TrackingFrame } from '../../lib/kinematics/features';
import type { Vec3 } from '../../lib/kinematics/rotations';
import { defaultSkeleton as skeleton } from '../../lib/kinematics/skeleton';
import type { PoseFrame } from '../../lib/model/synthesis';
import type { ModelName, Timing } from '../../lib/worker/protocol';
import type { FaintBodies } from '../avatar/FaintBodies';
import type { Source, SourceFrame } from '../sources/Source';
import { type Settings, SPREAD_STEPS } from './settings';
import { jointSpread, spreadByPart } from './spreadMetrics';
import type { StatusLine } from './StatusLine';
import { Throttle } from './Throttle';

const MODEL: ModelName = 'diffusion';  // the regression has no samples: with it shown, BoDiffusion's spread
export const SPREAD_EVERY_MS = 1000;

/** What the spread view reads of the page. */
export interface SpreadPage {
  readonly settings: Settings;
  readonly modelReady: boolean;
  readonly status: StatusLine;
}

/** The latest samples, of `source`'s window whose newest tracked head was `head`. */
interface Samples { source: Source; poses: PoseFrame[]; perJoint: number[]; head: Vec3; timing: Timing }

export class SpreadView {
  private readonly throttle = new Throttle(SPREAD_EVERY_MS);
  private latest: Samples | null = null;
  private asked: { source: Source; newest: number; samples: number } | null = null;
  private updates = 0;

  constructor(private readonly engine: Engine, private readonly page: SpreadPage, private readonly bodies: FaintBodies) {}

  /** This display frame: new samples when due, the latest drawn with the shown body; the HUD's lines (none while off). */
  frame(now: number, source: Source, shown: SourceFrame): string[] | undefined {
    const k = this.page.settings.spread;
    if (this.latest && (!k || this.latest.source !== source)) {  // off, or another source's samples: none drawn
      this.latest = null;
      this.bodies.hide();
    }
    if (!k) {
      this.asked = null;
      return undefined;
    }
    const window = this.page.modelReady ? source.trackingWindow() : null;
    // The same window again (paused playback) would give the same samples: the noise is the frame numbers'.
    const a = this.asked;
    if (window && !(a?.source === source && a.newest === window.newest && a.samples === k)) {
      this.throttle.run(now, () => {
        this.asked = { source, newest: window.newest, samples: k };
        return this.request(source, window.recent, window.newest, k);
      });
    }
    const latest = this.latest;
    if (latest && shown.tracking) this.bodies.carry(shown.tracking.pos[0][0] - latest.head[0], shown.tracking.pos[0][2] - latest.head[2]);
    return this.hudLines(k);
  }

  /** For the tests: the bodies drawn, the latest spread (cm per joint, legs, the rest) and its cost. */
  state() {
    const l = this.latest;
    const parts = l && spreadByPart(l.perJoint);
    return { drawn: this.bodies.drawn(), samples: l?.poses.length ?? 0, updates: this.updates, spreadCm: l?.perJoint.map((s) => 100 * s) ?? null,
      legsCm: parts ? 100 * parts.legs : null, upperCm: parts ? 100 * parts.upper : null, ms: l?.timing.msPerWindow ?? null };
  }

  private async request(source: Source, recent: TrackingFrame[], newest: number, k: number): Promise<void> {
    try {
      const { poses, timing } = await this.engine.samples(MODEL, { steps: SPREAD_STEPS, samples: k, mirror: false }, recent, newest);
      if (!this.page.settings.spread) return;  // turned off meanwhile
      const perJoint = jointSpread(skeleton, poses);
      if (!this.latest) this.page.status.sayNotice();  // its model's first load said "Loading…" there
      // Each sample's head is at the window's newest tracked head (the pelvis hangs under it).
      this.latest = { source, poses, perJoint, head: recent[recent.length - 1].pos[0], timing };
      this.bodies.setPoses(poses, perJoint);
      this.updates++;
    } catch (err) {
      if (!this.page.modelReady) return;  // a worker restarting drops its requests: not news
      this.page.settings.spread = 0;
      this.page.status.say(`The spread view is off: ${(err as Error).message}`, 'error');
    }
  }

  private hudLines(k: number): string[] {
    const every = `at most every ${(SPREAD_EVERY_MS / 1000).toFixed(1)} s`;
    const l = this.latest;
    if (!l) return [`${k} samples, ${every}: waiting for BoDiffusion…`];
    const { legs, upper } = spreadByPart(l.perJoint);
    return [
      `legs ${(100 * legs).toFixed(1)} cm, upper body ${(100 * upper).toFixed(1)} cm (faint bodies)`,
      `${l.poses.length} samples, ${every}, ${l.timing.msPerWindow.toFixed(0)} ms each (${l.timing.msPerForward.toFixed(0)} ms / denoiser call)`,
      `BoDiffusion's own, ${SPREAD_STEPS} DDIM steps${this.page.settings.model === MODEL ? '' : ', not the shown regression'}`,
    ];
  }
}
