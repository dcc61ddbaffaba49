/**
 * The page's lil-gui panel: its controllers show and set the settings; what a change sets in motion
 * (a new synthesis, another backend, a recording loaded…) is the page's (PanelActions).
 */
import GUI, { type Controller } from 'lil-gui';
import { pickFile } from './files';
import { type Quality, type Settings, SPREAD_SAMPLES } from './settings';

export interface PanelActions {
  /** Starts the source the settings name. */
  applySource(): void;
  loadShippedRecording(file: string): Promise<void>;
  /** A recording (.json) or an avatar (.glb, .vrm). */
  openFile(file: File): Promise<void>;
  /** The clock was moved by hand. */
  timeChanged(): void;
  /** The mode, model or IK changed: the poses are synthesised anew. */
  recompute(): Promise<void>;
  /** The foot stage was turned on or off: the poses shown are placed anew (no new synthesis). */
  feetChanged(): void;
  /** The user chose the sampling (steps, samples). */
  samplingChanged(): void;
  /** Loads the model on the backend the settings name. */
  startEngine(): Promise<void>;
  setQuality(quality: Quality): void;
  downloadBvh(): void;
  toggleSessionRecording(): void;
}

/** A shipped recording, as public/recordings/index.json lists it. */
export interface ShippedRecording {
  file: string;
  title: string;
}

export class Panel {
  private readonly timeSlider: Controller;

  constructor(settings: Settings, recordings: ShippedRecording[], page: PanelActions) {
    const gui = new GUI({ title: 'bodiffusion' });
    const open = (accept: string) => () => pickFile(accept, (file) => void page.openFile(file));
    gui.add(settings, 'source', { 'recording (playback)': 'recording', 'live: recording as a stream': 'stream', 'live: desktop puppet (WASDQE C, shift-drag)': 'puppet' })
      .name('source').onChange(() => page.applySource());
    gui.add(settings, 'recording', Object.fromEntries(recordings.map((r) => [r.title, r.file]))).name('recording')
      .onChange((file: string) => void page.loadShippedRecording(file));
    gui.add({ open: open('.json,application/json') }, 'open').name('open recording…');
    gui.add(settings, 'playing').name('play').listen();
    this.timeSlider = gui.add(settings, 'time', 0, 60, 0.01).name('time (s)').listen().onChange(() => page.timeChanged());
    gui.add(settings, 'speed', 0.1, 2, 0.05).name('speed');
    gui.add(settings, 'mode', { 'offline (whole clip)': 'offline', 'streaming (causal)': 'streaming' }).name('mode').onChange(() => void page.recompute());
    gui.add(settings, 'model', { 'BoDiffusion': 'diffusion', 'regression baseline': 'regression' }).name('model').onChange(() => void page.recompute());
    gui.add(settings, 'steps', 1, 50, 1).name('DDIM steps').listen().onFinishChange(() => page.samplingChanged());
    gui.add(settings, 'samples', 1, 8, 1).name('samples averaged').listen().onFinishChange(() => page.samplingChanged());
    gui.add(settings, 'mirror').name('mirror-averaged').listen().onChange(() => page.samplingChanged());
    gui.add(settings, 'smoothing').name('smoothing (1€, streaming/live)');
    gui.add(settings, 'reach').name('hands on tracking (IK)').onChange(() => void page.recompute());
    gui.add(settings, 'feet').name('feet on the floor').onChange(() => page.feetChanged());
    gui.add(settings, 'backend', { automatic: 'auto', WebGPU: 'webgpu', WASM: 'wasm' }).name('backend').onChange(() => void page.startEngine());
    gui.add(settings, 'ghost', { beside: 'beside', overlaid: 'overlaid', hidden: 'hidden' }).name('ground truth');
    gui.add(settings, 'errorColours').name('error colours');
    const spreads = Array.from({ length: SPREAD_SAMPLES.max - SPREAD_SAMPLES.min + 1 }, (_, i) => SPREAD_SAMPLES.min + i);
    gui.add(settings, 'spread', { off: 0, ...Object.fromEntries(spreads.map((k) => [`${k} samples (BoDiffusion's)`, k])) }).name('spread').listen();
    gui.add(settings, 'quality', { high: 'high', 'low (weak GPU)': 'low' }).name('render quality').onChange((q: Quality) => page.setQuality(q));
    gui.add({ bvh: () => page.downloadBvh() }, 'bvh').name('export BVH');
    gui.add({ record: () => page.toggleSessionRecording() }, 'record').name('record live session (again: save)');
    gui.add(settings, 'view', { mirror: 'mirror', 'first person': 'first-person' }).name('XR view').listen();
    gui.add({ glb: open('.glb,.gltf,.vrm') }, 'glb').name('load GLB / VRM avatar…');
  }

  /** The shipped recordings (none where the list cannot be read). */
  static async shippedRecordings(): Promise<ShippedRecording[]> {
    return fetch('recordings/index.json').then((r) => r.json()).catch(() => []);
  }

  /** The time slider's end: the recording's length in seconds. */
  setDuration(seconds: number): void {
    this.timeSlider.max(seconds);
  }
}
