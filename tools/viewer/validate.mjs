// Validates glTF binaries with the Khronos glTF validator; exits non-zero on any error.
// Usage: node validate.mjs FILE.glb...
import fs from 'node:fs';
import validator from 'gltf-validator';

let failed = false;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(file)), { maxIssues: 100 });
  const { numErrors, numWarnings, numInfos } = report.issues;
  console.log(`${file}: ${numErrors} errors, ${numWarnings} warnings, ${numInfos} infos` +
    ` (${report.info.animationCount} animations, ${report.info.drawCallCount} draw calls, ${report.info.totalVertexCount} vertices)`);
  for (const m of report.issues.messages.filter(m => m.severity === 0)) {
    console.log(`  error ${m.code} at ${m.pointer}: ${m.message}`);
  }
  if (numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
