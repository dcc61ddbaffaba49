// `npm test`: every suite (typecheck, vitest, pytest, then the built site and library in headless Chromium).
import { spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { ensurePython } from './python.mjs';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
if (!existsSync(join(root, 'node_modules', '.package-lock.json'))) {
  console.error('The JavaScript dependencies are not installed: run `npm ci` first, then `npm test`.');
  process.exit(1);
}
const suites = [
  ['typecheck', 'npx', ['tsc', '--noEmit', '-p', '.']],
  ['vitest', 'npx', ['vitest', 'run']],
  ['pytest', ensurePython(), ['-m', 'pytest', '-q']],
  ['build', 'npx', ['vite', 'build', '--logLevel', 'warn']],
  ['build:lib', 'npm', ['run', 'build:lib']],
  ['browser', 'npx', ['vitest', 'run', '--config', 'tests/browser/vitest.config.ts']],
];
const failed = [];
for (const [name, cmd, args] of suites) {
  console.log(`\n=== ${name} ===`);
  const r = spawnSync(cmd, args, { cwd: root, stdio: 'inherit' });
  if (r.status !== 0) failed.push(name);
}
console.log(failed.length ? `\nFAILED: ${failed.join(', ')}` : '\nall suites passed');
process.exit(failed.length ? 1 : 0);
