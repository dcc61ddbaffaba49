// `npm run example`: builds the library (unless --no-build) and serves examples/ the way an app would
// use it, at http://localhost:5174/ (--port, --host to change): the library at /lib/ (dist-lib),
// three.js at /three/, the shipped models at /models/; cross-origin isolated, so WASM runs on
// several threads. Nothing else of the checkout is served. `--site <folder>` serves that folder
// (an app's build, with its index.html) in examples/' place (tests/browser/package.test.ts).
import { spawnSync } from 'node:child_process';
import { createReadStream, statSync } from 'node:fs';
import { createServer } from 'node:http';
import { dirname, extname, join, normalize, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const args = process.argv.slice(2);
const option = (name, fallback) => (args.includes(name) ? args[args.indexOf(name) + 1] : fallback);
if (!args.includes('--no-build') && !args.includes('--site')) {
  const built = spawnSync('npm', ['run', 'build:lib'], { cwd: root, stdio: 'inherit' });
  if (built.status !== 0) process.exit(built.status ?? 1);
}
const site = option('--site', null);
const ROUTES = site ? [['/models/', 'public/models'], ['/', site]]
  : [['/lib/', 'dist-lib'], ['/three/', 'node_modules/three'], ['/models/', 'public/models'], ['/', 'examples']];
const INDEX = site ? 'index.html' : 'minimal.html';
const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.wasm': 'application/wasm',
  '.json': 'application/json', '.onnx': 'application/octet-stream' };

/** The file a URL path names, or null outside the served folders. */
function fileFor(path) {
  const [prefix, folder] = ROUTES.find(([p]) => path.startsWith(p));
  const base = resolve(root, folder);
  const file = normalize(join(base, decodeURIComponent(path.slice(prefix.length)) || INDEX));
  return file.startsWith(base + sep) ? file : null;
}

const server = createServer((req, res) => {
  const file = fileFor(new URL(req.url, 'http://x').pathname);
  const size = file && statSync(file, { throwIfNoEntry: false })?.isFile() ? statSync(file).size : -1;
  if (size < 0) {
    res.writeHead(404, { 'Content-Type': 'text/plain' }).end('not found');
    return;
  }
  res.writeHead(200, { 'Content-Type': TYPES[extname(file)] ?? 'application/octet-stream', 'Content-Length': size,
    'Cross-Origin-Opener-Policy': 'same-origin', 'Cross-Origin-Embedder-Policy': 'require-corp' });
  createReadStream(file).pipe(res);
});
const port = Number(option('--port', 5174));
const host = option('--host', 'localhost');
server.listen(port, host, () => console.log(`the minimal example: http://${host}:${port}/`));
