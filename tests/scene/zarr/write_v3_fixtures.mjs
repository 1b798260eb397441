// Writes Zarr v3 / OME-NGFF 0.5 fixtures with zarrita (an implementation
// independent of thinvol's reader), each with its voxels as expected0.raw
// (x fastest, little endian) and a case.json that says what the reader must
// report. zarrita cannot write sharded arrays; the sharded fixture is written
// by write_sharded_fixture.py.
//
// usage: node write_v3_fixtures.mjs NPM_DIR OUTDIR
import * as fs from "node:fs";
import * as path from "node:path";

const [npmDir, out] = process.argv.slice(2);
const zarr = await import(path.join(npmDir, "node_modules/zarrita/dist/src/index.js"));
const { default: FileSystemStore } = await import(
  path.join(npmDir, "node_modules/@zarrita/storage/dist/src/fs.js"));

const shape = [11, 14, 23];  // z, y, x
const count = shape[0] * shape[1] * shape[2];

function values(kind, seed) {
  const ctor = { uint8: Uint8Array, uint16: Uint16Array, int16: Int16Array, float32: Float32Array }[kind];
  const a = new ctor(count);
  let i = 0;
  for (let z = 0; z < shape[0]; ++z)
    for (let y = 0; y < shape[1]; ++y)
      for (let x = 0; x < shape[2]; ++x, ++i) {
        const h = (x * 73856093) ^ (y * 19349663) ^ (z * 83492791) ^ seed;
        if (kind === "float32") a[i] = Math.sin(x * 0.2 + seed) * 1000 + y - z * 0.5 + (h & 7) * 0.125;
        else if (kind === "int16") a[i] = ((h >>> 0) % 60000) - 30000;
        else if (kind === "uint16") a[i] = (h >>> 0) % 65536;
        else a[i] = (h >>> 0) % 256;
      }
  return a;
}

async function writeCase(name, kind, chunkShape, codecs, opts = {}) {
  const root = path.join(out, name);
  fs.rmSync(root, { recursive: true, force: true });
  const store = new FileSystemStore(root);
  const scale0 = opts.scale ?? [1, 1, 1];
  const trans0 = opts.translation ?? [0, 0, 0];
  const attributes = {
    ome: {
      version: "0.5",
      multiscales: [{
        name,
        axes: [
          { name: "z", type: "space", unit: opts.unit ?? "millimeter" },
          { name: "y", type: "space", unit: opts.unit ?? "millimeter" },
          { name: "x", type: "space", unit: opts.unit ?? "millimeter" },
        ],
        datasets: [{ path: "0", coordinateTransformations: [
          { type: "scale", scale: scale0 }, { type: "translation", translation: trans0 }] }],
      }],
    },
  };
  const group = await zarr.create(store, { attributes });
  const arr = await zarr.create(group.resolve("0"), {
    shape, chunkShape, dtype: kind, codecs, fillValue: opts.fill ?? 0, dimensionNames: ["z", "y", "x"],
  });
  const data = values(kind, opts.seed ?? 1);
  await zarr.set(arr, null, { data, shape, stride: [shape[1] * shape[2], shape[2], 1] });
  // What zarrita reads back is the expectation (after deleting chunks).
  for (const key of opts.deleteChunks ?? []) fs.rmSync(path.join(root, "0", key));
  const back = await zarr.get(await zarr.open(group.resolve("0"), { kind: "array" }));
  fs.writeFileSync(path.join(root, "expected0.raw"), Buffer.from(back.data.buffer, back.data.byteOffset, back.data.byteLength));
  const spacing = [scale0[2], scale0[1], scale0[0]].map((s) => s * (opts.toMm ?? 1));
  const origin = [trans0[2], trans0[1], trans0[0]].map((t) => t * (opts.toMm ?? 1));
  fs.writeFileSync(path.join(root, "case.json"), JSON.stringify({
    path: root, type: kind, levels: 1, spacing, origin, fill: opts.fill ?? 0,
  }));
}

const bytesLE = { name: "bytes", configuration: { endian: "little" } };
const bytesBE = { name: "bytes", configuration: { endian: "big" } };
await writeCase("v3_u16_zstd", "uint16", [4, 5, 8], [bytesLE, { name: "zstd", configuration: { level: 3, checksum: false } }],
  { unit: "micrometer", toMm: 1e-3, scale: [7.91, 7.91, 7.91], translation: [100, 200, 300], seed: 2 });
await writeCase("v3_i16_blosc_be", "int16", [6, 6, 6],
  [bytesBE, { name: "blosc", configuration: { cname: "lz4", clevel: 5, shuffle: "shuffle", typesize: 2, blocksize: 0 } }],
  { seed: 3, fill: -5, deleteChunks: ["c/0/0/0", "c/1/1/1"] });
// (No transpose codec here: zarrita 0.7.7 writes wrong bytes for it; the
// transpose fixture comes from write_sharded_fixture.py.)
await writeCase("v3_f32_blosc_bitshuffle", "float32", [5, 7, 9],
  [bytesLE, { name: "blosc", configuration: { cname: "zstd", clevel: 3, shuffle: "bitshuffle", typesize: 4, blocksize: 0 } }],
  { seed: 4 });
await writeCase("v3_u8_raw_one_chunk", "uint8", [11, 14, 23], [bytesLE], { seed: 5 });
