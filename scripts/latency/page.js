// The page of `npm run bench:latency` (scripts/bench-latency.ts drives it): the library as an app
// uses it, without a renderer, so that nothing but the live path runs on the main thread. A timer
// pushes the scripted readings at the reading rate and calls update() right after each, as an XR
// frame would; every drawn pose, 30 Hz frame and pose timing is recorded for the driver to read.
import { FullBody } from 'bodiffusion-web';

/** The scripted joint k (0 head, 1 left wrist, 2 right wrist) at `t` seconds into the script. */
function jointAt(script, k, t) {
  const position = [...script.base[k].position];
  let rotation = script.base[k].rotation;
  for (const move of script.moves) {
    if (t < move.at) continue;
    // A step holds its offset from its start; a hop rises and falls back as a thrown body does.
    const u = Math.min(1, (t - move.at) / move.seconds);
    const amount = move.shape === 'step' ? 1 : 4 * u * (1 - u);
    move.delta[k].forEach((d, c) => { position[c] += amount * d; });
    if (move.shape === 'step' && move.rotation?.[k]) rotation = move.rotation[k];
  }
  return { position, rotation };
}

async function run(script) {
  const body = await FullBody.create({ model: '/models/bodiffusion.onnx', backend: script.backend });
  const errors = [];
  body.onError = (error) => errors.push(error.message);
  const frames = [];  // when each 30 Hz tracking frame was made (during a push: at its reading's time)
  const poses = [];   // each pose's PoseTiming and the model's pelvis
  const ticks = [];   // each reading and the pose update() drew right after it
  let pushing = 0;
  body.onTrackingFrame = () => frames.push(pushing);
  body.session.onPoseTiming = (timing) => poses.push({ ...timing, pelvis: body.session.latestPose().rootPos });
  const start = performance.now();
  const interval = 1000 / script.hz;
  await new Promise((resolve) => {
    const tick = () => {
      const now = performance.now();
      const t = (now - start) / 1000;
      if (t > script.seconds) return resolve();
      pushing = now;
      const joints = [0, 1, 2].map((j) => jointAt(script, j, t));
      body.pushJoints({ time: now, head: joints[0], leftWrist: joints[1], rightWrist: joints[2] });  // the model's own joints, ms
      const pose = body.update(now);
      ticks.push({ t: now, script: t, head: joints[0].position, pelvis: pose?.positions[0] ?? null, rightWrist: pose?.positions[21] ?? null });
      // At the next slot of the reading rate: a late tick skips the slots it missed, as a display
      // frame does, rather than sending a burst of readings to catch up.
      const since = performance.now() - start;
      setTimeout(tick, interval - (since % interval));
    };
    tick();
  });
  body.dispose();
  return { start, ticks, frames, poses, errors, isolated: crossOriginIsolated, cores: navigator.hardwareConcurrency };
}

window.benchLatency = run;
