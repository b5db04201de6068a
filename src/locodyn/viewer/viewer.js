// locodyn viewer: draws the bodies of a simulated trajectory with three.js (global THREE, inlined
// above this script). The data (element #locodyn-data) is written by locodyn.viewer.scene: poses
// W_H_B per shown sample as float32 [R row-major (9), p (3)], world frame z up, SI units.
(function () {
  'use strict';
  const data = JSON.parse(document.getElementById('locodyn-data').textContent);
  if (data.format !== 'locodyn-viewer/1') {
    throw new Error('locodyn viewer: unknown data format ' + JSON.stringify(data.format));
  }

  // base64 of little-endian float32 -> Float32Array
  function floats(text) {
    const bin = atob(text);
    const bytes = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Float32Array(bytes.buffer);
  }

  const N = data.frames;
  const nb = data.bodies.names.length;
  const nc = data.contact_names.length;
  const times = floats(data.t);
  const poses = floats(data.poses);                       // (N, nb, 12)
  const path = data.path ? floats(data.path) : null;      // (N, 3)
  const contacts = data.contacts ? floats(data.contacts) : null;  // (N, nc, 6)

  // --- renderer, camera (z up, as locodyn's world), lights --------------------------------
  const canvasBox = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  canvasBox.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
  camera.up.set(0, 0, 1);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8f99, 2.0));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(3, -4, 6);
  scene.add(sun);

  // --- bodies: a group per body posed per frame; its shapes placed in it by (R_BG, p_BG) ---
  function placement(R, p) {
    return new THREE.Matrix4().set(R[0], R[1], R[2], p[0], R[3], R[4], R[5], p[1],
                                   R[6], R[7], R[8], p[2], 0, 0, 0, 1);
  }
  function geometryOf(s) {
    const [a, b, c] = s.size;
    switch (s.kind) {
      case 'sphere': return new THREE.SphereGeometry(a, 24, 16);
      case 'box': return new THREE.BoxGeometry(a, b, c);
      // three's cylinder and capsule lie along y: turned onto z, locodyn's axis
      case 'cylinder': return new THREE.CylinderGeometry(a, a, b, 24).rotateX(Math.PI / 2);
      case 'capsule': return new THREE.CapsuleGeometry(a, b, 8, 24).rotateX(Math.PI / 2);
      case 'disc': return new THREE.CircleGeometry(a, 32);
      default: throw new Error('locodyn viewer: unknown shape kind ' + s.kind);
    }
  }
  const bodies = [];
  for (let i = 0; i < nb; i++) {
    const g = new THREE.Group();
    g.name = data.bodies.names[i];
    g.matrixAutoUpdate = false;
    scene.add(g);
    bodies.push(g);
  }
  data.shapes.forEach(function (s) {
    const hue = (0.33 + 0.61803 * s.body) % 1;
    const material = new THREE.MeshStandardMaterial({
      color: new THREE.Color().setHSL(hue, s.role === 'fallback' ? 0.2 : 0.55, 0.5),
      roughness: 0.6, metalness: 0.05, side: s.kind === 'disc' ? THREE.DoubleSide : THREE.FrontSide,
      transparent: s.role === 'visual' && s.mesh !== null, opacity: s.mesh !== null ? 0.6 : 1.0,
    });
    const mesh = new THREE.Mesh(geometryOf(s), material);
    mesh.name = s.name;
    mesh.matrixAutoUpdate = false;
    mesh.matrix.copy(placement(s.R, s.p));
    bodies[s.body].add(mesh);
  });

  // --- the size of the scene over the whole run: camera, grid, arrow scale ----------------
  const box = new THREE.Box3();
  const v = new THREE.Vector3();
  for (let k = 0; k < N; k++) {
    for (let i = 0; i < nb; i++) {
      const o = (k * nb + i) * 12;
      box.expandByPoint(v.set(poses[o + 9], poses[o + 10], poses[o + 11]));
    }
  }
  let reach = 0;
  data.shapes.forEach(function (s) {
    reach = Math.max(reach, Math.hypot(s.p[0], s.p[1], s.p[2]) + Math.max(s.size[0], s.size[1], s.size[2]));
  });
  box.expandByScalar(reach);
  const center = box.getCenter(new THREE.Vector3());
  const radius = Math.max(box.getSize(new THREE.Vector3()).length() / 2, 0.05);

  const gridSize = Math.pow(10, Math.ceil(Math.log10(4 * radius)));
  const grid = new THREE.GridHelper(gridSize, 20, 0xa0a4ad, 0xd2d5db);
  grid.rotateX(Math.PI / 2);                  // three's grid lies in x-z: into the ground plane x-y
  grid.position.set(Math.round(center.x), Math.round(center.y), 0);
  scene.add(grid);
  scene.add(new THREE.AxesHelper(0.2 * radius));

  if (path) {
    const line = new THREE.BufferGeometry();
    line.setAttribute('position', new THREE.Float32BufferAttribute(path, 3));
    scene.add(new THREE.Line(line, new THREE.LineBasicMaterial({ color: 0x505866 })));
  }

  // --- contact force arrows: length |f| * scale, the largest force 0.3 of the scene's size --
  const arrows = [];
  let forceScale = 0;
  if (contacts) {
    let fmax = 0;
    for (let j = 0; j < N * nc; j++) {
      fmax = Math.max(fmax, Math.hypot(contacts[6 * j + 3], contacts[6 * j + 4], contacts[6 * j + 5]));
    }
    forceScale = fmax > 0 ? 0.3 * radius / fmax : 0;
    for (let j = 0; j < nc; j++) {
      const a = new THREE.ArrowHelper(new THREE.Vector3(0, 0, 1), new THREE.Vector3(), 1, 0xd9480f);
      a.name = data.contact_names[j];
      a.visible = false;
      scene.add(a);
      arrows.push(a);
    }
  }

  camera.position.copy(center).add(new THREE.Vector3(0.9, -1.9, 1.1).multiplyScalar(radius * 1.6));
  camera.near = radius / 100;
  camera.far = radius * 100;
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.copy(center);
  controls.update();

  // --- posing a frame ----------------------------------------------------------------------
  const slider = document.getElementById('time');
  const label = document.getElementById('clock');
  const playButton = document.getElementById('play');
  const speedSelect = document.getElementById('speed');
  slider.max = String(N - 1);
  let current = 0;

  function setFrame(k) {
    k = Math.max(0, Math.min(N - 1, Math.round(k)));
    current = k;
    for (let i = 0; i < nb; i++) {
      const o = (k * nb + i) * 12;
      const P = poses;
      bodies[i].matrix.set(P[o], P[o + 1], P[o + 2], P[o + 9], P[o + 3], P[o + 4], P[o + 5], P[o + 10],
                           P[o + 6], P[o + 7], P[o + 8], P[o + 11], 0, 0, 0, 1);
      bodies[i].matrixWorldNeedsUpdate = true;
    }
    for (let j = 0; j < arrows.length; j++) {
      const o = (k * nc + j) * 6;
      const f = new THREE.Vector3(contacts[o + 3], contacts[o + 4], contacts[o + 5]);
      const n = f.length();
      arrows[j].visible = n > 0 && forceScale > 0;
      if (arrows[j].visible) {
        const length = n * forceScale;
        arrows[j].position.set(contacts[o], contacts[o + 1], contacts[o + 2]);
        arrows[j].setDirection(f.divideScalar(n));
        arrows[j].setLength(length, Math.min(0.3 * length, 0.05 * radius), Math.min(0.2 * length, 0.03 * radius));
      }
    }
    slider.value = String(k);
    label.textContent = 't = ' + times[k].toFixed(3) + ' s';
    scene.updateMatrixWorld(true);
    render();
  }

  function render() {
    renderer.render(scene, camera);
  }

  function resize() {
    const w = canvasBox.clientWidth, h = canvasBox.clientHeight;
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = w + 'px';
    renderer.domElement.style.height = h + 'px';
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
    render();
  }

  // --- playback: simulated time advances by wall time x speed, looping -----------------------
  let playing = N > 1;
  let simTime = times[0];
  let lastWall = null;
  function setPlaying(on) {
    playing = on && N > 1;
    playButton.textContent = playing ? 'pause' : 'play';
    lastWall = null;
  }
  function frameAt(time) {
    let lo = 0, hi = N - 1;                      // the last sample with t <= time
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (times[mid] <= time) lo = mid; else hi = mid - 1;
    }
    return lo;
  }
  function tick(wall) {
    if (playing) {
      if (lastWall !== null) {
        simTime += (wall - lastWall) / 1000 * Number(speedSelect.value);
        if (simTime > times[N - 1]) simTime = times[0];
      }
      lastWall = wall;
      const k = frameAt(simTime);
      if (k !== current) setFrame(k);
    }
    requestAnimationFrame(tick);
  }

  playButton.addEventListener('click', function () {
    if (!playing) simTime = current === N - 1 ? times[0] : times[current];
    setPlaying(!playing);
  });
  slider.addEventListener('input', function () {
    setPlaying(false);
    setFrame(Number(slider.value));
    simTime = times[current];
  });
  controls.addEventListener('change', render);
  window.addEventListener('resize', resize);
  window.addEventListener('keydown', function (e) {
    if (e.key === ' ' && e.target === document.body) { e.preventDefault(); playButton.click(); }
  });

  document.getElementById('title').textContent = data.title;
  document.title = data.title + ' - locodyn viewer';
  setPlaying(playing);
  resize();
  setFrame(0);
  requestAnimationFrame(tick);

  // for tests and the console: the decoded data and the drawn state
  window.locodynViewer = {
    data: data,
    frames: N,
    times: times,
    // show sample k and stay there (playback paused)
    setFrame: function (k) { setPlaying(false); setFrame(k); simTime = times[current]; },
    frame: function () { return current; },
    playing: function () { return playing; },
    play: function () { setPlaying(true); },
    pause: function () { setPlaying(false); },
    // W_H_B of body i as drawn now: 16 numbers, column-major (three's Matrix4.elements)
    bodyMatrixWorld: function (i) { return Array.from(bodies[i].matrixWorld.elements); },
    shapeCount: data.shapes.length,
    visibleArrows: function () { return arrows.filter(function (a) { return a.visible; }).length; },
    ready: true,
  };
})();
