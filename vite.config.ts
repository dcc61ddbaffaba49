import { readFileSync } from 'node:fs';
import basicSsl from '@vitejs/plugin-basic-ssl';
import { defaultClientConditions } from 'vite';
import { defineConfig, type Plugin } from 'vitest/config';
import { ORT_FILES } from './web/lib/worker/runtimeFiles.ts';

// onnxruntime-web's threaded runtime starts its thread pool from its own .mjs, so that file and its
// .wasm are served as they are, under /ort/ (copied into the build, mapped in the dev server).
export { ORT_FILES };
const ortDist = (f: string) => `node_modules/onnxruntime-web/dist/${f}`;
export function ortRuntime(): Plugin {
  return {
    name: 'ort-runtime',
    configureServer(server) {
      server.middlewares.use((req, res, next) => {
        const file = ORT_FILES.find((f) => req.url?.split('?')[0] === `/ort/${f}`);
        if (!file) return next();
        res.setHeader('Content-Type', file.endsWith('.wasm') ? 'application/wasm' : 'text/javascript');
        res.end(readFileSync(ortDist(file)));
      });
    },
    generateBundle() {
      for (const f of ORT_FILES) this.emitFile({ type: 'asset', fileName: `ort/${f}`, source: readFileSync(ortDist(f)) });
    },
  };
}

// onnxruntime-web's build that loads its runtime from ort.env.wasm.wasmPaths (/ort/ above)
// rather than bundling a second copy of the 28 MB .wasm.
export const ortResolve = { conditions: ['onnxruntime-web-use-extern-wasm', ...defaultClientConditions] };

// Cross-origin isolation lets onnxruntime-web use WASM threads (SharedArrayBuffer).
const isolation = {
  'Cross-Origin-Opener-Policy': 'same-origin',
  'Cross-Origin-Embedder-Policy': 'require-corp',
};

// `--host` (with no address, or a non-loopback one) serves the local network, where a headset needs
// HTTPS for WebXR: a self-signed certificate. Loopback stays HTTP (the tests, `adb reverse`).
const hostAt = process.argv.indexOf('--host');
const hostAddress = process.argv[hostAt + 1] ?? '';
const onNetwork = hostAt >= 0 && (hostAddress.startsWith('-') || !/^(127\.|localhost$)/.test(hostAddress));

export default defineConfig({
  root: 'web',
  plugins: [ortRuntime(), ...(onNetwork ? [basicSsl()] : [])],
  publicDir: '../public',
    resolve: ortResolve,
  build: { outDir: '../dist', emptyOutDir: true, target: 'es2022' },
  worker: { format: 'es' },
  // onnxruntime-web finds its .wasm next to its own module; pre-bundling would move it.
  optimizeDeps: { exclude: ['onnxruntime-web'] },
  server: { headers: isolation, fs: { allow: ['..'] } },
  preview: { headers: isolation },
  test: {
    root: '.',
    include: ['tests/web/**/*.test.ts'],
    // The avatar and fuzz suites take seconds on a quiet 2-core machine; on a busy one 5 s is not enough.
    testTimeout: 30_000,
  },
});
