// Opens a viewer page in headless Chromium (software WebGL) and reports, as JSON on stdout:
// the console errors and page errors, every request the page made, and the normal pass
// (window.pvtexmapViewer.normalPass(): view-space normals as base64 float32 RGBA, bottom
// row first, with the camera's view and projection matrices, column-major), the maps of
// each mesh's material (texture ids) and the same after every toggle is clicked once.
//   node drive.mjs CHROMIUM PAGE.html [WIDTH HEIGHT]
import { chromium } from 'playwright-core';
import { pathToFileURL } from 'node:url';

const [executablePath, page, width = '256', height = '256'] = process.argv.slice(2);
const browser = await chromium.launch({
  executablePath,
  args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
const report = { errors: [], requests: [], pass: null };
try {
  const context = await browser.newContext({
    viewport: { width: Number(width), height: Number(height) }, deviceScaleFactor: 1 });
  const tab = await context.newPage();
  tab.on('console', message => {
    if (message.type() === 'error') report.errors.push(message.text());
  });
  tab.on('pageerror', error => report.errors.push(String(error)));
  tab.on('request', request => report.requests.push(request.url().slice(0, 200)));
  const url = pathToFileURL(page).href;
  await tab.goto(url);
  await tab.waitForFunction(() => window.pvtexmapViewer, null, { timeout: 30000 });
  await tab.evaluate(() => window.pvtexmapViewer.ready);
  report.pass = await tab.evaluate(() => window.pvtexmapViewer.normalPass());
  const maps = () => window.pvtexmapViewer.state.meshes.map(mesh => ({
    tangents: Boolean(mesh.geometry.attributes.tangent),
    ...Object.fromEntries(['map', 'normalMap', 'aoMap', 'emissiveMap', 'metalnessMap',
      'roughnessMap'].map(key => [key, mesh.material[key] ? mesh.material[key].uuid : null])),
    frames: window.pvtexmapViewer.state.frames.visible,
  }));
  report.maps = await tab.evaluate(maps);
  // every toggle clicked once: checker on, normal map off, tangent frames on
  await tab.evaluate(() => document.querySelectorAll('[data-toggle]').forEach(box => box.click()));
  report.toggled = await tab.evaluate(maps);
  report.url = url;
} catch (error) {
  report.errors.push(String(error));
} finally {
  await browser.close();
}
process.stdout.write(JSON.stringify(report));
