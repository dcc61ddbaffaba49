/** The status line at the foot of the page: what the page is doing, or what went wrong. */
export type StatusKind = 'info' | 'error';

export interface Notice {
  text: string;
  kind: StatusKind;
}

export class StatusLine {
  /** What the page chose or ignored as it started (or that the worker was started again): said again
   * after each offline synthesis, until the user chooses the sampling. */
  notice: Notice = { text: '', kind: 'info' };

  constructor(private readonly box: HTMLElement) {}

  get text(): string | null {
    return this.box.textContent;
  }

  say(message: string, kind: StatusKind = 'info'): void {
    this.box.textContent = message;
    this.box.className = message ? kind : '';
  }

  sayNotice(): void {
    this.say(this.notice.text, this.notice.kind);
  }
}
