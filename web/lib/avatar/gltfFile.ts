/**
 * A user's GLB (or glTF JSON) file, checked before three.js's GLTFLoader reads it. The loader trusts
 * the file: an index out of range throws a TypeError, an accessor past its buffer a RangeError, a
 * huge count allocates gigabytes. What it would trip on is said here, in the file's own terms.
 */

/**
 * Files above this are refused before they are read. A skinned avatar for the browser (VRM, Ready
 * Player Me, Mixamo) is a few MB to a few tens of MB; the page holds the file, its geometry and its
 * decoded textures at once, on headsets too.
 */
export const MAX_AVATAR_BYTES = 64 * 2 ** 20;

const GLB_MAGIC = 0x46546c67;  // "glTF"
const JSON_CHUNK = 0x4e4f534a;
const BIN_CHUNK = 0x004e4942;
const COMPONENT_BYTES: Record<number, number> = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4 };
const TYPE_COMPONENTS: Record<string, number> = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };

/**
 * Where glTF objects refer to others by index: [collection, path in each of its objects, collection
 * referred to]. In a path '[]' is every item of a list, '{}' every value of a map, and a trailing '!'
 * makes the reference required once what holds it is there.
 */
const REFERENCES: [string, string, string][] = [
  ['scenes', 'nodes.[]', 'nodes'],
  ['nodes', 'children.[]', 'nodes'], ['nodes', 'mesh', 'meshes'], ['nodes', 'skin', 'skins'], ['nodes', 'camera', 'cameras'],
  ['skins', 'joints!.[]', 'nodes'], ['skins', 'skeleton', 'nodes'], ['skins', 'inverseBindMatrices', 'accessors'],
  ['meshes', 'primitives!.[].attributes!.{}', 'accessors'], ['meshes', 'primitives.[].attributes.POSITION!', 'accessors'],
  ['meshes', 'primitives.[].indices', 'accessors'], ['meshes', 'primitives.[].material', 'materials'],
  ['meshes', 'primitives.[].targets.[].{}', 'accessors'],
  ['accessors', 'bufferView', 'bufferViews'], ['accessors', 'sparse.indices!.bufferView!', 'bufferViews'],
  ['accessors', 'sparse.values!.bufferView!', 'bufferViews'], ['bufferViews', 'buffer!', 'buffers'],
  ['images', 'bufferView', 'bufferViews'], ['textures', 'source', 'images'], ['textures', 'sampler', 'samplers'],
  ['materials', 'pbrMetallicRoughness.baseColorTexture.index!', 'textures'],
  ['materials', 'pbrMetallicRoughness.metallicRoughnessTexture.index!', 'textures'], ['materials', 'normalTexture.index!', 'textures'],
  ['materials', 'occlusionTexture.index!', 'textures'], ['materials', 'emissiveTexture.index!', 'textures'],
  ['animations', 'channels.[].target.node', 'nodes'], ['animations', 'samplers.[].input!', 'accessors'],
  ['animations', 'samplers.[].output!', 'accessors'],
];
/** VRM's humanoid map names nodes by index too: [extension, path in it] (1.0: a map of bones; 0.x: a list). */
const VRM_REFERENCES: [string, string][] = [['VRMC_vrm', 'humanoid.humanBones.{}.node!'], ['VRM', 'humanoid.humanBones.[].node!']];
/** Node transforms and how many numbers each has. */
const TRANSFORMS: Record<string, number> = { translation: 3, rotation: 4, scale: 3, matrix: 16 };

type Json = Record<string, unknown>;

function fail(message: string): never {
  throw new Error(message);
}

const isObject = (v: unknown): v is Json => typeof v === 'object' && v !== null && !Array.isArray(v);
/** One of the file's top-level lists (once checkJson has found it one, or absent). */
const list = (json: Json, name: string) => (json[name] ?? []) as Json[];
const mib = (bytes: number) => `${(bytes / 2 ** 20).toFixed(1)} MiB`;

/** The file's bytes once its size, container and glTF JSON are sound; otherwise throws what is wrong. */
export async function readGltfFile(file: Blob): Promise<ArrayBuffer> {
  if (file.size > MAX_AVATAR_BYTES) fail(`it is ${mib(file.size)}; avatar files are limited to ${mib(MAX_AVATAR_BYTES)}`);
  const data = await file.arrayBuffer();
  const { json, binBytes } = container(data);
  checkJson(json, binBytes);
  return data;
}

function parseJson(text: string): unknown {
  try {
    return JSON.parse(text);
  } catch (err) {
    return fail(`its glTF JSON does not parse (${(err as Error).message})`);
  }
}

/** The glTF JSON and the size of the GLB's binary chunk (0: none), from a GLB or a glTF JSON file. */
function container(data: ArrayBuffer): { json: unknown; binBytes: number } {
  const view = new DataView(data);
  const u32 = (at: number) => view.getUint32(at, true);
  if (data.byteLength < 4 || u32(0) !== GLB_MAGIC) {
    const text = new TextDecoder().decode(data);
    if (!/^\s*\{/.test(text)) fail('it is neither a GLB (binary glTF) nor a glTF JSON file');
    return { json: parseJson(text), binBytes: 0 };
  }
  if (data.byteLength < 12) fail(`it is truncated: ${data.byteLength} bytes, less than the 12-byte GLB header`);
  if (u32(4) !== 2) fail(`it is GLB version ${u32(4)}; only version 2 (glTF 2.0) is read`);
  const length = u32(8);
  if (length > data.byteLength) fail(`it is truncated: its header says ${length} bytes, the file has ${data.byteLength}`);
  const chunks: { type: number; start: number; bytes: number }[] = [];
  for (let at = 12; at < length; at += 8 + u32(at)) {
    if (at + 8 > length || at + 8 + u32(at) > length) fail(`it is truncated: chunk ${chunks.length} runs past the ${length} bytes its header says`);
    chunks.push({ bytes: u32(at), type: u32(at + 4), start: at + 8 });
  }
  if (chunks[0]?.type !== JSON_CHUNK || chunks.some((c, i) => (c.type === JSON_CHUNK && i > 0) || (c.type === BIN_CHUNK && i !== 1))) {
    fail('its chunks are not those of a GLB (the JSON first, then at most one binary chunk)');
  }
  const json = parseJson(new TextDecoder().decode(new Uint8Array(data, chunks[0].start, chunks[0].bytes)));
  return { json, binBytes: chunks[1]?.type === BIN_CHUNK ? chunks[1].bytes : 0 };
}

function checkJson(json: unknown, binBytes: number): void {
  if (!isObject(json) || !isObject(json.asset) || !/^2\./.test(String(json.asset.version))) fail('it is not glTF 2.0 (its asset.version is not 2.x)');
  for (const name of ['scenes', 'nodes', 'meshes', 'skins', 'accessors', 'bufferViews', 'buffers', 'images', 'textures', 'samplers', 'materials', 'animations', 'cameras']) {
    const items = json[name] === undefined ? [] : json[name];
    if (!Array.isArray(items) || !items.every(isObject)) fail(`its ${name} are not a list of objects`);
    items.forEach((item: Json, i) => { if (item.name !== undefined && typeof item.name !== 'string') fail(`${name}[${i}].name is not text`); });
  }
  if (!list(json, 'scenes').length) fail('it has no scene');
  const ref = (value: unknown, collection: string, where: string, items: unknown[] = list(json, collection), owner = 'the file') => {
    if (value === undefined) fail(`${where} is missing`);
    if (!(Number.isInteger(value) && (value as number) >= 0 && (value as number) < items.length)) {
      fail(`${where} refers to ${collection}[${JSON.stringify(value)}], which ${owner} does not have`);
    }
  };
  if (json.scene !== undefined) ref(json.scene, 'scenes', 'its scene');
  for (const [collection, path, target] of REFERENCES) {
    list(json, collection).forEach((item, i) => visit(item, path.split('.'), `${collection}[${i}]`, (v, where) => ref(v, target, where)));
  }
  const extensions = isObject(json.extensions) ? json.extensions : {};
  for (const [name, path] of VRM_REFERENCES) {
    if (extensions[name] !== undefined) visit(extensions[name], path.split('.'), `extensions.${name}`, (v, where) => ref(v, 'nodes', where));
  }
  // The loader reads a texture's image from `source` unless an extension gives another.
  list(json, 'textures').forEach((t, i) => { if (t.source === undefined && t.extensions === undefined) fail(`textures[${i}] has no source`); });
  // An animation's channels refer to its own samplers.
  list(json, 'animations').forEach((a, i) => visit(a, ['channels', '[]', 'sampler!'], `animations[${i}]`, (v, where) => ref(v, 'samplers', where, list(a, 'samplers'), 'the animation')));
  list(json, 'nodes').forEach((n, i) => Object.entries(TRANSFORMS).forEach(([key, length]) => {
    const t = n[key];
    if (t !== undefined && !(Array.isArray(t) && t.length === length && t.every(Number.isFinite))) fail(`nodes[${i}].${key} is not ${length} numbers`);
  }));
  checkHierarchy(list(json, 'nodes'));
  checkData(json, binBytes);
}

/** Calls `fn` on what `path` (see REFERENCES) reaches in `value`; what is absent is optional unless marked '!'. */
function visit(value: unknown, path: string[], where: string, fn: (v: unknown, where: string) => void): void {
  if (!path.length) return fn(value, where);
  const [step, ...rest] = path;
  if (step === '[]' || step === '{}') {
    if (step === '[]' ? !Array.isArray(value) : !isObject(value)) fail(`${where} is not ${step === '[]' ? 'a list' : 'an object'}`);
    return Object.entries(value as Json).forEach(([k, v]) => visit(v, rest, step === '[]' ? `${where}[${k}]` : `${where}.${k}`, fn));
  }
  if (!isObject(value)) fail(`${where} is not an object`);
  const key = step.replace(/!$/, '');
  if (value[key] !== undefined || step.endsWith('!')) visit(value[key], rest, `${where}.${key}`, fn);
}

/** Nodes form trees: each the child of at most one node, none its own ancestor (the loader would recurse forever). */
function checkHierarchy(nodes: Json[]): void {
  const parent = nodes.map(() => -1);
  nodes.forEach((n, i) => ((n.children ?? []) as number[]).forEach((c) => {
    if (parent[c] >= 0) fail(`nodes[${c}] is the child of both nodes[${parent[c]}] and nodes[${i}]`);
    parent[c] = i;
  }));
  parent.forEach((_, i) => {
    for (let j = parent[i], steps = 0; j >= 0; j = parent[j]) if (++steps > nodes.length) fail(`nodes[${i}] is in a cycle of nodes`);
  });
}

/** Every byte an accessor reads lies in its buffer view, every view in its buffer, every buffer in the file. */
function checkData(json: Json, binBytes: number): void {
  const count = (v: unknown, where: string, min = 0) => {
    if (!(Number.isInteger(v) && (v as number) >= min)) fail(`${where} is not a whole number${min ? ` of at least ${min}` : ''}`);
    return v as number;
  };
  const offset = (v: unknown, where: string) => count(v === undefined ? 0 : v, where);
  const buffers = list(json, 'buffers').map((b, i) => {
    const bytes = count(b.byteLength, `buffers[${i}].byteLength`, 1);
    const has = b.uri === undefined ? (i === 0 ? binBytes : 0) : dataUriBytes(b.uri, `buffers[${i}]`);
    if (has < bytes) fail(`buffers[${i}] is ${bytes} bytes, the file holds ${has} of them`);
    return bytes;
  });
  const views = list(json, 'bufferViews').map((v, i) => {
    const where = `bufferViews[${i}]`;
    const end = offset(v.byteOffset, `${where}.byteOffset`) + count(v.byteLength, `${where}.byteLength`, 1);
    if (end > buffers[v.buffer as number]) fail(`${where} ends at byte ${end} of buffers[${v.buffer}], which has ${buffers[v.buffer as number]}`);
    if (v.byteStride !== undefined && (count(v.byteStride, `${where}.byteStride`, 4) % 4 || (v.byteStride as number) > 252)) fail(`${where}.byteStride is not a multiple of 4 from 4 to 252`);
    return { bytes: v.byteLength as number, stride: v.byteStride as number | undefined };
  });
  const within = (view: unknown, from: number, bytes: number, where: string) => {
    if (view !== undefined && from + bytes > views[view as number].bytes) fail(`${where} reads ${from + bytes} bytes of bufferViews[${view}], which has ${views[view as number].bytes}`);
  };
  list(json, 'accessors').forEach((a, i) => {
    const where = `accessors[${i}]`;
    const component = COMPONENT_BYTES[a.componentType as number];
    const components = TYPE_COMPONENTS[a.type as string];
    if (!component || !components) fail(`${where} has an unknown componentType or type`);
    const n = count(a.count, `${where}.count`, 1);
    const start = offset(a.byteOffset, `${where}.byteOffset`);
    if (start % component) fail(`${where}.byteOffset is not a multiple of its component size`);
    const element = component * components;
    // Without a view the loader allocates the accessor (zeros, or sparse values over them).
    if (n * element > MAX_AVATAR_BYTES) fail(`${where} holds ${n} elements (${mib(n * element)}), more than an avatar file may`);
    const stride = a.bufferView !== undefined ? views[a.bufferView as number].stride : undefined;
    // Interleaved, the loader reads whole strides from the one holding the first element.
    if (stride && stride !== element) within(a.bufferView, Math.floor(start / stride) * stride, n * stride, where);
    else within(a.bufferView, start, n * element, where);
    if (a.sparse !== undefined) {
      const { count: k, indices, values } = a.sparse as { count: unknown; indices: Json; values: Json };
      const indexBytes = COMPONENT_BYTES[indices.componentType as number];
      if (count(k, `${where}.sparse.count`, 1) > n || !indexBytes) fail(`${where}.sparse has more elements than the accessor, or indices of an unknown type`);
      within(indices.bufferView, offset(indices.byteOffset, `${where}.sparse.indices.byteOffset`), (k as number) * indexBytes, `${where}.sparse.indices`);
      within(values.bufferView, offset(values.byteOffset, `${where}.sparse.values.byteOffset`), (k as number) * element, `${where}.sparse.values`);
    }
  });
  list(json, 'images').forEach((im, i) => { if (im.bufferView === undefined) dataUriBytes(im.uri, `images[${i}]`); });
}

/** The bytes a data: URI carries; any other URI is another file, which a dropped file cannot bring. */
function dataUriBytes(uri: unknown, where: string): number {
  if (typeof uri !== 'string') fail(`${where} has neither a bufferView nor a uri`);
  if (!uri.startsWith('data:')) fail(`${where} is in another file (${uri.slice(0, 60)}); load a .glb, which carries everything in one file`);
  const base64 = /^data:[^,]*;base64,([A-Za-z0-9+/]*)=*$/.exec(uri);
  if (!base64) fail(`${where} is a data: URI that is not base64`);
  return Math.floor((base64[1].length * 3) / 4);
}
