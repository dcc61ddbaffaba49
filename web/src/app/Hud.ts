/** The heads-up display: timings, backend, live errors and a small rolling plot of MPJPE. */
export interface HudValues {
  renderFps: number;
  msPerForward: number;
  msPerWindow: number;
  /** What the foot-contact estimates took per request (ms), where they came. */
  msContacts?: number;
  backend: string;
  /** Which model runs, and for the diffusion model its sampling. */
  model: string;
  mpjpeCm: number;
  lowerPeCm: number;
  jitter: number;
  /** Playback against a ground truth: foot skating (cm/s) and floor penetration (cm), the shown body's and the truth's, over the frames shown so far. */
  footSkatingCmS?: [number, number];
  floorCm?: [number, number];
  /** Live: which feet the foot stage holds planted, or that it is off. */
  feet?: string;
  tracking?: string;
  /** Live: tracking-to-pose latency, median and 95th percentile (ms). */
  latencyMs?: [number, number];
  /** Said when non-finite poses were held back (PoseGuard). */
  poseNote?: string;
  /** In XR: what the calibration measured and its scales. */
  calibration?: string;
  /** In XR: the platform's own body (WebXR body tracking) against ours, or that there is none. */
  platformBody?: string;
  /** The spread view's lines (SpreadView), while it is on. */
  spread?: string[];
}

export class Hud {
  private readonly text: HTMLPreElement;
  private readonly plot: HTMLCanvasElement;
  private readonly history: number[] = [];

  constructor(container: HTMLElement) {
    const panel = document.createElement('div');
    panel.id = 'hud';
    this.text = document.createElement('pre');
    this.plot = document.createElement('canvas');
    this.plot.width = 220;
    this.plot.height = 60;
    panel.append(this.text, this.plot);
    container.append(panel);
  }

  /** The last lines shown (the XR panel shows the same inside a session). */
  lines: string[] = [];

  update(v: HudValues, pushSample: boolean): void {
    const f = (x: number, d = 1) => (Number.isFinite(x) ? x.toFixed(d) : '–');
    this.lines = [
      `render     ${f(v.renderFps, 0)} fps`,
      `denoiser   ${f(v.msPerForward, 2)} ms / call`,
      `window     ${f(v.msPerWindow, 1)} ms${v.msContacts !== undefined ? ` (+ contacts ${f(v.msContacts, 1)} ms)` : ''}`,
      `backend    ${v.backend}`,
      `model      ${v.model}`,
      `MPJPE      ${f(v.mpjpeCm)} cm`,
      `Lower PE   ${f(v.lowerPeCm)} cm`,
      `jitter     ${f(v.jitter / 100, 2)} (m/s³ ÷ 100)`,
      ...(v.footSkatingCmS ? [`skating    ${f(v.footSkatingCmS[0])} cm/s (truth ${f(v.footSkatingCmS[1])})`] : []),
      ...(v.floorCm ? [`floor      ${f(v.floorCm[0], 2)} cm under (truth ${f(v.floorCm[1], 2)})`] : []),
      ...(v.feet ? [`feet       ${v.feet}`] : []),
      ...(v.tracking ? [`tracking   ${v.tracking}`] : []),
      ...(v.calibration ? [`body       ${v.calibration}`] : []),
      ...(v.latencyMs ? [`latency    ${f(v.latencyMs[0], 0)} ms median, ${f(v.latencyMs[1], 0)} ms p95`] : []),
      ...(v.poseNote ? [`pose       ${v.poseNote}`] : []),
      ...(v.platformBody ? [`platform   ${v.platformBody}`] : []),
      ...(v.spread ?? []).map((line, i) => `${i ? '' : 'spread'}`.padEnd(11) + line),
    ];
    this.text.textContent = this.lines.join('\n');
    if (pushSample && Number.isFinite(v.mpjpeCm)) {
      this.history.push(v.mpjpeCm);
      if (this.history.length > 220) this.history.shift();
      this.draw();
    }
  }

  private draw(): void {
    const ctx = this.plot.getContext('2d')!;
    const { width: w, height: h } = this.plot;
    ctx.clearRect(0, 0, w, h);
    ctx.fillStyle = 'rgba(20,22,28,0.6)';
    ctx.fillRect(0, 0, w, h);
    const top = Math.max(10, ...this.history);
    ctx.strokeStyle = '#f0a04b';
    ctx.beginPath();
    this.history.forEach((v, i) => {
      const x = (i / 219) * w;
      const y = h - (v / top) * (h - 12) - 2;
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    });
    ctx.stroke();
    ctx.fillStyle = '#9aa3b2';
    ctx.font = '10px system-ui';
    ctx.fillText(`MPJPE (cm), max ${top.toFixed(0)}`, 4, 10);
  }
}
