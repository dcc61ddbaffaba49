/**
 * Where the worker finds onnxruntime-web's runtime (its threaded .mjs and its .wasm) when the app
 * names no folder: the site's ort/, where vite.config.ts's ortRuntime serves and copies them. The
 * library's build (vite.lib.config.ts) puts another module in this one's place: it names the two
 * files beside the library with `new URL('./ort/…', import.meta.url)`, which an app's bundler
 * (vite, webpack) rewrites to wherever it copies them.
 */
import type { Runtime } from './protocol';

export function defaultRuntime(): Runtime {
  return new URL('ort/', document.baseURI).href;
}
