// The pvtexmap viewer: draws one GLB (given as bytes) with three.js, which the page defines
// as the global PVTEXMAP_THREE (three-bundle.min.js, inlined beside this file). Nothing is
// fetched: the GLB is parsed from memory, its images are decoded from blob URLs, and
// options.decoders.draco ({js, wasm: base64}) is Draco's decoder for a Draco GLB,
// options.decoders.ktx2 Basis Universal's transcoder for KTX2 textures.
function pvtexmapView(container, glb, options = {}) {
  const THREE = PVTEXMAP_THREE;
  const width = () => Math.max(container.clientWidth, 1);
  const height = () => Math.max(container.clientHeight, 1);
  const renderer = new THREE.WebGLRenderer({ antialias: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  renderer.setSize(width(), height());
  container.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(options.background || '#404048');
  // a sky-and-ground fill (an environment map would show metals better, but prefiltering
  // one takes seconds under software WebGL)
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404040, 1.2));
  const camera = new THREE.PerspectiveCamera(35, width() / height(), 0.01, 1000);
  // the light follows the camera: a child of it, shining along its view
  const light = new THREE.DirectionalLight(0xffffff, 2.5);
  light.position.set(0.3, 0.4, 1);
  light.target.position.set(0, 0, -1);
  camera.add(light, light.target);
  scene.add(camera);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);

  const state = { meshes: [], frames: null, checker: null, normalMaps: true, showChecker: false };
  const draw = () => renderer.render(scene, camera);
  controls.addEventListener('change', draw);
  new ResizeObserver(() => {
    camera.aspect = width() / height();
    camera.updateProjectionMatrix();
    renderer.setSize(width(), height());
    draw();
  }).observe(container);

  function checkerTexture() {
    const canvas = document.createElement('canvas');
    canvas.width = canvas.height = 512;
    const context = canvas.getContext('2d');
    for (let i = 0; i < 16; i++) {
      for (let j = 0; j < 16; j++) {
        context.fillStyle = (i + j) % 2 ? '#e8e8e8' : '#303030';
        context.fillRect(32 * i, 32 * j, 32, 32);
      }
    }
    context.fillStyle = '#d03030';  // the corner at u = 0, v = 0 (glTF's v runs down)
    context.fillRect(0, 480, 32, 32);
    const texture = new THREE.CanvasTexture(canvas);
    texture.colorSpace = THREE.SRGBColorSpace;
    texture.wrapS = texture.wrapT = THREE.RepeatWrapping;
    texture.flipY = false;  // glTF's texture coordinates
    return texture;
  }

  function tangentFrames(size) {
    // T red, B green (w * N x T), N blue at up to 4000 vertices
    const positions = [], colors = [];
    const add = (p, d, c) => {
      positions.push(p.x, p.y, p.z, p.x + d.x * size, p.y + d.y * size, p.z + d.z * size);
      colors.push(...c, ...c);
    };
    const p = new THREE.Vector3(), n = new THREE.Vector3(), t = new THREE.Vector3();
    const b = new THREE.Vector3();
    for (const mesh of state.meshes) {
      const g = mesh.geometry.attributes;
      if (!g.normal) continue;
      const step = Math.max(1, Math.floor(g.position.count / 4000));
      for (let i = 0; i < g.position.count; i += step) {
        p.fromBufferAttribute(g.position, i).applyMatrix4(mesh.matrixWorld);
        n.fromBufferAttribute(g.normal, i).transformDirection(mesh.matrixWorld);
        add(p, n, [0.2, 0.4, 1]);
        if (g.tangent) {
          t.fromBufferAttribute(g.tangent, i).transformDirection(mesh.matrixWorld);
          b.crossVectors(n, t).multiplyScalar(g.tangent.getW(i));
          add(p, t, [1, 0.2, 0.2]);
          add(p, b, [0.2, 1, 0.2]);
        }
      }
    }
    const geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    geometry.setAttribute('color', new THREE.Float32BufferAttribute(colors, 3));
    return new THREE.LineSegments(geometry, new THREE.LineBasicMaterial({ vertexColors: true }));
  }

  function apply() {
    for (const mesh of state.meshes) {
      const m = mesh.material, own = mesh.userData.pvtexmap;
      m.map = state.showChecker ? state.checker : own.map;
      if (state.showChecker && !own.map) m.color.set(0xffffff);
      else m.color.copy(own.color);
      m.normalMap = state.normalMaps ? own.normalMap : null;
      m.needsUpdate = true;
    }
    draw();
  }

  function base64(bytes) {
    let text = '';
    for (let i = 0; i < bytes.length; i += 0x8000) {
      text += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
    }
    return btoa(text);
  }

  function normalPass() {
    // the view-space shaded normal of every pixel, as three.js's shader computes it for the
    // lit pass (the same normal map, normal scale and tangents), read back as floats
    const size = renderer.getDrawingBufferSize(new THREE.Vector2());
    const target = new THREE.WebGLRenderTarget(size.x, size.y, { type: THREE.FloatType });
    const saved = new Map();
    for (const mesh of state.meshes) {
      const m = mesh.material;
      saved.set(mesh, m);
      mesh.material = new THREE.MeshNormalMaterial({
        normalMap: m.normalMap, normalScale: m.normalScale, side: m.side });
    }
    const background = scene.background;
    const frames = state.frames && state.frames.visible;
    scene.background = null;
    if (state.frames) state.frames.visible = false;
    renderer.setRenderTarget(target);
    renderer.setClearColor(0x000000, 0);
    renderer.clear();
    renderer.render(scene, camera);
    const pixels = new Float32Array(size.x * size.y * 4);
    renderer.readRenderTargetPixels(target, 0, 0, size.x, size.y, pixels);
    renderer.setRenderTarget(null);
    target.dispose();
    for (const [mesh, m] of saved) { mesh.material.dispose(); mesh.material = m; }
    scene.background = background;
    if (state.frames) state.frames.visible = frames;
    draw();
    return {
      width: size.x, height: size.y, pixels: base64(new Uint8Array(pixels.buffer)),
      view: camera.matrixWorldInverse.elements.slice(),
      projection: camera.projectionMatrix.elements.slice(),
    };
  }

  function toggles() {
    const panel = document.createElement('div');
    panel.style.cssText = 'position:absolute;top:8px;left:8px;padding:6px 10px;'
      + 'background:rgba(0,0,0,.55);color:#eee;font:13px sans-serif;border-radius:4px';
    const box = (label, checked, change) => {
      const row = document.createElement('label');
      row.style.display = 'block';
      const input = document.createElement('input');
      input.type = 'checkbox';
      input.checked = checked;
      input.dataset.toggle = label;
      input.addEventListener('change', () => change(input.checked));
      row.append(input, ' ' + label);
      panel.appendChild(row);
    };
    box('UV checker', false, on => { state.showChecker = on; apply(); });
    box('normal map', true, on => { state.normalMaps = on; apply(); });
    box('tangent frames', false, on => { state.frames.visible = on; draw(); });
    container.style.position = container.style.position || 'relative';
    container.appendChild(panel);
  }

  const ready = new Promise((resolve, reject) => {
    const loader = new THREE.GLTFLoader().setMeshoptDecoder(THREE.MeshoptDecoder);
    const { draco, ktx2 } = options.decoders || {};
    const url = (data, type) => URL.createObjectURL(new Blob([data], { type }));
    const bytes = base64 => Uint8Array.from(atob(base64), c => c.charCodeAt(0));
    if (draco) {
      // Draco's decoder from the page, never from the network (its default is a CDN)
      loader.setDRACOLoader(new THREE.DRACOLoader().setDecoderPath({
        js: url(draco.js, 'text/javascript'), wasm: url(bytes(draco.wasm), 'application/wasm') }));
    }
    if (ktx2) {
      // Basis Universal's transcoder from the page too: the loader asks its manager for
      // the two files by name, and gets blob URLs
      const files = { 'page:basis_transcoder.js': url(ktx2.js, 'text/javascript'),
                      'page:basis_transcoder.wasm': url(bytes(ktx2.wasm), 'application/wasm') };
      const manager = new THREE.LoadingManager().setURLModifier(name => files[name] || name);
      loader.setKTX2Loader(new THREE.KTX2Loader(manager).setTranscoderPath('page:')
        .detectSupport(renderer));
    }
    loader.parse(glb.buffer, '', gltf => {
      const root = gltf.scene;
      scene.add(root);
      root.updateMatrixWorld(true);
      root.traverse(object => {
        if (!object.isMesh) return;
        const m = object.material;
        object.userData.pvtexmap = { map: m.map, normalMap: m.normalMap, color: m.color.clone() };
        state.meshes.push(object);
      });
      const box = new THREE.Box3().setFromObject(root);
      const centre = box.getCenter(new THREE.Vector3());
      const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 1e-6);
      const distance = radius / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
      camera.position.copy(centre).add(new THREE.Vector3(0.6, 0.45, 1).normalize()
        .multiplyScalar(distance));
      camera.near = distance / 100;
      camera.far = distance * 10;
      camera.updateProjectionMatrix();
      controls.target.copy(centre);
      controls.update();
      state.checker = checkerTexture();
      state.frames = tangentFrames(radius * 0.04);
      state.frames.visible = false;
      scene.add(state.frames);
      toggles();
      draw();
      resolve();
    }, reject);
  });
  return { ready, normalPass, draw, camera, controls, renderer, scene, state, apply };
}
