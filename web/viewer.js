// The page of `quatcurve view`: plays the glTF 2.0 binary embedded in the page (base64, element
// #glb) with three.js — GLTFLoader, AnimationMixer, OrbitControls. Bundled with three.js by
// `make build` (esbuild) into python/quatcurve/_viewer/viewer.js, which the page inlines: nothing
// is fetched when the page is viewed, so the one HTML file works from file://.
//
// Query parameters (the test hook; also handy for a still):
//   ?t=SECONDS   pause at that time of the animation (else it plays, looping)
//   ?clip=N      which animation of the file (default 0)
// Whenever a frame is shown, window.quatcurveView and the text of <pre id="state"> hold, as JSON:
//   {ready, time, clip, clips: [{name, duration}], errors: [...],
//    nodes: [{index, name, animated, position, quaternion, localPosition, localQuaternion}]}
// per glTF node index (quaternions scalar-last [x, y, z, w], world = composed through the node
// hierarchy), and every error or warning the page saw (console.error/warn, uncaught errors).
import {
  AnimationMixer, AxesHelper, Box3, Color, DirectionalLight, GridHelper, HemisphereLight,
  PerspectiveCamera, Quaternion, Scene, Vector3, WebGLRenderer,
} from "three";
import { GLTFLoader } from "three/examples/jsm/loaders/GLTFLoader.js";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";

const state = { ready: false, time: 0, clip: 0, clips: [], errors: [], nodes: [] };
window.quatcurveView = state;

function record(kind, args) {
  state.errors.push(`${kind}: ${args.map((a) => (a && a.stack) || String(a)).join(" ")}`);
  publish();
}
for (const kind of ["error", "warn"]) {
  const original = console[kind].bind(console);
  console[kind] = (...args) => { record(kind, args); original(...args); };
}
window.addEventListener("error", (e) => record("uncaught", [e.error || e.message]));
window.addEventListener("unhandledrejection", (e) => record("unhandled rejection", [e.reason]));

function publish() {
  const el = document.getElementById("state");
  if (el) el.textContent = JSON.stringify(state);
}

function glbBytes() {
  const text = document.getElementById("glb").textContent.replace(/\s+/g, "");
  const raw = atob(text);
  const bytes = new Uint8Array(raw.length);
  for (let i = 0; i < raw.length; i++) bytes[i] = raw.charCodeAt(i);
  return bytes.buffer;
}

// glTF: "When normals are not specified, client implementations MUST calculate flat normals."
// three.js leaves that to the application.
function flatNormals(root) {
  root.traverse((o) => {
    if (o.isMesh && !o.geometry.attributes.normal && o.geometry.attributes.position) {
      const g = o.geometry.index ? o.geometry.toNonIndexed() : o.geometry;
      g.computeVertexNormals();
      o.geometry = g;
    }
  });
}

function main(gltf) {
  const params = new URLSearchParams(location.search);
  const still = params.has("t") ? Number(params.get("t")) : null;
  if (still !== null && !Number.isFinite(still)) throw new Error(`?t=${params.get("t")} is not a number`);
  const root = gltf.scene || gltf.scenes[0];
  flatNormals(root);

  const byIndex = [];  // glTF node index -> its object in the scene
  root.traverse((o) => {
    const a = gltf.parser.associations.get(o);
    if (a && a.nodes !== undefined) byIndex[a.nodes] = o;
  });
  const nodeDefs = gltf.parser.json.nodes || [];

  state.clips = gltf.animations.map((c) => ({ name: c.name, duration: c.duration }));
  state.clip = Number(params.get("clip") || 0);
  const clip = gltf.animations[state.clip];
  if (gltf.animations.length && !clip) throw new Error(`?clip=${params.get("clip")}: the file has ${gltf.animations.length} animation(s)`);
  const animated = new Set(clip ? clip.tracks.map((t) => t.name.slice(0, t.name.lastIndexOf("."))) : []);
  const mixer = new AnimationMixer(root);
  if (clip) mixer.clipAction(clip).play();
  const duration = clip ? clip.duration : 0;

  const scene = new Scene();
  scene.background = new Color(0xf2f2ee);
  scene.add(root);
  scene.add(new HemisphereLight(0xffffff, 0x8a8070, 2.0));
  const sun = new DirectionalLight(0xffffff, 2.0);
  sun.position.set(3, 5, 4);
  scene.add(sun);

  // Frame the whole animation: the union of the scene's bounds at 33 times.
  const bounds = new Box3();
  for (let i = 0; i <= 32; i++) {
    mixer.setTime((duration * i) / 32);
    root.updateMatrixWorld(true);
    bounds.expandByObject(root);
  }
  const centre = bounds.getCenter(new Vector3());
  const size = Math.max(bounds.getSize(new Vector3()).length(), 1e-3);
  const grid = new GridHelper(size * 1.5, 10, 0x999990, 0xccccc4);
  grid.position.set(centre.x, bounds.min.y, centre.z);
  scene.add(grid, new AxesHelper(size * 0.3));

  const canvas = document.getElementById("view");
  const renderer = new WebGLRenderer({ canvas, antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  const camera = new PerspectiveCamera(40, 1, size * 0.01, size * 20);
  camera.position.copy(centre).add(new Vector3(0.9, 0.6, 1.1).normalize().multiplyScalar(size * 1.4));
  const controls = new OrbitControls(camera, canvas);
  controls.target.copy(centre);
  controls.update();

  const slider = document.getElementById("time");
  const clock = document.getElementById("clock");
  const button = document.getElementById("play");
  slider.max = String(duration);
  slider.step = String(duration / 1000 || 0.001);
  let playing = still === null && duration > 0;
  let time = still === null ? 0 : still;
  button.textContent = playing ? "pause" : "play";
  button.onclick = () => { playing = !playing; button.textContent = playing ? "pause" : "play"; };
  slider.oninput = () => { playing = false; button.textContent = "play"; time = Number(slider.value); };

  function resize() {
    const w = canvas.clientWidth, h = canvas.clientHeight;
    if (canvas.width !== Math.floor(w * renderer.getPixelRatio()) || canvas.height !== Math.floor(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false);
      camera.aspect = w / Math.max(h, 1);
      camera.updateProjectionMatrix();
    }
  }

  function show() {
    mixer.setTime(time);
    scene.updateMatrixWorld(true);
    resize();
    renderer.render(scene, camera);
    slider.value = String(duration ? time % duration : 0);
    clock.textContent = `${(duration ? time % duration : 0).toFixed(3)} / ${duration.toFixed(3)} s`;
    state.time = time;
    state.nodes = nodeDefs.map((def, index) => {
      const o = byIndex[index];
      if (!o) return { index, name: def.name ?? null, inScene: false };
      const p = o.getWorldPosition(new Vector3()), q = o.getWorldQuaternion(new Quaternion());
      return {
        index, name: def.name ?? null, inScene: true, animated: animated.has(o.name) || animated.has(o.uuid),
        position: p.toArray(), quaternion: q.toArray(),
        localPosition: o.position.toArray(), localQuaternion: o.quaternion.toArray(),
      };
    });
    state.ready = true;
    publish();
  }

  // Playing: a frame per display refresh. Still (?t= or paused with nothing moving): a frame
  // only when something changes, so a still page costs nothing and settles at once.
  let last = null;
  function frame(now) {
    if (playing && last !== null) time = (time + (now - last) / 1000) % duration;
    last = playing ? now : null;
    show();
    if (!playing) renderer.setAnimationLoop(null);
  }
  const wake = () => renderer.setAnimationLoop(frame);
  controls.addEventListener("change", wake);
  button.addEventListener("click", wake);
  slider.addEventListener("input", wake);
  window.addEventListener("resize", wake);
  show();
  if (playing) wake();
}

try {
  new GLTFLoader().parse(glbBytes(), "", (gltf) => {
    try { main(gltf); } catch (e) { record("error", [e]); }
  }, (e) => record("error", [e]));
} catch (e) {
  record("error", [e]);
}
