// Refreshes pvtexmap/web/three-bundle.min.js: three.js, GLTFLoader and OrbitControls at the
// versions package-lock.json pins, bundled and minified into one classic script that
// defines the global PVTEXMAP_THREE (the viewer page inlines it and loads nothing else).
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
    ].join('\n'),
    resolveDir: process.cwd(),
  },
  bundle: true,
  minify: true,
  format: 'iife',
  globalName: 'PVTEXMAP_THREE',
  target: 'es2020',
  legalComments: 'none',
  banner: { js: `/* three.js ${three} (MIT, see LICENSE.three.txt), GLTFLoader, OrbitControls */` },
  outfile: web + 'three-bundle.min.js',
});
copyFileSync('node_modules/three/LICENSE', web + 'LICENSE.three.txt');
console.log(`three ${three} -> ${web}three-bundle.min.js`);
