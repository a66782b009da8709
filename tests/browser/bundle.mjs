// Refreshes pvtexmap/web/three-bundle.min.js: three.js, GLTFLoader, OrbitControls,
// DRACOLoader, KTX2Loader and MeshoptDecoder at the versions package-lock.json pins, bundled
// and minified into one classic script that defines the global PVTEXMAP_THREE (the viewer
// page inlines it and loads nothing else), and Draco's decoder and Basis Universal's
// transcoder beside it.
//   cd tests/browser && npm install && node bundle.mjs
import { build } from 'esbuild';
import { copyFileSync, readFileSync } from 'node:fs';
import { fileURLToPath } from 'node:url';

const web = fileURLToPath(new URL('../../pvtexmap/web/', import.meta.url));
const three = JSON.parse(readFileSync('node_modules/three/package.json', 'utf8')).version;
await build({
  stdin: {
    contents: [
      "export * from 'three';",
      "export { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';",
      "export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';",
      "export { DRACOLoader } from 'three/examples/jsm/loaders/DRACOLoader.js';",
      "export { KTX2Loader } from 'three/examples/jsm/loaders/KTX2Loader.js';",
      "export { MeshoptDecoder } from 'three/examples/jsm/libs/meshopt_decoder.module.js';",
    ].join('\n'),
    resolveDir: process.cwd(),
  },
  bundle: true,
  minify: true,
  format: 'iife',
  globalName: 'PVTEXMAP_THREE',
  target: 'es2020',
  legalComments: 'none',
  // DRACOLoader's default decoder URLs (a CDN) resolve against import.meta.url, which a
  // classic script lacks; the viewer always sets them to its own blob URLs
  define: { 'import.meta.url': 'document.baseURI' },
  banner: { js: `/* three.js ${three} (MIT, see LICENSE.three.txt), GLTFLoader, OrbitControls, DRACOLoader, KTX2Loader, MeshoptDecoder */` },
  outfile: web + 'three-bundle.min.js',
});
copyFileSync('node_modules/three/LICENSE', web + 'LICENSE.three.txt');
// Draco's decoder (Apache-2.0, LICENSE.draco.txt), which a page holds only for a Draco GLB
for (const name of ['draco_wasm_wrapper.js', 'draco_decoder.wasm']) {
  copyFileSync(`node_modules/three/examples/jsm/libs/draco/gltf/${name}`, web + name);
}
// Basis Universal's transcoder (Apache-2.0, LICENSE.basis.txt), only in a page with KTX2
for (const name of ['basis_transcoder.js', 'basis_transcoder.wasm']) {
  copyFileSync(`node_modules/three/examples/jsm/libs/basis/${name}`, web + name);
}
console.log(`three ${three} -> ${web}three-bundle.min.js`);
