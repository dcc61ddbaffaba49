/** Serves dist/ as `npm start` does (`vite preview`) and drives Debian's Chromium through playwright-core. */
import { type ChildProcess, spawn } from 'node:child_process';
import { existsSync } from 'node:fs';
import { createServer } from 'node:net';
import { type Browser, chromium, type Page } from 'playwright-core';

export const CHROMIUM = process.env.CHROMIUM ?? ['/usr/bin/chromium', '/usr/lib/chromium/chromium'].find((p) => existsSync(p));

async function freePort(): Promise<number> {
  return new Promise((resolve) => {
    const srv = createServer();
    srv.listen(0, () => {
      const { port } = srv.address() as { port: number };
      srv.close(() => resolve(port));
    });
  });
}

/** Runs one of our servers (`script`, given its port) until `stop`, once it answers. */
async function serve(script: string, args: (port: number) => string[]): Promise<{ url: string; stop: () => void }> {
  const port = await freePort();
  const proc: ChildProcess = spawn('node', [script, ...args(port)], { stdio: 'ignore', detached: true });
  const stop = () => { try { process.kill(-proc.pid!); } catch { /* already gone */ } };
  const url = `http://127.0.0.1:${port}/`;
  for (let i = 0; i < 100; i++) {
    try {
      if ((await fetch(url)).ok) return { url, stop };
    } catch { /* not up yet */ }
    await new Promise((r) => setTimeout(r, 200));
  }
  stop();
  throw new Error(`${script} did not start`);
}

export async function startPreview(): Promise<{ url: string; stop: () => void }> {
  if (!existsSync('dist/index.html')) throw new Error('dist/ is missing: run `npm run build` first');
  // --bypass-lock: a preview the user (or a crashed run) left open must not stop the tests.
  // The README's demo command (`npm start`: scripts/start.mjs), on the site `npm test` has built.
  return serve('scripts/start.mjs', (port) => ['--no-build', '--host', '127.0.0.1', '--port', String(port), '--strictPort', '--bypass-lock']);
}

/** The minimal example as `npm run example` serves it, with the library `npm run build:lib` built. */
export async function startExample(): Promise<{ url: string; stop: () => void }> {
  if (!existsSync('dist-lib/index.js')) throw new Error('dist-lib/ is missing: run `npm run build:lib` first');
  return serve('scripts/example.mjs', (port) => ['--no-build', '--host', '127.0.0.1', '--port', String(port)]);
}

/** An app's built `folder` (its index.html at /) with the shipped models at /models/, as `npm run example` serves (scripts/example.mjs). */
export async function startSite(folder: string): Promise<{ url: string; stop: () => void }> {
  return serve('scripts/example.mjs', (port) => ['--site', folder, '--host', '127.0.0.1', '--port', String(port)]);
}

/** Chromium, headless; `webgpu: false`: one with no WebGPU adapter, as many browsers have none. */
export async function launch({ webgpu = true } = {}): Promise<Browser> {
  if (!CHROMIUM) throw new Error('Chromium not found (apt-get install chromium, or set CHROMIUM)');
  return chromium.launch({
    executablePath: CHROMIUM,
    args: ['--headless=new', '--no-sandbox', webgpu ? '--enable-unsafe-webgpu' : '--disable-features=WebGPU', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
  });
}

export interface Logged { errors: string[] }

/** Opens `url`, logging its errors; `setup` runs before the page's own scripts do. */
export async function openPage(browser: Browser, url: string, setup?: (page: Page) => Promise<void>): Promise<{ page: Page; log: Logged }> {
  const page = await browser.newPage({ viewport: { width: 1000, height: 640 } });
  const log: Logged = { errors: [] };
  page.on('console', (m) => { if (m.type() === 'error') log.errors.push(m.text()); });
  page.on('pageerror', (e) => log.errors.push(e.message));
  await page.addInitScript(() => { (window as any).api = () => (window as any).__bodiffusion; });
  await setup?.(page);
  await page.goto(url);
  return { page, log };
}

export async function waitFor<T>(page: Page, fn: () => T | Promise<T>, what: string, timeoutMs = 180_000): Promise<T> {
  const start = Date.now();
  for (;;) {
    const value = await page.evaluate(fn);
    if (value) return value;
    if (Date.now() - start > timeoutMs) {
      const status = await page.evaluate(() => (window as any).__bodiffusion?.status());
      throw new Error(`timed out waiting for ${what} (status: ${status})`);
    }
    await page.waitForTimeout(250);
  }
}
