// The foot-contact estimator as the worker runs it: the shipped model on the features clip's tracking,
// each frame from the causal window ending there, batched or one frame at a time; and its description checked.
import { readFileSync } from 'node:fs';
import * as ort from 'onnxruntime-web';
import { describe, expect, it } from 'vitest';
import type { TrackingFrame } from '../../web/lib/kinematics/features';
import { fromRows } from '../../web/lib/kinematics/rotations';
import { checkContactSidecar, checkSidecar, ContactModel } from '../../web/lib/model/models';
import { contactsPerFrame, latestContact } from '../../web/lib/model/synthesis';
import features from '../fixtures/features.json';

ort.env.wasm.numThreads = 1;

const tracking: TrackingFrame[] = features.track_rot.map((rot, f) => ({
  rot: rot.map((m) => fromRows(m)) as TrackingFrame['rot'],
  pos: features.track_pos[f] as TrackingFrame['pos'],
}));
const contactJson = JSON.parse(readFileSync('public/models/contact.json', 'utf8'));

describe('contact estimates', async () => {
  const session = await ort.InferenceSession.create(readFileSync('public/models/contact.onnx'), { executionProviders: ['wasm'] });
  const model = new ContactModel(session, ort.Tensor, checkContactSidecar(contactJson));

  it('gives each frame four probabilities, from the causal window ending there, batched as one at a time', async () => {
    const all = await contactsPerFrame(model, tracking);
    expect(all.length).toBe(tracking.length);
    expect(all.flat().every((p) => p >= 0 && p <= 1)).toBe(true);
    const small = await contactsPerFrame(model, tracking, { batch: 5 });
    for (const f of [0, 3, 20, 41]) {
      // The online window: the frames so far (the first repeated in front), as the live path sends them.
      const latest = await latestContact(model, tracking.slice(Math.max(0, f - model.window), f + 1));
      latest.forEach((p, i) => {
        expect(Math.abs(p - all[f][i])).toBeLessThan(1e-6);
        expect(Math.abs(small[f][i] - all[f][i])).toBeLessThan(1e-6);
      });
    }
    // A walk: each foot planted some of the time and lifted some of the time.
    for (const leg of [0, 1]) {
      const planted = all.filter((c) => Math.max(c[leg], c[leg + 2]) > 0.5).length;
      expect(planted).toBeGreaterThan(0);
      expect(planted).toBeLessThan(all.length);
    }
  });

  it('refuses a description that is not a contact model\'s, saying why', () => {
    expect(() => checkContactSidecar({ ...contactJson, kind: 'regression' })).toThrow('contact model description: kind "regression", expected "contact"');
    expect(() => checkContactSidecar({ ...contactJson, condition_dim: 36 })).toThrow(/its condition has 36 numbers a frame, expected 54/);
    expect(() => checkContactSidecar({ ...contactJson, output: { name: 'contact', joints: ['left_ankle'] } })).toThrow(/its output must be "contact" of left_ankle, right_ankle, left_foot, right_foot/);
    expect(() => checkContactSidecar({ ...contactJson, window: 0 })).toThrow(/window and fps must be positive/);
  });

  it('takes a body model\'s contact_model only as an .onnx file beside it', () => {
    const body = JSON.parse(readFileSync('public/models/regression.json', 'utf8'));
    expect(checkSidecar(body).contact_model).toBe('contact.onnx');
    const { contact_model: _, files: __, ...without } = body;  // its files list the contact model too
    expect(checkSidecar(without).contact_model).toBeUndefined();
    expect(() => checkSidecar({ ...body, contact_model: '../elsewhere/contact.onnx' })).toThrow(/contact_model must name an \.onnx file beside it, got "\.\.\/elsewhere\/contact\.onnx"/);
  });
});
