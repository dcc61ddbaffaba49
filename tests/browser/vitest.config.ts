import { defineConfig } from 'vitest/config';

// Browser tests: the built site in headless Chromium (see tests/browser/demo.test.ts).
export default defineConfig({
  test: {
    root: '.',
    include: ['tests/browser/**/*.test.ts'],
    testTimeout: 240_000,
    hookTimeout: 240_000,
    fileParallelism: false,
  },
});
