// Validates glTF 2.0 files with the Khronos glTF validator (the pinned `gltf-validator` package)
// and prints one JSON array on standard output: per file {path, numErrors, numWarnings, numInfos,
// numHints, messages: [{code, severity, pointer, message}], fatal?}. Severity: 0 error, 1 warning,
// 2 info, 3 hint (the validator's numbering).
//
//   node web/validate.mjs FILE.gltf FILE.glb ...
//
// Several files in one process (the validator takes ~0.3 s to load). External resources (buffers,
// images by URI) are read only from inside the file's own folder: no absolute paths, no `..`, no
// scheme, no symbolic link leading out; anything else is refused and shows up as the validator's own loading error. A file that
// cannot be read or parsed at all is reported with `fatal` set and counts as one error.
// Exit status 0 when the reports were printed (whatever they say), 2 on bad usage.
import { readFile, realpath } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

function confinedLoader(file) {
  const folder = path.dirname(path.resolve(file));
  const inside = (dir, p) => !path.relative(dir, p).split(path.sep).includes("..");
  return async (uri) => {
    const rel = decodeURIComponent(uri);
    const target = path.resolve(folder, rel);
    const refuse = () => { throw new Error(`refused external resource ${JSON.stringify(uri)}: outside ${folder}`); };
    if (/^[a-z][a-z0-9+.-]*:/i.test(uri) || path.isAbsolute(rel) || !inside(folder, target)) refuse();
    const real = await realpath(target);  // a symbolic link must not lead out either
    if (!inside(await realpath(folder), real)) refuse();
    return new Uint8Array(await readFile(real));
  };
}

async function validateOne(file) {
  try {
    const bytes = new Uint8Array(await readFile(file));
    const report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      maxIssues: 0,
      writeTimestamp: false,
      externalResourceFunction: confinedLoader(file),
    });
    const { numErrors, numWarnings, numInfos, numHints, messages } = report.issues;
    return { path: file, numErrors, numWarnings, numInfos, numHints, messages };
  } catch (err) {
    const message = String(err && err.message ? err.message : err);
    return { path: file, fatal: message, numErrors: 1, numWarnings: 0, numInfos: 0, numHints: 0,
             messages: [{ code: "FATAL", severity: 0, pointer: "", message }] };
  }
}

const files = process.argv.slice(2);
if (files.length === 0) {
  process.stderr.write("usage: node validate.mjs FILE.gltf|FILE.glb ...\n");
  process.exit(2);
}
const results = [];
for (const f of files) results.push(await validateOne(f));
process.stdout.write(JSON.stringify({ validator: validator.version(), results }) + "\n");
