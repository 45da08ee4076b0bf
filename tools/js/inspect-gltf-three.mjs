// Loads a GLB with three.js's GLTFLoader (the loader three.js apps and the studio use) and
// writes what it found as JSON: per mesh, its morph target names (morphTargetDictionary) and
// the base and morphed vertex positions in facerig vertex order (the _VERTEX_ID attribute
// merges UV-seam copies back). Node has no image decoder, so textures load as empty ones.
// Usage: node inspect-gltf-three.mjs IN.glb OUT.json
import fs from 'node:fs';
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const [input, output] = process.argv.slice(2);
const bytes = fs.readFileSync(input);
const loader = new GLTFLoader();
loader.register(() => ({ name: 'facerig_no_images', loadTexture: () => Promise.resolve(new THREE.Texture()) }));
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
loader.parse(buffer, '', (gltf) => {
  const out = {};
  gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    const g = o.geometry;
    const pos = g.attributes.position;
    const ids = g.attributes._vertex_id;  // GLTFLoader lower-cases custom attribute names
    const n = ids ? Math.max(...Array.from(ids.array)) + 1 : pos.count;
    const idOf = (i) => (ids ? Math.round(ids.getX(i)) : i);
    const gather = (delta) => {
      const a = new Array(3 * n).fill(0);
      for (let i = 0; i < pos.count; i++) {
        const v = idOf(i);
        for (let c = 0; c < 3; c++) a[3 * v + c] = pos.array[3 * i + c] + (delta ? delta.array[3 * i + c] : 0);
      }
      return a;
    };
    const names = Object.keys(o.morphTargetDictionary || {});
    const keys = { Basis: gather(null) };
    const morphs = g.morphAttributes.position || [];
    if (!g.morphTargetsRelative) throw new Error('morph targets are not relative');
    for (const name of names) keys[name] = gather(morphs[o.morphTargetDictionary[name]]);
    out[o.name || `mesh${Object.keys(out).length}`] = {
      vertices: n, gltf_vertices: pos.count, targets: names,
      textured: !!(o.material && o.material.map), animations: gltf.animations.map((a) => ({
        name: a.name, duration: a.duration, tracks: a.tracks.map((t) => ({ name: t.name, keys: t.times.length })) })),
      shape_keys: keys,
    };
  });
  fs.writeFileSync(output, JSON.stringify(out));
}, (err) => { console.error(`three.js GLTFLoader: ${input}: ${err.message || err}`); process.exit(1); });
