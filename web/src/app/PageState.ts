/**
 * The page's state and its transitions, in one place: the settings (the panel's), the model
 * (loading, ready, on which backend; a worker that dies is replaced), the recording played, the
 * source shown (playback, or a live source on FullBody: WebXR while a session runs), the avatar
 * and the live session's recording. The sources, the panel and the drawing read it; every change
 * goes through its methods.
 */
import { GlbAvatar } from '../../lib/avatar/GlbAvatar';
import type { Engine } from '../../lib/Engine';
import { FullBody } from '../../lib/FullBody';
import { defaultSkeleton as skeleton } from '../../lib/kinematics/skeleton';
import { initialSampling, samplingLabel } from '../../lib/model/pageSampling';
import { PoseGuard } from '../../lib/model/poseGuard';
import type { ModelFiles, ModelName, Sampling } from '../../lib/worker/protocol';
import { writeBvh } from '../export/bvh';
import type { DesktopPuppet } from '../live/DesktopPuppet';
import { SessionRecorder } from '../live/SessionRecorder';
import { MAX_BYTES, parseRecording } from '../recording/recording';
import { MODEL_FPS, resampleRecording } from '../recording/resample';
import type { LiveSource } from '../sources/LiveSource';
import { Playback } from '../sources/Playback';
import { PuppetSource } from '../sources/PuppetSource';
import type { Source } from '../sources/Source';
import { StreamSource } from '../sources/StreamSource';
import { XrSource } from '../sources/XrSource';
import type { XrPanel } from '../xr/XrPanel';
import { XrSession } from '../xr/XrSession';
import type { BodyDisplay } from './BodyDisplay';
import { saveFile } from './files';
import type { Panel, PanelActions } from './Panel';
import type { PageOptions, Quality, Settings, SourceName } from './settings';
import type { Stage } from './Stage';
import type { StatusLine } from './StatusLine';

/** What the page is made of (main.ts makes them). */
export interface PageParts {
  engine: Engine;
  stage: Stage;
  display: BodyDisplay;
  xrPanel: XrPanel;
  status: StatusLine;
  puppet: DesktopPuppet;
}

/** The shipped models' files; absolute, as the worker resolves relative URLs against its own script. */
function shippedModels(int8: boolean): Record<ModelName, ModelFiles> {
  const url = (path: string) => new URL(path, document.baseURI).href;
  return {
    diffusion: { onnx: url('models/bodiffusion.onnx'), json: url('models/bodiffusion.json'), int8 },
    regression: { onnx: url('models/regression.onnx'), json: url('models/regression.json'), int8 },
  };
}

export class PageState implements PanelActions {
  readonly settings: Settings;
  readonly status: StatusLine;
  readonly playback: Playback;
  readonly xr: XrSession;
  /** A non-finite pose is never drawn: the last good one is held (for playback and live alike). */
  readonly guard = new PoseGuard();
  readonly recorder = new SessionRecorder(30);
  /** Joints the replayed stream drops on purpose (tests, demos). */
  readonly droppedJoints = new Set<number>();
  /** The live source shown, or null while the recording plays back. */
  live: LiveSource | null = null;
  /** The panel, once it is built (it waits for the list of recordings). */
  panel: Panel | null = null;
  modelReady = false;
  /** The HUD's backend line: which runs, and why. */
  backendLabel = 'loading…';
  private samplingChosen = false;  // the sampler's settings start as the query's or the shipped model's
  private modelSampling: Sampling | null = null;  // the shipped model's defaults, once it is loaded
  private workerLost: string | null = null;
  private sourceBeforeXr: SourceName;

  constructor(private readonly options: PageOptions, private readonly parts: PageParts) {
    this.settings = options.settings;
    this.status = parts.status;
    this.playback = new Playback(parts.engine, this, this.guard);
    this.sourceBeforeXr = this.settings.source;
    // A worker that dies is replaced; the page says so, and once the new one is ready, that it was.
    parts.engine.onLost = (reason) => {
      this.workerLost = `The inference worker stopped (${reason}) and was started again.`;
      this.status.say(`The inference worker stopped (${reason}): starting a new one…`, 'error');
      void this.startEngine();
    };
    this.xr = new XrSession(parts.stage.renderer, document.body, {
      start: (mode) => this.enterXr(mode),
      end: () => this.leaveXr(),
      calibrate: () => { if (this.live instanceof XrSource) this.live.calibrate(); },
      toggleView: () => { this.settings.view = parts.display.view.toggle(); },
      toggleRecording: () => this.toggleSessionRecording(),
    });
  }

  /** The source of this display frame: the live one (once the model is ready: null before), or playback. */
  source(): Source | null {
    if (this.live) return this.modelReady ? this.live : null;
    return this.playback;
  }

  sampling(): Sampling {
    return { steps: this.settings.steps, samples: this.settings.samples, mirror: this.settings.mirror };
  }

  /** The HUD's model line: the model, its sampling, and what finishes its poses. */
  modelLabel(): string {
    const s = this.settings;
    const streamed = s.source !== 'recording' || s.mode === 'streaming';
    return (s.model === 'diffusion' ? `BoDiffusion, ${samplingLabel(this.sampling(), this.modelSampling)}`
      : `regression baseline${s.mirror ? ', mirror-averaged' : ''}`)
      + (streamed && s.smoothing ? ', 1€ filter' : '') + (s.reach ? ', IK' : '');
  }

  /** (Re)starts the worker on the backend the settings name; the first start also sets the sampling. */
  async startEngine(): Promise<void> {
    const { engine } = this.parts;
    this.modelReady = false;
    this.backendLabel = 'loading…';
    engine.onProgress = (file, loaded, total) => {
      const pct = total ? ` ${Math.round((100 * loaded) / total)}%` : ` ${(loaded / 2 ** 20).toFixed(1)} MiB`;
      this.status.say(`Loading ${file}…${pct}`);
    };
    try {
      const ready = await engine.start(this.settings.backend, shippedModels(this.options.int8));
      if (!this.samplingChosen) {  // the first start only: a backend switch keeps what the user has
        this.samplingChosen = true;
        this.modelSampling = ready.defaultSampling;
        const { note, ...initial } = initialSampling(ready.defaultSampling, ready.backend, this.options.asked);
        Object.assign(this.settings, initial);
        const { problems } = this.options;
        this.status.notice = { text: [note, ...problems].join(' ').trim(), kind: problems.length ? 'error' : 'info' };
      }
      this.backendLabel = `${ready.backend} — ${ready.note}`;
      this.modelReady = true;
      if (this.workerLost) this.status.notice = { text: this.workerLost, kind: 'info' };  // said until the user chooses
      this.workerLost = null;
      this.status.say(`Model ready on ${ready.backend}. ${ready.note}. ${this.status.notice.text}`.trim(), this.status.notice.kind);
      await this.recompute();
    } catch (err) {
      this.backendLabel = 'none';
      this.status.say(`The model could not be loaded: ${(err as Error).message}`, 'error');
    }
  }

  recompute(): Promise<void> {
    return this.playback.recompute();
  }

  feetChanged(): void {
    this.playback.feetChanged();  // live sources read the setting at every display frame
  }

  samplingChanged(): void {
    this.status.notice = { text: '', kind: 'info' };  // the user's own choice now
    void this.recompute();
  }

  timeChanged(): void {
    this.playback.timeChanged();
  }

  setQuality(quality: Quality): void {
    this.parts.stage.setQuality(quality, this.options.renderScale);
  }

  /** Starts the source the settings name; a live one afresh (a new body, its window empty). */
  applySource(): void {
    this.live?.dispose();
    this.live = null;
    if (this.settings.source === 'recording') return;
    const { engine, display, puppet, xrPanel } = this.parts;
    const body = FullBody.attach(engine, display.view, () => ({ model: this.settings.model, sampling: this.sampling(), window: engine.ready?.window ?? 0,
      smooth: this.settings.smoothing, reach: this.settings.reach, feet: this.settings.feet }), this.guard);
    // While a new worker starts (engine.onLost), the requests the old one dropped are not news.
    body.onError = (e) => { if (this.modelReady) this.status.say(`Live synthesis failed: ${e.message}`, 'error'); };
    body.onTrackingFrame = (frame) => this.recorder.add(frame, body.session.latestPose());
    this.live = this.settings.source === 'xr' ? new XrSource(body, this.xr, display, xrPanel, this.settings, this.status)
      : this.settings.source === 'puppet' ? new PuppetSource(body, puppet)
        : new StreamSource(body, () => this.playback.recording, this.droppedJoints, puppet);
  }

  /** The panel, once built: a recording that loaded before it gives the time slider its end now. */
  attachPanel(panel: Panel): void {
    this.panel = panel;
    const rec = this.playback.recording;
    if (rec) panel.setDuration(rec.frames / rec.fps);
  }

  async loadRecordingText(text: string, size: number, name: string): Promise<void> {
    try {
      const read = parseRecording(text, size);
      // Synthesis, ghost, metrics and BVH at the model's rate; the clock stays in the recording's seconds.
      const rec = resampleRecording(read, MODEL_FPS);
      this.playback.load(rec);
      this.panel?.setDuration(rec.frames / rec.fps);
      const resampled = rec === read ? '' : ` (resampled to ${rec.frames} at ${rec.fps} Hz for the model)`;
      this.status.say(`${name}: ${read.frames} frames at ${read.fps} Hz${resampled}${rec.source ? ` — ${rec.source}` : ''}`);
      await this.recompute();
    } catch (err) {
      this.status.say(`Could not load ${name}: ${(err as Error).message}. Still playing the previous recording.`, 'error');
    }
  }

  async loadShippedRecording(file: string): Promise<void> {
    const response = await fetch(`recordings/${file}`);
    if (!response.ok) {
      this.status.say(`recordings/${file}: ${response.status} ${response.statusText}`, 'error');
      return;
    }
    const text = await response.text();
    await this.loadRecordingText(text, text.length, file);
  }

  async openFile(file: File): Promise<void> {
    if (/\.(glb|gltf|vrm)$/i.test(file.name)) {
      await this.loadAvatar(file);  // with its own size limit
      return;
    }
    if (file.size > MAX_BYTES) {
      this.status.say(`Could not load ${file.name}: file is ${(file.size / 2 ** 20).toFixed(1)} MiB; recordings are limited to ${MAX_BYTES / 2 ** 20} MiB. Still playing the previous recording.`, 'error');
      return;
    }
    await this.loadRecordingText(await file.text(), file.size, file.name);
  }

  async loadAvatar(file: File): Promise<void> {
    try {
      const avatar = await GlbAvatar.load(file, skeleton);
      this.parts.display.setAvatar(avatar);
      this.status.say(`Avatar ${file.name}: ${avatar.mappedCount} of 22 joints mapped (${avatar.rigName})`);
    } catch (err) {
      this.status.say(`Could not use ${file.name} as an avatar: ${(err as Error).message}`, 'error');
    }
  }

  downloadBvh(): void {
    const rec = this.playback.recording;
    const poses = this.playback.poses(this.settings.mode);
    if (!rec || !poses?.length) {
      this.status.say('Nothing synthesised yet to export.', 'error');
      return;
    }
    saveFile(writeBvh(skeleton, poses, rec.fps), `bodiffusion-${this.settings.mode}.bvh`, 'text/plain');
  }

  /** Starts recording the live session, or stops and offers it as a download. */
  toggleSessionRecording(): void {
    const { recorder } = this;
    if (!recorder.recording) {
      recorder.start();
      this.status.say('Recording the live session (tracking and the synthesised body)… press again to stop and download.');
      return;
    }
    recorder.stop();
    try {
      saveFile(recorder.toJson(`live session (${this.settings.source}, ${this.settings.model}), ${new Date().toISOString()}`), 'bodiffusion-session.json', 'application/json');
      this.status.say(`Saved ${recorder.frames} frames (${(recorder.frames / 30).toFixed(1)} s); open it to replay.`);
    } catch (err) {
      this.status.say(`Nothing to save: ${(err as Error).message}`, 'error');
    }
  }

  private enterXr(mode: 'immersive-vr' | 'immersive-ar'): void {
    this.sourceBeforeXr = this.settings.source;
    this.settings.source = 'xr';
    this.applySource();
    this.parts.stage.setPassthrough(mode === 'immersive-ar');
    this.status.say('Stand straight, arms out to the sides (a T-pose), and pull a trigger (or pinch) to calibrate your height and arms; squeeze to switch mirror / first person.');
  }

  private leaveXr(): void {
    const { stage, display, xrPanel } = this.parts;
    this.settings.source = this.sourceBeforeXr;
    this.applySource();
    stage.setPassthrough(false);
    display.view.reset();
    xrPanel.hide();
    display.setHeadVisible(true);
  }
}
