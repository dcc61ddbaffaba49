/**
 * The page's settings (what the panel shows and sets, and the tests read and set as
 * `window.__bodiffusion.state`) and the options the address starts the page with.
 */
import type { Backend, ModelName } from '../../lib/worker/protocol';
import type { ViewMode } from '../../lib/xr/BodyView';
import { PageQuery } from './PageQuery';

/** Where the shown body comes from: the recording played back, or a live source (WebXR while a session runs). */
export type SourceName = 'recording' | 'stream' | 'puppet' | 'xr';
export type Quality = 'high' | 'low';

export interface Settings {
  source: SourceName;
  /** The shipped recording's file (public/recordings/). */
  recording: string;
  mode: 'offline' | 'streaming';
  model: ModelName;
  /** The 1€ filter on streamed and live poses. */
  smoothing: boolean;
  /** The head and wrists put at their tracking (IK). */
  reach: boolean;
  /** The foot stage: planted feet held where they were put down, none under the floor (IK on the legs). */
  feet: boolean;
  steps: number;
  samples: number;
  /** Each window also read mirrored (left and right swapped) and the two motions averaged: twice the forwards. */
  mirror: boolean;
  speed: number;
  playing: boolean;
  /** Seconds into the recording. */
  time: number;
  ghost: 'beside' | 'overlaid' | 'hidden';
  errorColours: boolean;
  /** The spread view: this many samples of BoDiffusion drawn around the body (0: off). */
  spread: number;
  backend: Backend | 'auto';
  view: ViewMode;
  quality: Quality;
}

/** The spread view's samples: two at least (one has no spread); as many as `samples averaged` at most. */
export const SPREAD_SAMPLES = { min: 2, max: 8 };
/** Their DDIM steps: at the page's one step BoDiffusion's own samples are half a centimetre apart (too close to
 * draw), at five they spread 2 cm and still rank where the shown body errs (the model card's *Spread*). */
export const SPREAD_STEPS = 5;

export interface PageOptions {
  settings: Settings;
  /** ?render-scale=10: the canvas and XR framebuffer at 10 % (npm run bench:xr measures the pipeline so). */
  renderScale: number;
  /** False with ?draw=off: the frame loop runs (sources, body, HUD) but nothing is rendered (bench:xr: what the GL costs). */
  draw: boolean;
  /** ?steps, ?samples, ?mirror=on|off: the sampling asked for (null: the model's default). */
  asked: { steps: number | null; samples: number | null; mirror: boolean | null };
  /** ?xr=emulate: an emulated headset (iwer) stands in for a real one. */
  emulateXr: boolean;
  /** False with ?weights=float32: WASM loads the float32 model too, not the sidecar's int8 variant (for comparison). */
  int8: boolean;
  /** The options ignored, and why (said in the status once the model is ready). */
  problems: string[];
}

export function readPageOptions(search: string): PageOptions {
  const query = new PageQuery(search);
  const quality = query.choice<Quality>('quality', ['high', 'low']);
  const settings: Settings = {
    source: query.choice<SourceName>('source', ['recording', 'stream', 'puppet']),
    recording: query.text('recording') ?? 'walk.json',
    mode: query.choice('mode', ['offline', 'streaming'] as const),
    model: query.choice<ModelName>('model', ['diffusion', 'regression']),
    smoothing: query.choice('smoothing', ['on', 'off']) === 'on',
    reach: query.choice('reach', ['on', 'off']) === 'on',
    feet: query.choice('feet', ['locked', 'free']) === 'locked',
    steps: 5,
    samples: 1,
    mirror: false,
    speed: 1,
    playing: true,
    time: 0,
    ghost: 'beside',
    errorColours: true,
    spread: query.int('spread', SPREAD_SAMPLES.min, SPREAD_SAMPLES.max) ?? 0,
    backend: query.choice<Backend | 'auto'>('backend', ['auto', 'webgpu', 'wasm']),
    view: 'mirror',
    quality,
  };
  return {
    settings,
    renderScale: (query.int('render-scale', 5, 100) ?? 100) / 100,
    draw: query.choice('draw', ['on', 'off']) === 'on',
    asked: { steps: query.int('steps', 1, 50), samples: query.int('samples', 1, 8),
      mirror: query.text('mirror') === null ? null : query.choice('mirror', ['on', 'off']) === 'on' },
    emulateXr: query.choice('xr', ['off', 'emulate']) === 'emulate',
    int8: query.text('weights') !== 'float32',
    problems: query.problems,
  };
}
