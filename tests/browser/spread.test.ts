// The spread view: K samples of BoDiffusion (the shown model) drawn around the shown body, their spread and cost in the HUD.
import { describe, expect, it } from 'vitest';
import { NUM_JOINTS } from '../../web/lib/kinematics/skeleton';
import { openPage, waitFor } from './harness';
import { servedSite } from './servedSite';

declare const api: () => any;
const site = servedSite();

describe('the spread view', () => {
  it('draws ?spread=4 samples around the body over a recording, with their spread and cost in the HUD', async () => {
    const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm&spread=4`);
    const fetched: string[] = [];
    page.on('request', (r) => { if (r.url().endsWith('.onnx')) fetched.push(r.url().split('/').pop()!); });
    await waitFor(page, () => api()?.ready(), 'the offline synthesis', 120_000);
    const hud = await waitFor(page, () => /spread\s+legs \d/.test(document.querySelector('#hud pre')!.textContent!)
      && document.querySelector('#hud pre')!.textContent, 'the HUD\'s spread line', 120_000);
    expect(hud).toMatch(/spread\s+legs \d+\.\d cm, upper body \d+\.\d cm/);
    expect(hud).toMatch(/\n\s+4 samples, at most every 1\.0 s, \d+ ms each \(\d+ ms \/ denoiser call\)\n/);
    expect(hud).toMatch(/BoDiffusion's own, 5 DDIM steps$/);
    expect(fetched).toEqual(['bodiffusion.int8.onnx', 'contact.onnx']);  // the shown model's own samples: no other model
    const spread = await page.evaluate(() => api().spread());
    expect(spread.drawn).toBe(4);
    expect(spread.samples).toBe(4);
    expect(spread.spreadCm).toHaveLength(NUM_JOINTS);
    for (const s of spread.spreadCm) expect(Number.isFinite(s)).toBe(true);
    expect(spread.legsCm).toBeGreaterThan(0);
    expect(spread.upperCm).toBeGreaterThan(0);
    expect(spread.ms).toBeGreaterThan(0);
    // It goes on as the recording plays (at most once a second), and turned off, it draws nothing.
    await waitFor(page, () => api().spread().updates >= 3, 'three spread updates', 30_000);
    const { updates, ms } = await page.evaluate(() => api().spread());
    console.log(`spread view: ${updates} updates, ${ms.toFixed(0)} ms the last (4 samples, WASM)`);
    await page.evaluate(() => { api().state.spread = 0; });
    await page.waitForTimeout(200);
    expect(await page.evaluate(() => api().spread().drawn)).toBe(0);
    expect(await page.locator('#hud pre').textContent()).not.toMatch(/spread/);
    expect(log.errors).toEqual([]);
    await page.close();
  });

  it('with the regression shown, draws BoDiffusion\'s samples and says they are not the shown model\'s', async () => {
    const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm&model=regression&spread=2`);
    const fetched: string[] = [];
    page.on('request', (r) => { if (r.url().endsWith('.onnx')) fetched.push(r.url().split('/').pop()!); });
    const hud = await waitFor(page, () => api()?.ready() && /spread\s+legs \d/.test(document.querySelector('#hud pre')!.textContent!)
      && document.querySelector('#hud pre')!.textContent, 'the HUD\'s spread line', 120_000);
    expect(hud).toMatch(/model\s+regression baseline/);
    expect(hud).toMatch(/BoDiffusion's own, 5 DDIM steps, not the shown regression$/);
    expect(await page.evaluate(() => api().spread().drawn)).toBe(2);
    expect(fetched).toContain('regression.onnx');
    expect(fetched).toContain('bodiffusion.int8.onnx');
    expect(log.errors).toEqual([]);
    await page.close();
  });

  it('samples the live path\'s newest window too (a recording replayed as a live stream)', async () => {
    const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm&source=stream&spread=4`);
    await waitFor(page, () => api()?.live()?.pose && api().spread().updates >= 2, 'two spread updates of the live stream', 120_000);
    const spread = await page.evaluate(() => api().spread());
    expect(spread.drawn).toBe(4);
    expect(spread.legsCm).toBeGreaterThan(0);
    expect(await page.locator('#hud pre').textContent()).toMatch(/spread\s+legs \d+\.\d cm/);
    const latency = await page.evaluate(() => api().latency());
    console.log(`live with the spread on: ${spread.ms.toFixed(0)} ms per spread update; latency median ${latency.median.toFixed(0)} ms, p95 ${latency.p95.toFixed(0)} ms`);
    expect(log.errors).toEqual([]);
    await page.close();
  });

  it('says clearly what is wrong with a bad ?spread= and stays off', async () => {
    for (const bad of ['lots', '1']) {
      const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm&spread=${bad}`);
      const fetched: string[] = [];
      page.on('request', (r) => { if (r.url().endsWith('.onnx')) fetched.push(r.url().split('/').pop()!); });
      await waitFor(page, () => api()?.ready(), 'the offline synthesis', 120_000);
      expect(await page.evaluate(() => api().status())).toContain(`Ignored spread=${bad}: it must be a whole number from 2 to 8.`);
      await page.waitForTimeout(1500);
      expect(await page.evaluate(() => api().spread().drawn)).toBe(0);
      expect(fetched).toEqual(['bodiffusion.int8.onnx', 'contact.onnx']);
      expect(log.errors).toEqual([]);
      await page.close();
    }
  });
});
