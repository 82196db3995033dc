// Validates .glb/.gltf files with the Khronos glTF-Validator and prints one JSON line a file:
// {"file", "errors", "warnings", "infos", "hints", "messages": [first errors and warnings],
// "info_messages": [code and pointer of each info], "extensions": [used]}.
// Exits 1 when any file has an error. Used by the export tests; install with
// `npm ci --prefix tools/gltf-validator` (.ci/run does).
import { readFile } from "node:fs/promises";
import validator from "gltf-validator";

let failed = false;
for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(await readFile(file));
  const report = await validator.validateBytes(bytes, { maxIssues: 0 });
  const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
  const serious = messages.filter((m) => m.severity <= 1).slice(0, 20)
    .map((m) => `${m.code} ${m.pointer ?? ""}: ${m.message}`);
  const infos = messages.filter((m) => m.severity === 2).map((m) => `${m.code} ${m.pointer ?? ""}`);
  console.log(JSON.stringify({
    file, errors: numErrors, warnings: numWarnings, infos: numInfos, hints: numHints,
    messages: serious, info_messages: infos, extensions: report.info?.extensionsUsed ?? [],
  }));
  failed ||= numErrors > 0;
}
process.exit(failed ? 1 : 0);
