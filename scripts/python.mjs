// Runs the project's Python (.venv at the root), creating the environment first if it is missing.
import { spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = join(dirname(fileURLToPath(import.meta.url)), '..');
const venvPython = join(root, '.venv', 'bin', 'python');

function run(cmd, args) {
  const r = spawnSync(cmd, args, { cwd: root, stdio: 'inherit' });
  if (r.error) throw r.error;
  return r.status ?? 1;
}

export function ensurePython() {
  if (existsSync(venvPython) && run(venvPython, ['-c', 'import bodiffusion, torch, pytest']) === 0) return venvPython;
  console.log('Setting up the Python environment in .venv (torch is large: this takes a few minutes once)…');
  const base = process.env.PYTHON ?? 'python3';
  if (!existsSync(venvPython) && run(base, ['-m', 'venv', join(root, '.venv')]) !== 0) {
    throw new Error(`could not create .venv with ${base}`);
  }
  if (run(venvPython, ['-m', 'pip', 'install', '--quiet', '--upgrade', 'pip']) !== 0 ||
      run(venvPython, ['-m', 'pip', 'install', '--quiet', '-e', '.[dev]']) !== 0) {
    throw new Error('pip install -e .[dev] failed');
  }
  return venvPython;
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  process.exit(run(ensurePython(), process.argv.slice(2)));
}
