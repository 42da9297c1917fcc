// Parses every ```mermaid block of the Markdown files given with mermaid's
// own parser (the npm package in tests/web/node_modules). Prints one line
// per failing block and exits 1 when any fails, 2 when a file has none.
import { readFileSync } from 'node:fs';
import mermaid from 'mermaid';

let failed = 0;
for (const file of process.argv.slice(2)) {
  const text = readFileSync(file, 'utf8');
  const blocks = [...text.matchAll(/```mermaid\n([\s\S]*?)```/g)].map(m => m[1]);
  if (blocks.length === 0) {
    console.log(`${file}: no mermaid block`);
    process.exit(2);
  }
  for (const [i, b] of blocks.entries()) {
    try {
      await mermaid.parse(b);
    } catch (e) {
      failed++;
      const msg = String(e.message ?? e).split('\n').slice(0, 3).join(' | ');
      console.log(`${file}: block ${i + 1}: ${msg}`);
    }
  }
  console.log(`${file}: ${blocks.length} block(s) parsed`);
}
process.exit(failed ? 1 : 0);
