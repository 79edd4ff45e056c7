// Runs the Khronos glTF validator on the glTF files tests/gltf.rs writes.
//
// The validator is an npm package; install it outside the repository and
// run this script from that folder, so that `gltf-validator` resolves there:
//
//   mkdir -p /tmp/gv && cd /tmp/gv && npm init -y && npm install gltf-validator
//   VITRUM_GLTF_KEEP=/tmp/gltf-files cargo test --release --test gltf
//   node /path/to/vitrum/tests/gltf/validate.mjs /tmp/gltf-files
//
// Prints each file's counts of errors, warnings, infos and hints and the
// messages of every error and warning; exits 1 if any file has an error.

import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";

const require = createRequire(path.join(process.cwd(), "noop.js"));
const validator = require("gltf-validator");

const dir = process.argv[2];
if (!dir) {
  console.error("usage: node validate.mjs FOLDER (of .gltf and .glb files)");
  process.exit(2);
}
const files = fs
  .readdirSync(dir)
  .filter((f) => /\.(gltf|glb)$/i.test(f))
  .sort();
let failed = 0;
for (const f of files) {
  const full = path.join(dir, f);
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(full)), {
    uri: f,
    externalResourceFunction: (uri) =>
      fs.promises.readFile(path.resolve(dir, decodeURIComponent(uri))),
  });
  const i = report.issues;
  console.log(
    `${f}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`,
  );
  for (const m of i.messages.filter((m) => m.severity <= 1)) {
    const kind = m.severity === 0 ? "error" : "warning";
    console.log(`  ${kind} ${m.code} at ${m.pointer ?? "-"}: ${m.message}`);
  }
  if (i.numErrors > 0) failed += 1;
}
console.log(`${files.length} files, ${failed} with errors`);
process.exit(failed > 0 ? 1 : 0);
