// Validate one glTF/GLB file with the Khronos glTF Validator and print its report
// as JSON (used by tests/test_files.py, which installs the npm package gltf-validator).
const validator = require("gltf-validator");
const fs = require("fs");
const path = require("path");

const file = process.argv[2];
validator
  .validateBytes(new Uint8Array(fs.readFileSync(file)), {
    uri: path.basename(file),
    externalResourceFunction: (uri) =>
      new Promise((resolve, reject) =>
        fs.readFile(path.resolve(path.dirname(file), decodeURIComponent(uri)), (err, data) =>
          err ? reject(err.toString()) : resolve(new Uint8Array(data)))),
  })
  .then((report) => console.log(JSON.stringify(report)))
  .catch((error) => {
    console.error(error);
    process.exit(1);
  });
