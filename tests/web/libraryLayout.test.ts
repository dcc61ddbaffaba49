// The library stands alone: web/lib/ imports nothing of the demo (web/src/), only itself and the
// skeleton it shares with Python, and holds only what the library runs (every module reached from
// its entry, index.ts, or from the worker it starts). Read from the source, nothing is imported.
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import { dirname, join, relative, resolve } from 'node:path';
import { describe, expect, it } from 'vitest';

const LIB = resolve('web/lib');
const SHARED = [resolve('export/bodiffusion/skeleton.json')];
// `from '…'`, `import '…'`, `import('…')` and `new URL('…', import.meta.url)`, relative ones.
const SPECIFIER = /(?:\bfrom|\bimport\(?|new URL\()\s*['"](\.\.?\/[^'"?]*)/g;

function modulesIn(folder: string): string[] {
  return readdirSync(folder, { withFileTypes: true, recursive: true })
    .filter((e) => e.isFile() && e.name.endsWith('.ts'))
    .map((e) => join(e.parentPath, e.name));
}

/** The files a module's relative imports name. */
function importsOf(file: string): string[] {
  return [...readFileSync(file, 'utf8').matchAll(SPECIFIER)].map(([, spec]) => {
    const path = resolve(dirname(file), spec);
    return [path, `${path}.ts`].find((p) => existsSync(p)) ?? path;
  });
}

describe('the library folder (web/lib)', () => {
  it('imports only itself and the shared skeleton', () => {
    const outside = modulesIn(LIB).flatMap((file) => importsOf(file)
      .filter((target) => !target.startsWith(LIB + '/') && !SHARED.includes(target))
      .map((target) => `${relative('.', file)} → ${relative('.', target)}`));
    expect(outside).toEqual([]);
  });

  it('holds only what its entry and its worker reach', () => {
    const reached = new Set<string>();
    const visit = (file: string) => {
      if (reached.has(file) || !file.endsWith('.ts')) return;
      reached.add(file);
      importsOf(file).forEach(visit);
    };
    visit(join(LIB, 'index.ts'));
    expect(reached.has(join(LIB, 'worker/inference.worker.ts'))).toBe(true);
    expect(modulesIn(LIB).filter((f) => !reached.has(f)).map((f) => relative('.', f))).toEqual([]);
  });
});
