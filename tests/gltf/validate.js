// Validates a .glb with the Khronos glTF validator (npm gltf-validator); prints the report's
// issue counts and messages as JSON. For g1cc's tests only.
const fs = require("fs");
const validator = require("gltf-validator");
const path = process.argv[2];
validator
  .validateBytes(new Uint8Array(fs.readFileSync(path)), { maxIssues: 50 })
  .then((report) => {
    console.log(JSON.stringify({ issues: report.issues, info: report.info }));
  })
  .catch((error) => {
    console.error(String(error));
    process.exit(1);
  });
