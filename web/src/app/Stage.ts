/** The three.js scene: renderer, orbit camera, lights with shadows, floor; calls back every frame. */
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

export class Stage {
  readonly renderer: THREE.WebGLRenderer;
  readonly scene = new THREE.Scene();
  readonly camera = new THREE.PerspectiveCamera(45, 1, 0.05, 100);
  readonly controls: OrbitControls;
  /** The floor and grid: hidden in AR, where the real room shows through. */
  readonly room = new THREE.Group();
  private readonly background = new THREE.Color(0x1b1e24);
  private readonly fog = new THREE.Fog(0x1b1e24, 8, 20);
  private onFrame: ((now: number, frame?: XRFrame) => void) | null = null;
  /** False: each frame's callback runs but nothing is rendered (the page's ?draw=off). */
  drawing = true;

  /** `antialias` is fixed for the renderer's life (a WebGL context option). */
  constructor(container: HTMLElement, { antialias = true } = {}) {
    this.renderer = new THREE.WebGLRenderer({ antialias, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.shadowMap.enabled = true;
    this.renderer.shadowMap.type = THREE.PCFShadowMap;
    container.appendChild(this.renderer.domElement);
    this.scene.background = this.background;
    this.scene.fog = this.fog;
    this.camera.position.set(1.8, 1.6, 3.6);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.target.set(0, 0.95, 0);
    this.controls.enableDamping = true;
    this.scene.add(new THREE.HemisphereLight(0xe8eefc, 0x3a3026, 1.4));
    const sun = new THREE.DirectionalLight(0xffffff, 2.2);
    sun.position.set(2.5, 5, 3);
    sun.castShadow = true;
    sun.shadow.mapSize.set(2048, 2048);
    Object.assign(sun.shadow.camera, { left: -4, right: 4, top: 4, bottom: -4, near: 0.5, far: 15 });
    this.scene.add(sun);
    const floor = new THREE.Mesh(new THREE.PlaneGeometry(40, 40), new THREE.MeshStandardMaterial({ color: 0x2a2f38, roughness: 0.95 }));
    floor.rotation.x = -Math.PI / 2;
    floor.receiveShadow = true;
    this.room.add(floor, new THREE.GridHelper(40, 40, 0x4a5262, 0x353b46));
    this.scene.add(this.room);
    new ResizeObserver(() => this.resize(container)).observe(container);
    this.resize(container);
    this.renderer.setAnimationLoop((now, frame) => {
      this.onFrame?.(now, frame);
      if (!this.renderer.xr.isPresenting) this.controls.update();
      if (this.drawing) this.renderer.render(this.scene, this.camera);
    });
  }

  /** `fn` runs before each render; in an XR session it also gets the XR frame. */
  setFrameCallback(fn: (now: number, frame?: XRFrame) => void): void {
    this.onFrame = fn;
  }

  /**
   * 'low' for weak GPUs (and software rendering): no shadows, one pixel per CSS pixel, half the XR
   * framebuffer (takes effect at the next XR session). `scale` shrinks both further (benchmarks
   * measure the pipeline with the rasteriser's cost nearly taken out).
   */
  setQuality(quality: 'high' | 'low', scale = 1): void {
    const high = quality === 'high';
    this.renderer.shadowMap.enabled = high;
    this.renderer.setPixelRatio((high ? Math.min(window.devicePixelRatio, 2) : 1) * scale);
    if (!this.renderer.xr.isPresenting) this.renderer.xr.setFramebufferScaleFactor((high ? 1 : 0.5) * scale);
    this.scene.traverse((o) => {
      const material = (o as THREE.Mesh).material as THREE.Material | undefined;
      if (material) material.needsUpdate = true;  // shaders are rebuilt with or without shadows
    });
  }

  /** Passthrough (AR): no background, floor or fog over the real room. */
  setPassthrough(on: boolean): void {
    this.scene.background = on ? null : this.background;
    this.scene.fog = on ? null : this.fog;
    this.room.visible = !on;
  }

  /** Keeps the camera's target on the body as it walks away. */
  follow(point: THREE.Vector3): void {
    const delta = new THREE.Vector3(point.x, 0.95, point.z).sub(this.controls.target);
    this.controls.target.add(delta);
    this.camera.position.add(delta);
  }

  private resize(container: HTMLElement): void {
    const w = Math.max(container.clientWidth, 1);
    const h = Math.max(container.clientHeight, 1);
    this.renderer.setSize(w, h);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }
}
