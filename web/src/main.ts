/**
 * The demo page, wired together: recorded 3-point tracking played through the shipped model (in a
 * worker), or live tracking (WebXR, the desktop puppet, a recording replayed as a stream) through
 * FullBody, shown on a skinned avatar beside the ground truth. The page's state and its changes
 * are PageState's; each source yields its display frame (sources/), BodyDisplay draws it, the HUD
 * shows its numbers, the panel (Panel) sets the settings; testApi.ts lets the tests read it all.
 */
import { Engine } from '../lib/Engine';
import { BodyDisplay } from './app/BodyDisplay';
import { onFileDrop } from './app/files';
import { FrameClock } from './app/FrameClock';
import { Hud } from './app/Hud';
import { PageState } from './app/PageState';
import { Panel } from './app/Panel';
import { readPageOptions } from './app/settings';
import { SpreadView } from './app/SpreadView';
import { Stage } from './app/Stage';
import { StatusLine } from './app/StatusLine';
import { installTestApi } from './app/testApi';
import { DesktopPuppet } from './live/DesktopPuppet';
import { XrPanel } from './xr/XrPanel';

// A link can choose what the page starts with: ?recording=salsa.json&model=regression&mode=streaming&backend=wasm
const options = readPageOptions(location.search);
const { settings } = options;
const app = document.querySelector<HTMLDivElement>('#app')!;
// ?quality=low also starts the renderer without antialiasing (fixed once the WebGL context exists).
const stage = new Stage(app, { antialias: settings.quality !== 'low' });
const hud = new Hud(document.body);
const engine = new Engine();
const display = new BodyDisplay(stage);
const xrPanel = new XrPanel();  // the HUD inside XR; not in the body's group, whose mirror would flip its text
stage.scene.add(xrPanel);
stage.setQuality(settings.quality, options.renderScale);
stage.drawing = options.draw;
const status = new StatusLine(document.querySelector<HTMLDivElement>('#status')!);
const puppet = new DesktopPuppet(app);
const clock = new FrameClock();
// An emulated headset (iwer) must be installed before the VR button looks for WebXR.
const emulator = options.emulateXr ? new (await import('./xr/EmulatedHeadset')).EmulatedHeadset() : null;
const page = new PageState(options, { engine, stage, display, xrPanel, status, puppet });
const spread = new SpreadView(engine, page, display.faint);

stage.setFrameCallback((now, xrFrame) => {
  const dt = clock.tick(now);
  emulator?.update(now, xrFrame, page.xr.space);
  const source = page.source();
  const shown = source?.frame(now, dt, xrFrame);
  if (!source || !shown) return;
  const inXr = page.live !== null && page.xr.active;  // the headset's view, not the orbit camera's
  display.show(shown, settings, !inXr);
  hud.update({ renderFps: clock.fps, backend: page.backendLabel, model: page.modelLabel(), poseNote: page.guard.note(),
    spread: spread.frame(now, source, shown), ...shown.hud },
    shown.newFrame);
  const { recorder } = page;
  if (inXr) xrPanel.show(recorder.recording ? [...hud.lines, `REC ${(recorder.frames / 30).toFixed(1)} s (A / X: stop)`] : hud.lines, now);
});

void Panel.shippedRecordings().then((recordings) => page.attachPanel(new Panel(settings, recordings, page)));
onFileDrop((file) => void page.openFile(file));
installTestApi({ page, engine, stage, display, xrPanel, clock, emulator, spread });
page.applySource();
void page.loadShippedRecording(settings.recording).then(() => page.startEngine());
