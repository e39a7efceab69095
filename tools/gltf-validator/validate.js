#!/usr/bin/env node
// Validate a glTF/GLB file with the Khronos glTF validator; prints the JSON report.
// Usage: node tools/gltf-validator/validate.js FILE.glb   (exit 0 if no errors, 1 otherwise)
const fs = require("fs");
const path = require("path");
const validator = require("gltf-validator");
const file = process.argv[2];
const data = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(data, { uri: path.basename(file), maxIssues: 200 })
  .then((report) => {
    process.stdout.write(JSON.stringify(report, null, 1) + "\n");
    process.exit(report.issues.numErrors > 0 ? 1 : 0);
  })
  .catch((err) => { process.stderr.write(String(err) + "\n"); process.exit(2); });
