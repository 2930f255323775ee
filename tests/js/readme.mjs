// The code blocks of the README's WebAssembly section, so that the tests run exactly what the
// README shows.
import { readFileSync } from "node:fs";
import { root } from "./helpers.mjs";

/** The first ```<lang> block between `## The npm package` and the next `## ` heading. */
export function readmeExample(lang) {
  const readme = readFileSync(new URL("README.md", root), "utf8");
  const start = readme.indexOf("## The npm package");
  const end = readme.indexOf("\n## ", start + 1);
  const section = readme.slice(start, end === -1 ? undefined : end);
  const match = section.match(new RegExp("```" + lang + "\\n([\\s\\S]*?)```"));
  if (!match) throw new Error(`README: no \`\`\`${lang} block in the npm section`);
  return match[1];
}
