// `npm start`: the demo as a newcomer should first see it — the built site, served by `vite preview`
// with the cross-origin isolation headers, so that WASM runs on several threads (the dev server
// gives onnxruntime one). Builds first unless `--no-build` (the browser tests build once, then
// serve through this same script); every other argument goes to `vite preview`.
import { spawn, spawnSync } from 'node:child_process';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const vite = join(root, 'node_modules', '.bin', 'vite');
const args = process.argv.slice(2);
if (!args.includes('--no-build')) {
  const built = spawnSync(vite, ['build', '--logLevel', 'warn'], { cwd: root, stdio: 'inherit' });
  if (built.status !== 0) process.exit(built.status ?? 1);
}
const passed = args.filter((a) => a !== '--no-build');
const port = passed.includes('--port') ? [] : ['--port', '5173'];
const server = spawn(vite, ['preview', ...port, ...passed], { cwd: root, stdio: 'inherit' });
for (const signal of ['SIGINT', 'SIGTERM']) process.on(signal, () => server.kill(signal));
server.on('exit', (code) => process.exit(code ?? 0));
