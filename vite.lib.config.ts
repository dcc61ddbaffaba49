// `npm run build:lib`: the library (web/src/index.ts) as ES modules in dist-lib/: index.js, the
// inference worker beside it in assets/, onnxruntime's runtime in ort/ (where FullBody looks for
// it); three.js stays the app's own. The declarations come from tsconfig.lib.json.
import { defineConfig } from 'vite';
import { ortResolve, ortRuntime } from './vite.config.ts';

export default defineConfig({
  root: 'web',
  base: './',  // the worker's URL relative to the library's file, wherever it is served
  publicDir: false,
  plugins: [ortRuntime()],
  resolve: ortResolve,
  build: {
    outDir: '../dist-lib',
    emptyOutDir: true,
    target: 'es2022',
    lib: { entry: 'src/index.ts', formats: ['es'], fileName: 'index' },
    rollupOptions: { external: [/^three($|\/)/] },
  },
  worker: { format: 'es' },
});
