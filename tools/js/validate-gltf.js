// Validates glTF/GLB files with the Khronos validator; prints a JSON summary per file and
// exits 1 when any file has errors. Usage: node validate-gltf.js FILE...
const validator = require('gltf-validator');
const fs = require('fs');
(async () => {
  let bad = 0;
  for (const f of process.argv.slice(2)) {
    const r = await validator.validateBytes(new Uint8Array(fs.readFileSync(f)));
    const msgs = r.issues.messages.filter((m) => m.severity <= 1).slice(0, 10)
        .map((m) => `${m.code} ${m.pointer || ''} ${m.message}`);
    console.log(JSON.stringify({file: f, errors: r.issues.numErrors, warnings: r.issues.numWarnings, messages: msgs}));
    if (r.issues.numErrors > 0) bad++;
  }
  process.exit(bad ? 1 : 0);
})();
