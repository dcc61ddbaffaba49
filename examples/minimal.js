// A bare three.js WebXR scene whose avatar is driven by bodiffusion-web: the headset and the two
// controllers in, a whole body out, legs included. Look down in VR: the body is yours.
import * as THREE from 'three';
import { VRButton } from 'three/examples/jsm/webxr/VRButton.js';
import { FullBody, Mannequin } from 'bodiffusion-web';

const status = document.querySelector('#status');
const renderer = new THREE.WebGLRenderer({ antialias: true });
renderer.setSize(innerWidth, innerHeight);
renderer.xr.enabled = true;
renderer.xr.setReferenceSpaceType('local-floor');  // the floor at y = 0, where the model puts it
document.body.append(renderer.domElement);

const scene = new THREE.Scene();
scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 3));
const floor = new THREE.Mesh(new THREE.PlaneGeometry(10, 10), new THREE.MeshStandardMaterial({ color: 0x3a4050 }));
floor.rotation.x = -Math.PI / 2;
scene.add(floor);
const camera = new THREE.PerspectiveCamera(50, innerWidth / innerHeight, 0.05, 50);
camera.position.set(0, 1.4, 3);

const body = await FullBody.create({ model: '/models/bodiffusion.onnx' });
body.onError = (error) => { status.textContent = error.message; };
const avatar = new Mannequin();
avatar.setHeadVisible(false);  // first person: its head would fill the view
scene.add(body.root);
body.root.add(avatar);

document.body.append(VRButton.createButton(renderer));
status.textContent = 'Enter VR, stand straight and pull a trigger: the body takes your height.';
renderer.xr.addEventListener('sessionstart', () => {
  renderer.xr.getSession().addEventListener('select', () => {
    try {
      status.textContent = `Calibrated: tracking scaled by ${body.calibrate().toFixed(3)}.`;
    } catch (error) {
      status.textContent = error.message;  // not standing straight, or the headset not tracked
    }
  });
});

/** A hand's pose as WebXR gives it: its controller's grip, or its tracked hand's wrist joint; null where there is none. */
function handPose(frame, space, side) {
  const source = [...frame.session.inputSources].find((s) => s.handedness === side);
  const wrist = source?.hand?.get('wrist');
  if (wrist) {
    const pose = frame.getJointPose(wrist, space);
    return pose ? { wrist: pose.transform } : null;
  }
  const pose = source?.gripSpace && frame.getPose(source.gripSpace, space);
  return pose ? { grip: pose.transform } : null;
}

// WebXR's poses read here and pushed (body.updateFromXRFrame(frame, space) does the same in one call).
renderer.setAnimationLoop((time, frame) => {
  if (frame) {
    const space = renderer.xr.getReferenceSpace();
    body.push({ time, viewer: frame.getViewerPose(space)?.transform ?? null, left: handPose(frame, space, 'left'), right: handPose(frame, space, 'right') });
    body.update(time);
    body.applyTo(avatar);
  }
  renderer.render(scene, camera);
});

Object.assign(window, { body, avatar });  // for tests/browser/example.test.ts
