/**
 * The page's address options (?recording=salsa.json&model=regression&mode=streaming&backend=wasm&spread=4&feet=free …),
 * each read as what it must be; a bad value is kept in `problems` (the status says them once the
 * model is ready), not dropped silently.
 */
export class PageQuery {
  /** What was ignored, and why, in the order the options were read. */
  readonly problems: string[] = [];
  private readonly params: URLSearchParams;

  constructor(search: string) {
    this.params = new URLSearchParams(search);
  }

  /** The option's text, or null where absent. */
  text(name: string): string | null {
    return this.params.get(name);
  }

  /** A whole number in lo … hi, or null (absent, or bad and said). */
  int(name: string, lo: number, hi: number): number | null {
    const text = this.params.get(name);
    if (text === null) return null;
    const value = Number(text);
    if (Number.isInteger(value) && value >= lo && value <= hi) return value;
    this.problems.push(`Ignored ${name}=${text}: it must be a whole number from ${lo} to ${hi}.`);
    return null;
  }

  /** One of `choices`, the first where absent (or bad and said). */
  choice<T extends string>(name: string, choices: readonly T[]): T {
    const text = this.params.get(name);
    if (text === null || (choices as readonly string[]).includes(text)) return (text ?? choices[0]) as T;
    this.problems.push(`Ignored ${name}=${text}: it must be one of ${choices.join(', ')}.`);
    return choices[0];
  }
}
