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

export async function startPreview(): Promise<{ url: string; stop: () => void }> {
  if (!existsSync('dist/index.html')) throw new Error('dist/ is missing: run `npm run build` first');
  const port = await freePort();
  // --bypass-lock: a preview the user (or a crashed run) left open must not stop the tests.
  // The README's demo command (`npm start`: scripts/start.mjs), on the site `npm test` has built.
  const proc: ChildProcess = spawn('node', ['scripts/start.mjs', '--no-build', '--host', '127.0.0.1', '--port', String(port), '--strictPort', '--bypass-lock'],
    { stdio: 'ignore', detached: true });
  const stop = () => { try { process.kill(-proc.pid!); } catch { /* already gone */ } };
  const url = `http://127.0.0.1:${port}/`;
  for (let i = 0; i < 100; i++) {
    try {
      if ((await fetch(url)).ok) return { url, stop };
    } catch { /* not up yet */ }
    await new Promise((r) => setTimeout(r, 200));
  }
  stop();
  throw new Error('vite preview did not start');
}

export async function launch(): Promise<Browser> {
  if (!CHROMIUM) throw new Error('Chromium not found (apt-get install chromium, or set CHROMIUM)');
  return chromium.launch({
    executablePath: CHROMIUM,
    args: ['--headless=new', '--no-sandbox', '--enable-unsafe-webgpu', '--disable-background-networking',
      '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
  });
}

export interface Logged { errors: string[] }

export async function openPage(browser: Browser, url: string): Promise<{ page: Page; log: Logged }> {
  const page = await browser.newPage({ viewport: { width: 1000, height: 640 } });
  const log: Logged = { errors: [] };
  page.on('console', (m) => { if (m.type() === 'error') log.errors.push(m.text()); });
  page.on('pageerror', (e) => log.errors.push(e.message));
  await page.addInitScript(() => { (window as any).api = () => (window as any).__bodiffusion; });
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
