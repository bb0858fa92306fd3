#!/usr/bin/env node
// Runs the Khronos glTF-Validator (npm gltf-validator, installed by scripts/setup) on one .glb or
// .gltf file and prints one JSON line: {"errors":N,"warnings":N,"infos":N,"hints":N,"messages":[...]}.
// Exit 0 when the file has no errors and no warnings, 1 otherwise, 2 when it cannot run.
const fs = require('fs');
const path = require('path');
const validator = require(path.join(__dirname, 'node', 'node_modules', 'gltf-validator'));

const file = process.argv[2];
if (!file) {
  console.error('usage: validate-gltf.js FILE.glb|FILE.gltf');
  process.exit(2);
}
const full = path.resolve(file);
validator.validateBytes(new Uint8Array(fs.readFileSync(full)), {
  uri: path.basename(full),
  externalResourceFunction: (uri) => new Promise((resolve, reject) => {
    fs.readFile(path.resolve(path.dirname(full), decodeURIComponent(uri)), (err, data) => (err ? reject(err.toString()) : resolve(data)));
  }),
}).then((report) => {
  const i = report.issues;
  const messages = i.messages.map((m) => `${m.code} ${m.pointer || ''} ${m.message}`);
  console.log(JSON.stringify({ errors: i.numErrors, warnings: i.numWarnings, infos: i.numInfos, hints: i.numHints, messages }));
  process.exit(i.numErrors === 0 && i.numWarnings === 0 ? 0 : 1);
}, (err) => {
  console.error(String(err));
  process.exit(2);
});
