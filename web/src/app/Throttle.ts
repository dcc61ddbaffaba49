/**
 * Runs a task at most once every `everyMs` (from one start to the next) and never two at once: the
 * spread view's samples cost several times the shown pose, so they come at a lower rate and one
 * request at a time, however long one takes.
 */
export class Throttle {
  private busy = false;
  private lastStart = -Infinity;

  constructor(readonly everyMs: number) {}

  /** Starts `task` at `now` (ms) when it is due and none runs; says whether it started. */
  run(now: number, task: () => Promise<unknown>): boolean {
    if (this.busy || now - this.lastStart < this.everyMs) return false;
    this.busy = true;
    this.lastStart = now;
    void task().finally(() => { this.busy = false; });
    return true;
  }
}
