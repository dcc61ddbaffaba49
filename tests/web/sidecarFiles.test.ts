// The files a body model's description lists (export_onnx.py's write_sidecar): what the worker loads
// on each backend, with the sizes the library's progress counts against; checked against the
// description's own wasm_variant and contact_model, and against the shipped files.
import { readFileSync, statSync } from 'node:fs';
import { describe, expect, it } from 'vitest';
import { checkSidecar, filesOn, windowsPerCall } from '../../web/lib/model/models';

const read = (name: string) => JSON.parse(readFileSync(`public/models/${name}.json`, 'utf8'));

describe('the files a model description lists', () => {
  it('are the graph (on WASM the int8 variant), then the contact model\'s description and graph', () => {
    const body = checkSidecar(read('bodiffusion'));
    expect(filesOn(body, 'webgpu')).toEqual(['bodiffusion.onnx', 'contact.json', 'contact.onnx']);
    expect(filesOn(body, 'wasm')).toEqual(['bodiffusion.int8.onnx', 'contact.json', 'contact.onnx']);
    expect(filesOn(checkSidecar(read('regression')), 'wasm')).toEqual(['regression.onnx', 'contact.json', 'contact.onnx']);
  });

  it('run the int8 variant one window a call offline (its activations are scaled over the whole batch), float32 graphs 16', () => {
    const body = checkSidecar(read('bodiffusion'));
    expect(windowsPerCall(body, 'https://example.org/models/bodiffusion.int8.onnx')).toBe(1);
    expect(windowsPerCall(body, 'bodiffusion.int8.onnx')).toBe(1);
    expect(windowsPerCall(body, 'https://example.org/models/bodiffusion.onnx')).toBe(16);
    expect(windowsPerCall(checkSidecar(read('regression')), 'regression.onnx')).toBe(16);
  });

  it('give each shipped file its size', () => {
    for (const name of ['bodiffusion', 'regression']) {
      for (const listed of Object.values(checkSidecar(read(name)).files!).flat()) {
        expect(listed.bytes, listed.name).toBe(statSync(`public/models/${listed.name}`).size);
      }
    }
  });

  it('refuses a list that is not what the worker loads, or a file without its size', () => {
    const body = read('bodiffusion');
    const { wasm_variant: _, ...float32 } = body;
    expect(() => checkSidecar(float32)).toThrow(/files\.wasm must list bodiffusion\.onnx, contact\.json, contact\.onnx, got \["bodiffusion\.int8\.onnx","contact\.json","contact\.onnx"\]/);
    expect(() => checkSidecar({ ...body, files: { wasm: body.files.wasm } })).toThrow(/files\.webgpu must list bodiffusion\.onnx, contact\.json, contact\.onnx, got undefined/);
    const sizeless = { ...body, files: { ...body.files, wasm: body.files.wasm.map((f: object, i: number) => (i === 1 ? { ...f, bytes: '582' } : f)) } };
    expect(() => checkSidecar(sizeless)).toThrow(/files\.wasm: contact\.json must have its size in bytes, got "582"/);
  });
});
