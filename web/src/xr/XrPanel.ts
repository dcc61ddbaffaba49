/**
 * The HUD inside an XR session, where the page's HTML is not seen: its lines drawn on a canvas
 * texture, on a panel that floats beside the body, turned towards the user. Redrawn a few times
 * a second, not every frame.
 */
import * as THREE from 'three';

const REDRAW_MS = 250;

export class XrPanel extends THREE.Mesh<THREE.PlaneGeometry, THREE.MeshBasicMaterial> {
  private readonly canvas = document.createElement('canvas');
  private readonly texture: THREE.CanvasTexture;
  private drawnAt = -Infinity;
  /** The lines last given to show(). */
  lines: string[] = [];

  constructor() {
    super(new THREE.PlaneGeometry(0.9, 0.9 * (443 / 768)), new THREE.MeshBasicMaterial({ transparent: true }));
    // Fifteen lines of up to 56 characters: the live HUD (the platform body's line the longest; the feet's, a pose note, the calibration's) and the recording's.
    this.canvas.width = 768;
    this.canvas.height = 443;
    this.texture = new THREE.CanvasTexture(this.canvas);
    this.material.map = this.texture;
    this.visible = false;
  }

  /** Puts the panel `side` metres beside `at` (room metres), turned towards `towards`, on the side
   * away from the direction `awayFrom` (where a ghost stands beside the body: not behind the panel). */
  place(at: THREE.Vector3, towards: THREE.Vector3, awayFrom: THREE.Vector3, side = 0.75): void {
    const facing = new THREE.Vector3(towards.x - at.x, 0, towards.z - at.z).normalize();
    const beside = new THREE.Vector3(-facing.z, 0, facing.x);
    if (beside.dot(awayFrom) > 0) beside.negate();
    this.position.copy(at).addScaledVector(beside, side);
    this.lookAt(towards.x, this.position.y, towards.z);
  }

  hide(): void {
    this.visible = false;
  }

  show(lines: string[], now: number): void {
    this.visible = true;
    this.lines = lines;
    if (now - this.drawnAt < REDRAW_MS) return;
    this.drawnAt = now;
    const ctx = this.canvas.getContext('2d')!;
    ctx.clearRect(0, 0, this.canvas.width, this.canvas.height);
    ctx.fillStyle = 'rgba(20, 22, 28, 0.75)';
    ctx.fillRect(0, 0, this.canvas.width, this.canvas.height);
    ctx.fillStyle = '#e8eefc';
    ctx.font = '22px monospace';
    lines.forEach((line, i) => ctx.fillText(line, 14, 30 + i * 27));
    this.texture.needsUpdate = true;
  }
}
