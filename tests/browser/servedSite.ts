// The built site served and a browser launched around one test file's tests, closed after them.
import type { Browser } from 'playwright-core';
import { afterAll, beforeAll } from 'vitest';
import { launch, startPreview } from './harness';

export interface ServedSite { browser: Browser; url: string }

export function servedSite(): ServedSite {
  const site = {} as ServedSite;
  let stop = () => {};
  beforeAll(async () => {
    const preview = await startPreview();
    [site.url, stop] = [preview.url, preview.stop];
    site.browser = await launch();
  });
  afterAll(async () => {
    await site.browser?.close();
    stop();
  });
  return site;
}
