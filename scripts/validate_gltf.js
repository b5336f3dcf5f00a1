// Validates glTF/GLB files with the Khronos glTF validator (npm `gltf-validator`).
// Usage: node scripts/validate_gltf.js FILE... ; exits 1 if any file has an error.
// Resolves the validator from .tools/npm (installed by scripts/setup-deps.sh).
'use strict';
const fs = require('fs');
const path = require('path');
const root = path.resolve(__dirname, '..');
let validator;
try {
  validator = require(path.join(root, '.tools/npm/node_modules/gltf-validator'));
} catch (e) {
  console.error('gltf-validator is not installed: run scripts/setup-deps.sh');
  process.exit(2);
}
(async () => {
  let failed = 0;
  for (const file of process.argv.slice(2)) {
    const data = new Uint8Array(fs.readFileSync(file));
    const report = await validator.validateBytes(data, {
      uri: file,
      externalResourceFunction: (uri) => Promise.resolve(new Uint8Array(fs.readFileSync(path.join(path.dirname(file), decodeURIComponent(uri))))),
    });
    const i = report.issues;
    const line = `${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos`;
    if (i.numErrors > 0) {
      failed++;
      console.log(line);
      for (const m of i.messages.filter((m) => m.severity === 0).slice(0, 10)) console.log(`  ${m.code} ${m.pointer || ''}: ${m.message}`);
    } else {
      console.log(line);
      for (const m of i.messages.filter((m) => m.severity === 1).slice(0, 5)) console.log(`  warning ${m.code} ${m.pointer || ''}: ${m.message}`);
    }
  }
  process.exit(failed ? 1 : 0);
})();
