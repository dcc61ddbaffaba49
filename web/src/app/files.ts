/** Files in and out of the page: downloads, the file dialog, and files dropped anywhere on it. */

/** Offers `text` as a download named `name`. */
export function saveFile(text: string, name: string, type: string): void {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  a.click();
  URL.revokeObjectURL(a.href);
}

/** Asks for a file of the types in `accept`; `open` gets the one chosen. */
export function pickFile(accept: string, open: (file: File) => void): void {
  const input = document.createElement('input');
  input.type = 'file';
  input.accept = accept;
  input.onchange = () => { if (input.files?.[0]) open(input.files[0]); };
  input.click();
}

/** A file dropped anywhere on the page goes to `open`; the page is outlined while one is over it. */
export function onFileDrop(open: (file: File) => void): void {
  window.addEventListener('dragover', (e) => { e.preventDefault(); document.body.classList.add('dragging'); });
  window.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
  window.addEventListener('drop', (e) => {
    e.preventDefault();
    document.body.classList.remove('dragging');
    const file = e.dataTransfer?.files[0];
    if (file) open(file);
  });
}
