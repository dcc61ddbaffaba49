// The page on its own: the backend it picks where WebGPU would run in software, and a worker that dies.
import { describe, expect, it } from 'vitest';
import { openPage, waitFor } from './harness';
import { servedSite } from './servedSite';

declare const api: () => any;
const site = servedSite();

describe('the page on its own', () => {
  it('takes WASM by default where WebGPU runs in software (headless Chromium: SwiftShader) and says so', async () => {
    const { page, log } = await openPage(site.browser, site.url);
    await waitFor(page, () => api()?.ready(), 'the offline synthesis', 120_000);
    const backend = await page.evaluate(() => api().backend());
    expect(backend).toMatch(/^wasm — WebGPU runs in software here \(swiftshader\): using WASM/);
    expect(await page.locator('#hud pre').textContent()).toContain('WebGPU runs in software here');
    expect(log.errors).toEqual([]);
    await page.close();
  });

  it('downloads the regression baseline only when it is chosen', async () => {
    const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm`);
    const fetched: string[] = [];
    page.on('request', (r) => { if (r.url().endsWith('.onnx')) fetched.push(r.url().split('/').pop()!); });
    await waitFor(page, () => api()?.ready(), 'the offline synthesis', 120_000);
    expect(fetched).toEqual(['bodiffusion.int8.onnx', 'contact.onnx']);  // the foot stage's estimator comes with the first model
    const model = page.locator('.lil-controller', { has: page.locator('.lil-name', { hasText: /^model$/ }) }).locator('select');
    await page.evaluate(() => { (window as any).before = JSON.stringify(api().offlinePoses()); });
    await model.selectOption({ label: 'regression baseline' });
    await waitFor(page, () => api().ready() && JSON.stringify(api().offlinePoses()) !== (window as any).before, 'the regression\'s poses', 120_000);
    expect(fetched).toEqual(['bodiffusion.int8.onnx', 'contact.onnx', 'regression.onnx']);  // the contact model is shared
    expect(log.errors).toEqual([]);
    await page.close();
  });

  it('says so when the inference worker dies, starts a new one, and the live body goes on', async () => {
    const { page, log } = await openPage(site.browser, `${site.url}?backend=wasm&source=stream&recording=salsa.json`);
    await waitFor(page, () => api()?.live()?.pose, 'the first live pose', 120_000);
    await page.evaluate(() => api().crashWorker());
    const said = await waitFor(page, () => /inference worker stopped/.test(api().status()) && api().status(), 'the page to notice', 30_000);
    expect(said).toMatch(/The inference worker stopped \(it has not answered for 10 s\)/);
    await page.evaluate(() => { (window as any).before = JSON.stringify(api().live().pose); });
    await waitFor(page, () => api().ready() && /inference worker stopped .* and was started again/.test(api().status()), 'the new worker', 120_000);
    await waitFor(page, () => JSON.stringify(api().live().pose) !== (window as any).before, 'live poses again', 30_000);
    // The rejected requests were said, as the page says a failed request; nothing else went wrong.
    expect(log.errors).toEqual([]);
    await page.close();
  });
});
