/**
 * The inference worker: loads each ONNX model with progress (the first at start, the others at their
 * first request), runs onnxruntime-web on WebGPU or WASM, and answers synthesis requests (one at a
 * time, in order; the spread view's samples among them), so that the render loop is never blocked by the model.
 * Beside a body model, the foot-contact estimator its description names (on the same backend; one
 * session for every model that names the same file): each pose comes with its frame's contacts.
 */
import * as ort from 'onnxruntime-web/webgpu';
import { defaultSkeleton } from '../kinematics/skeleton';
import { MirrorAveraged } from '../model/MirrorAveraged';
import { checkContactSidecar, checkSidecar, ContactModel, DiffusionModel, RegressionModel, type Sidecar, windowsPerCall } from '../model/models';
import { OneEuroPoseFilter } from '../model/oneEuroFilter';
import { wasmThreads } from '../model/pageSampling';
import { type Contact, contactsPerFrame, latestContact, type PoseFrame, sampleLatest, synthesizeLatest, synthesizeOffline,
  type MotionModel } from '../model/synthesis';
import { chooseBackend, type GpuLike } from './chooseBackend';
import { ALIVE_EVERY_MS, type Backend, type ModelFiles, type ModelName, packContacts, packPoses, type Reply, type Request, type Runtime,
  StartError, type Timing, unpackTracking } from './protocol';
import { runtimeFiles } from './runtimeFiles';

const scope = self as unknown as { postMessage(m: Reply, transfer?: Transferable[]): void; onmessage: ((e: MessageEvent<Request>) => void) | null };
const smoothers = new Map<ModelName, OneEuroPoseFilter>();  // one stream at a time per model

async function fetched(url: string): Promise<Response> {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: ${response.status} ${response.statusText || 'not found'}`);
  return response;
}

/** Bytes of one model's files loaded so far, of `total`: the sidecar's `files` (see `loadOf`). */
interface Load { loaded: number; total: number }

/** The file's bytes; its progress is counted in `load`, or alone against its own length. */
async function fetchWithProgress(url: string, load?: Load): Promise<Uint8Array> {
  const response = await fetched(url);
  const counted = load ?? { loaded: 0, total: Number(response.headers.get('content-length') ?? 0) };
  const reader = response.body!.getReader();
  const chunks: Uint8Array[] = [];
  let loaded = 0;
  for (;;) {
    const { done, value } = await reader.read();
    if (done) break;
    chunks.push(value);
    loaded += value.length;
    counted.loaded += value.length;
    scope.postMessage({ type: 'progress', file: url, loaded: counted.loaded, total: counted.total });
  }
  const out = new Uint8Array(loaded);
  let at = 0;
  for (const c of chunks) { out.set(c, at); at += c.length; }
  return out;
}

/** A count of the model's files against the sizes its sidecar lists, where it lists the graph loaded. */
function loadOf(sidecar: Sidecar, on: Backend, graph: string): Load | undefined {
  const listed = sidecar.files?.[on];
  return listed && new URL(graph).pathname.endsWith(`/${listed[0].name}`) ? { loaded: 0, total: listed.reduce((n, f) => n + f.bytes, 0) } : undefined;
}

async function createSession(bytes: Uint8Array, backend: Backend, file: string) {
  try {
    // Severity 3: errors only; onnxruntime's notes on CPU-placed shape ops are not errors.
    return await ort.InferenceSession.create(bytes, { executionProviders: [backend], graphOptimizationLevel: 'all', logSeverityLevel: 3 });
  } catch (err) {
    throw new Error(`${file} could not be loaded as an ONNX model on ${backend} (${(err as Error).message})`);
  }
}

let backend: Backend = 'wasm';
/** Every model the page offers: its files and checked sidecar, and its session once it is loaded. */
const offered = new Map<ModelName, { files: ModelFiles; sidecar: Sidecar; loading?: Promise<LoadedModel> }>();
/** `contact`: the foot-contact estimator its description names, or null where it names none. */
type LoadedModel = { model: MotionModel; sidecar: Sidecar; contact: ContactModel | null; windowsPerCall: number };
/** The contact models by backend and URL: the body models share the one they name. */
const contactModels = new Map<string, Promise<ContactModel>>();
/** The frames of tracking a request's window holds: the longest window of an offered body model or of the contact model it names (the ready reply's `window`). */
let trackingWindow = 0;

/** A description, checked by `check`; what is wrong with it names the file. Its bytes are counted in `load` where it is one of a model's files. */
async function readJson<T>(json: string, what: string, check: (value: unknown) => T, load?: Load): Promise<T> {
  const text = load ? new TextDecoder().decode(await fetchWithProgress(json, load)) : await (await fetched(json)).text();
  try {
    return check(JSON.parse(text));
  } catch (err) {
    throw new Error(`${json} is not a valid ${what}: ${(err as Error).message}`);
  }
}

async function readSidecar(json: string): Promise<Sidecar> {
  const sidecar = await readJson(json, 'model description', checkSidecar);
  if (sidecar.skeleton.fingerprint === undefined) throw new Error(`${json} does not name its skeleton`);
  return sidecar;
}

/** The file to run on `on`: on WASM the sidecar's int8 variant, unless the page asked for float32. */
function onnxFile(files: ModelFiles, sidecar: Sidecar, on: Backend): string {
  return on === 'wasm' && files.int8 !== false && sidecar.wasm_variant ? new URL(sidecar.wasm_variant, files.json).href : files.onnx;
}

async function loadSession(name: ModelName): Promise<LoadedModel> {
  const { files, sidecar } = offered.get(name)!;
  const file = onnxFile(files, sidecar, backend);
  const load = loadOf(sidecar, backend, file);
  const session = await createSession(await fetchWithProgress(file, load), backend, file);
  const model = sidecar.kind === 'diffusion' ? new DiffusionModel(session, ort.Tensor, sidecar) : new RegressionModel(session, ort.Tensor, sidecar);
  const contact = sidecar.contact_model ? await contactModel(new URL(sidecar.contact_model, files.json).href, sidecar, load) : null;
  return { model, sidecar, contact, windowsPerCall: windowsPerCall(sidecar, file) };
}

/** The contact model at `file` (its description the .json of the same name), for a body model described by `body`;
 * its bytes counted in `load` (where it is loaded for this model, not shared from another's). */
function contactModel(file: string, body: Sidecar, load?: Load): Promise<ContactModel> {
  const key = `${backend} ${file}`;
  if (!contactModels.has(key)) {
    const loading = (async () => {
      const json = file.replace(/\.onnx$/, '.json');
      const sidecar = await readJson(json, 'contact model description', checkContactSidecar, load);
      return new ContactModel(await createSession(await fetchWithProgress(file, load), backend, file), ort.Tensor, sidecar);
    })();
    contactModels.set(key, loading);
    loading.catch(() => contactModels.delete(key));  // tried again with the model's next load
  }
  return contactModels.get(key)!.then((contact) => {
    // Its windows are cut from the tracking the page sends: they must fit in it.
    if (contact.fps !== body.fps || contact.window > trackingWindow) {
      throw new Error(`${file}: its windows (${contact.window} frames at ${contact.fps} Hz) do not fit the tracking the page keeps (${trackingWindow} at ${body.fps} Hz)`);
    }
    return contact;
  });
}

/** The longest window of the offered body models and of the contact models they name (a contact model can read
 * more history than the body model: its descriptions are read here, its graph only where a body model loads it). */
async function longestWindow(): Promise<number> {
  const bodies = [...offered.values()];
  const contacts = new Set(bodies.flatMap(({ files, sidecar }) => sidecar.contact_model ? [new URL(sidecar.contact_model, files.json).href] : []));
  const contactWindows = await Promise.all([...contacts].map(async (file) =>
    (await readJson(file.replace(/\.onnx$/, '.json'), 'contact model description', checkContactSidecar)).window));
  return Math.max(...bodies.map(({ sidecar }) => sidecar.window), ...contactWindows);
}

/** The model, loaded on its first request (each is megabytes: a visitor downloads what they use). */
function loaded(name: ModelName): Promise<LoadedModel> {
  const entry = offered.get(name);
  if (!entry) return Promise.reject(new Error(`model ${name} is not offered`));
  if (!entry.loading) {
    entry.loading = loadSession(name);
    entry.loading.catch(() => { entry.loading = undefined; });  // a failed load is tried again at the next request
  }
  return entry.loading;
}

/** Each of onnxruntime's files where `runtime` says it is: a wrong folder is named as such, not taken for a bad model
 * (HEAD requests; a page in a file's place is a server's fallback for a file it does not have). */
async function checkRuntime(runtime: Runtime): Promise<void> {
  for (const url of Object.values(runtimeFiles(runtime))) {
    const response = await fetch(url, { method: 'HEAD' }).catch((err: Error) => {
      throw new StartError(`onnxruntime's runtime file ${url} could not be fetched (${err.message})`, 'runtime');
    });
    const page = response.headers.get('content-type')?.startsWith('text/html');
    if (response.status === 405 || (response.ok && !page)) continue;  // 405: a server that answers no HEAD
    const why = response.ok ? 'an HTML page is served there' : `${response.status} ${response.statusText || 'not found'}`;
    throw new StartError(`onnxruntime's runtime file is not at ${url}: ${why}`, 'runtime');
  }
}

/** Chooses the backend, reads every sidecar and loads the first model (the page's default); without `fallback`,
 * a WebGPU asked for that cannot run fails the start. */
async function init(requested: Backend | 'auto', files: Partial<Record<ModelName, ModelFiles>>, runtime: Runtime, fallback: boolean): Promise<Reply> {
  // The runtime's own files (worker/runtime.ts), not a bundled copy: its thread pool needs its own .mjs.
  ort.env.wasm.wasmPaths = runtime;
  // Under the dev server the runtime's thread workers go through vite's module pipeline and never
  // start (the session hangs), so `npm run dev` runs on one thread; built sites use up to four.
  const threaded = self.crossOriginIsolated && !import.meta.env.DEV;
  ort.env.wasm.numThreads = threaded ? wasmThreads(navigator.hardwareConcurrency) : 1;
  ort.env.logLevel = 'error';
  const chosen = await chooseBackend(requested, (navigator as Navigator & { gpu?: GpuLike }).gpu);
  if (!fallback && requested === 'webgpu' && chosen.unavailable) throw new StartError(chosen.unavailable, 'backend');
  let { note } = chosen;
  backend = chosen.backend;
  await checkRuntime(runtime);
  if (backend === 'wasm') {
    note += threaded ? ` (${ort.env.wasm.numThreads} threads)`
      : ` (one thread: ${import.meta.env.DEV ? 'dev server; `npm run build && npm run preview` for threads' : 'the page is not cross-origin isolated'})`;
  }
  offered.clear();
  smoothers.clear();
  contactModels.clear();
  for (const name of Object.keys(files) as ModelName[]) offered.set(name, { files: files[name]!, sidecar: await readSidecar(files[name]!.json) });
  trackingWindow = await longestWindow();
  const [first] = offered.keys();
  try {
    await loaded(first);
  } catch (err) {
    if (backend !== 'webgpu' || !fallback) throw err;
    backend = 'wasm';
    note = `WebGPU failed (${(err as Error).message.slice(0, 80)}): using WASM`;
    await loaded(first);
  }
  const int8 = [...offered].filter(([, { files: f, sidecar }]) => onnxFile(f, sidecar, backend) !== f.onnx).map(([name]) => `${name}: int8 weights`);
  if (int8.length) note += `; ${int8.join(', ')}`;
  const diffusion = offered.get('diffusion')?.sidecar;
  const any = offered.get(first)!.sidecar;
  return { type: 'ready', backend, note, window: trackingWindow, fps: any.fps,
    defaultSampling: { steps: diffusion?.diffusion?.default_steps ?? 5, samples: diffusion?.diffusion?.default_samples ?? 1,
      mirror: diffusion?.diffusion?.default_mirror ?? false },
    models: [...offered.keys()] };
}

/** Times the model's calls: per window (a batch counts as its windows) and per denoiser forward (`forwards` a window). */
function timed(model: MotionModel, forwards: number) {
  let ms = 0;
  let windows = 0;
  const wrapped: MotionModel = {
    window: model.window, fps: model.fps, fixedNoise: model.fixedNoise,
    async predict(cond, batch, frames) {
      const start = performance.now();
      const out = await model.predict(cond, batch, frames);
      ms += performance.now() - start;
      windows += batch;
      return out;
    },
  };
  return { wrapped, timing: () => ({ msPerWindow: ms / windows, msPerForward: ms / windows / forwards, windows }) };
}

/** The model's 1€ filter while its stream is smoothed; turned off, it is dropped, so that it restarts when turned on. */
function smoother(model: ModelName, smooth: boolean, fps: number): OneEuroPoseFilter | undefined {
  if (!smooth) {
    smoothers.delete(model);
    return undefined;
  }
  if (!smoothers.has(model)) smoothers.set(model, new OneEuroPoseFilter(fps));
  return smoothers.get(model);
}

/** The K samples' poses at the newest frame, timed as one window (one denoiser call per step, K in its batch). */
async function samples(entry: LoadedModel, req: Extract<Request, { type: 'samples' }>) {
  const { model } = entry;
  if (!(model instanceof DiffusionModel)) throw new Error(`model ${req.model} is not a diffusion model: it has no samples`);
  const start = performance.now();
  const poses = await sampleLatest(model, defaultSkeleton, unpackTracking(req.tracking, req.frames), req.newest);
  const ms = performance.now() - start;
  return { poses, timing: { msPerWindow: ms, msPerForward: ms / model.steps, windows: 1 } };
}

async function handle(req: Request): Promise<void> {
  if (req.type === 'init') {
    scope.postMessage(await init(req.backend, req.models, req.runtime, req.fallback));
    return;
  }
  const entry = await loaded(req.model);
  // Every request says its sampling: the shown pose's and the spread view's share one model.
  if (entry.model instanceof DiffusionModel) Object.assign(entry.model, req.sampling);
  let result: { poses: PoseFrame[]; contacts: Contact[] | null; timing: Timing };
  if (req.type === 'samples') result = { ...await samples(entry, req), contacts: null };
  else {
    const tracking = unpackTracking(req.tracking, req.frames);
    const { mirror, steps } = req.sampling;
    const model = mirror ? new MirrorAveraged(entry.model) : entry.model;
    const { wrapped, timing } = timed(model, (entry.model instanceof DiffusionModel ? steps : 1) * (mirror ? 2 : 1));
    // Offline the contacts always come, so that the page can turn its foot stage on without a new synthesis.
    const contact = req.type === 'offline' || req.contacts ? entry.contact : null;
    const poses = req.type === 'offline'
      ? await synthesizeOffline(wrapped, defaultSkeleton, tracking, { reach: req.reach, batch: entry.windowsPerCall })
      : [await synthesizeLatest(wrapped, defaultSkeleton, tracking, req.newest,
        { smoother: smoother(req.model, req.smooth, entry.model.fps), reach: req.reach })];
    const start = performance.now();
    const contacts = contact && (req.type === 'offline' ? await contactsPerFrame(contact, tracking) : [await latestContact(contact, tracking)]);
    result = { poses, contacts, timing: { ...timing(), ...(contacts && { msContacts: performance.now() - start }) } };
  }
  const packed = packPoses(result.poses);
  const contacts = result.contacts && packContacts(result.contacts);
  scope.postMessage({ type: 'result', id: req.id, poses: packed, frames: result.poses.length, contacts, timing: result.timing },
    [packed.buffer, ...(contacts ? [contacts.buffer] : [])]);
}

setInterval(() => scope.postMessage({ type: 'alive' }), ALIVE_EVERY_MS);

// One request at a time, in order: the spread view's requests come between the shown pose's, and
// each model's session (and each timing) must be its own while it runs.
let queue = Promise.resolve();
scope.onmessage = (event) => {
  queue = queue.then(() => handle(event.data).catch((err: Error) => {
    scope.postMessage({ type: 'error', id: 'id' in event.data ? event.data.id : undefined, message: err.message,
      ...(err instanceof StartError && { part: err.part }) });
  }));
};
