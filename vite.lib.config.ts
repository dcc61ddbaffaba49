// `npm run build:lib` (and `npm pack`, through `prepack`): the library (web/lib/index.ts) as ES
// modules in dist-lib/: index.js, the inference worker in assets/, three's avatar loaders in a chunk
// of their own (loaded with the first avatar file), onnxruntime's runtime in ort/ and runtime.js,
// which names it; three.js stays the app's own. The declarations come from tsconfig.lib.json.
import { defineConfig, type Plugin } from 'vite';
import { ORT_FILES, ortResolve, ortRuntime } from './vite.config.ts';

const RUNTIME_MODULE = /\/worker\/runtime(\.ts)?$/;

/**
 * worker/runtime.ts's place in the library: runtime.js, left as written (not bundled, where vite
 * would inline the 28 MB .wasm), so that an app's bundler finds the two files by their
 * `new URL('./ort/…', import.meta.url)` and copies them, hashed names and all.
 */
function libraryRuntime(): Plugin {
  const url = (ext: string) => `new URL('./ort/${ORT_FILES.find((f) => f.endsWith(ext))}', import.meta.url).href`;
  return {
    name: 'library-runtime',
    enforce: 'pre',
    resolveId(source) {
      return RUNTIME_MODULE.test(source) ? { id: './runtime.js', external: true } : null;
    },
    generateBundle() {
      this.emitFile({ type: 'asset', fileName: 'runtime.js', source: `// onnxruntime-web's runtime, beside the library (web/lib/worker/runtime.ts).
export function defaultRuntime() {
  return { mjs: ${url('.mjs')}, wasm: ${url('.wasm')} };
}
` });
    },
  };
}

export default defineConfig({
  root: 'web',
  base: './',  // the worker's URL relative to the library's file, wherever it is served
  publicDir: false,
  plugins: [libraryRuntime(), ortRuntime()],
  resolve: ortResolve,
  build: {
    outDir: '../dist-lib',
    emptyOutDir: true,
    target: 'es2022',
    lib: { entry: 'lib/index.ts', formats: ['es'], fileName: 'index' },
    rollupOptions: { external: [/^three($|\/)/] },
  },
  worker: { format: 'es' },
});
