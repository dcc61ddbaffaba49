/**
 * `window.__bodiffusion`: the page's state for the browser tests (tests/browser), `npm run bench:xr`
 * and `npm run soak`; it reads the page and drives what a person would (files, sources, the
 * emulated headset, the session recorder).
 */
import type { Engine } from '../../lib/Engine';
import { defaultSkeleton as skeleton } from '../../lib/kinematics/skeleton';
import { writeBvh } from '../export/bvh';
import { parseRecording } from '../recording/recording';
import { XrSource } from '../sources/XrSource';
import type { EmulatedHeadset } from '../xr/EmulatedHeadset';
import type { XrPanel } from '../xr/XrPanel';
import type { BodyDisplay } from './BodyDisplay';
import type { FrameClock } from './FrameClock';
import type { PageState } from './PageState';
import type { Settings, SourceName } from './settings';
import type { SpreadView } from './SpreadView';
import type { Stage } from './Stage';

export interface TestedParts {
  page: PageState;
  engine: Engine;
  stage: Stage;
  display: BodyDisplay;
  xrPanel: XrPanel;
  clock: FrameClock;
  emulator: EmulatedHeadset | null;
  spread: SpreadView;
}

export function installTestApi({ page, engine, stage, display, xrPanel, clock, emulator, spread }: TestedParts): void {
  const { settings: state, playback, recorder } = page;
  const errors: string[] = [];
  window.addEventListener('error', (e) => errors.push(String(e.message)));
  const offlinePoses = () => playback.poses('offline');
  // The lowest ankle and toe the mannequin is drawn with, over the display frames since `watch` (the foot stage's tests).
  const drawn = { watching: false, frames: 0, minAnkle: Infinity, minToe: Infinity };
  const watchFeet = () => {
    if (!drawn.watching) return;
    if (display.mannequin.visible) {
      const p = display.mannequin.jointPositions();
      drawn.frames++;
      drawn.minAnkle = Math.min(drawn.minAnkle, p[7][1], p[8][1]);
      drawn.minToe = Math.min(drawn.minToe, p[10][1], p[11][1]);
    }
    requestAnimationFrame(watchFeet);
  };
  Object.assign(window, {
    __bodiffusion: {
      state,
      ready: () => page.modelReady && (state.mode === 'streaming' || offlinePoses() !== null),
      backend: () => page.backendLabel,
      timing: () => playback.timing,
      recordingFrames: () => playback.recording?.frames ?? 0,
      frameAt: () => playback.frameAt(),
      offlinePoses: () => offlinePoses()?.map((p) => ({ localRot: p.localRot.map((m) => Array.from(m)), rootPos: p.rootPos })),
      avatarJoints: () => display.mannequin.jointPositions(),
      glbJoints: () => display.avatar?.jointPositions() ?? null,
      status: () => page.status.text,
      loadRecordingText: (text: string, name: string) => page.loadRecordingText(text, text.length, name),
      loadAvatarBytes: async (bytes: ArrayBuffer, name: string) => page.loadAvatar(new File([bytes], name)),
      bvh: () => {
        const poses = offlinePoses();
        return poses && playback.recording ? writeBvh(skeleton, poses, playback.recording.fps) : null;
      },
      live: () => {
        const session = page.live?.body.session;
        return session ? { state: [...session.resampler.state], pose: session.latestPose(), tracking: session.latestTracking } : null;
      },
      dropJoint: (k: number, lost: boolean) => { if (lost) page.droppedJoints.add(k); else page.droppedJoints.delete(k); },
      setSource: (source: SourceName) => { state.source = source; page.applySource(); },
      setMode: (mode: Settings['mode']) => { state.mode = mode; return page.recompute(); },
      /** As the panel's "feet on the floor" switch. */
      setFeet: (on: boolean) => { state.feet = on; page.feetChanged(); },
      drawnFeet: {
        watch: () => {
          const start = !drawn.watching;
          Object.assign(drawn, { watching: true, frames: 0, minAnkle: Infinity, minToe: Infinity });
          if (start) requestAnimationFrame(watchFeet);
        },
        read: () => ({ frames: drawn.frames, minAnkle: drawn.minAnkle, minToe: drawn.minToe }),
        stop: () => { drawn.watching = false; },
      },
      /** Which feet the live body holds planted (null while playback is shown). */
      plantedFeet: () => page.live?.body.feet ?? null,
      xr: () => ({ active: page.xr.active, scale: page.live?.body.scale ?? 1, view: state.view, source: state.source,
        passthrough: !stage.room.visible && !stage.scene.background, panel: xrPanel.visible ? xrPanel.lines : null }),
      platformBody: () => {
        const p = page.live instanceof XrSource ? page.live.platform : null;
        return p && { offered: p.offered, distanceCm: p.distanceCm, theirs: p.theirs, ours: p.ours,
          ghost: display.platformGhost.visible ? display.platformGhost.jointPositions() : null };
      },
      latency: () => {
        const s = page.live?.body.session;
        return s ? { median: s.latency.percentile(50), p95: s.latency.percentile(95), count: s.latency.count,
          readyMedian: s.readyLatency.percentile(50), readyP95: s.readyLatency.percentile(95),
          handOffsetCmMedian: s.handOffsetCm.percentile(50), handOffsetCmP95: s.handOffsetCm.percentile(95) } : null;
      },
      renderFps: () => 1000 / clock.intervals.percentile(50),
      crashWorker: () => engine.crashWorker(),
      drawnPoses: () => ({ finite: page.guard.passed, held: page.guard.held }),
      resetStats: () => {
        const s = page.live?.body.session;
        clock.intervals.clear();
        s?.latency.clear();
        s?.readyLatency.clear();
        s?.handOffsetCm.clear();
      },
      emulator: () => emulator,
      followRecording: () => { if (playback.recording) emulator?.follow(playback.recording); },
      holdRecording: (seconds: number) => { if (playback.recording) emulator?.holdAt(playback.recording, seconds); },
      /** The emulated person plays (`hold` null) or stands at `hold` seconds into a recording of their own, not the page's. */
      emulate: (text: string, hold: number | null) => {
        const rec = parseRecording(text);
        if (hold === null) emulator?.follow(rec);
        else emulator?.holdAt(rec, hold);
      },
      /** The live body calibrated as an app calls it (the trigger's flow is XrSource's). */
      calibrate: (options?: { height?: number; pose?: 'T' }) => page.live?.body.calibrate(options),
      calibration: () => page.live?.body.calibration ?? null,
      recorder: { start: () => recorder.start(), stop: () => { recorder.stop(); return recorder.toJson('test session'); },
        frames: () => recorder.frames, recording: () => recorder.recording },
      spread: () => spread.state(),
      errors,
    },
  });
}
