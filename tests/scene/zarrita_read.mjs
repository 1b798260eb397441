// Reads arrays of a Zarr v3 store with zarrita (the JavaScript reader used by
// web viewers): writes each array's voxels, C order, as stored (little
// endian), to its OUT file and prints one JSON line
// {arrays: [{shape, dtype}...], attributes: <the group's attributes>}.
// Usage: node zarrita_read.mjs STORE ARRAY OUT [ARRAY OUT ...]
// zarrita 0.7.7 and @zarrita/storage 0.2.1 are found in $THINVOL_NODE_MODULES
// or else in this repository's .deps/npm/node_modules (scripts/setup.sh).
import { writeFileSync } from "node:fs";
import * as path from "node:path";
import { fileURLToPath, pathToFileURL } from "node:url";

const [storePath, ...pairs] = process.argv.slice(2);
const here = path.dirname(fileURLToPath(import.meta.url));
const modules =
  process.env.THINVOL_NODE_MODULES ?? path.join(here, "..", "..", ".deps", "npm", "node_modules");
const zarr = await import(pathToFileURL(path.join(modules, "zarrita", "dist", "src", "index.js")));
const { default: FileSystemStore } = await import(
  pathToFileURL(path.join(modules, "@zarrita", "storage", "dist", "src", "fs.js")));

const root = zarr.root(new FileSystemStore(storePath));
const arrays = [];
for (let i = 0; i + 1 < pairs.length; i += 2) {
  const arr = await zarr.open.v3(root.resolve(pairs[i]), { kind: "array" });
  const chunk = await zarr.get(arr);
  const d = chunk.data;
  writeFileSync(pairs[i + 1], Buffer.from(d.buffer, d.byteOffset, d.byteLength));
  arrays.push({ shape: arr.shape, dtype: arr.dtype });
}
const group = await zarr.open.v3(root, { kind: "group" });
console.log(JSON.stringify({ arrays, attributes: group.attrs }));
