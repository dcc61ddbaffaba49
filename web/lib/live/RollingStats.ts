/** The last N measurements of one quantity (a latency, a frame interval) and their percentiles. */
export class RollingStats {
  private readonly values: number[] = [];

  constructor(private readonly capacity = 4096) {}

  add(value: number): void {
    if (!Number.isFinite(value)) return;
    this.values.push(value);
    if (this.values.length > this.capacity) this.values.shift();
  }

  get count(): number {
    return this.values.length;
  }

  /** The p-th percentile (0–100) by the nearest rank; NaN with no measurements. */
  percentile(p: number): number {
    if (!this.values.length) return NaN;
    const sorted = [...this.values].sort((a, b) => a - b);
    return sorted[Math.min(sorted.length - 1, Math.max(0, Math.ceil((p / 100) * sorted.length) - 1))];
  }

  clear(): void {
    this.values.length = 0;
  }
}
