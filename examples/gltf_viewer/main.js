// Plays a PIP exported from Blender: one mesh, one morph target (t = 1), the weight animated 0 → 1.
// URL parameters: ?model=file.glb (default pip.glb), ?t=0.5 holds the weight at t (used by check_viewer.py).
// document.body.dataset.state becomes "rendered" after the first frame with the model, or "error: ...".
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

const BROWN = new THREE.Color(0.30, 0.12, 0.04);  // linear RGB, the colours of the Blender example
const BLUE = new THREE.Color(0.04, 0.16, 0.65);
const params = new URLSearchParams(location.search);
const heldT = params.has('t') ? Number(params.get('t')) : null;
const label = document.getElementById('label');

const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setSize(innerWidth, innerHeight);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x5a5a5e);  // sRGB hex, as in index.html
scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 1.5));
const sun = new THREE.DirectionalLight(0xffffff, 2.5);
sun.position.set(3, 5, 4);
scene.add(sun);
const camera = new THREE.PerspectiveCamera(35, innerWidth / innerHeight, 0.01, 100);

let pip = null, mixer = null, clip = null;
const clock = new THREE.Clock();

function morphMesh(root) {
  let found = null;
  root.traverse((o) => { if (!found && o.isMesh && o.morphTargetInfluences?.length) found = o; });
  return found;
}

function frame(object) {
  // the box of t = 0 and of t = 1 together, so the camera holds the whole morph
  const box = new THREE.Box3().setFromObject(object);
  const end = object.geometry.morphAttributes.position[0];
  const relative = object.geometry.morphTargetsRelative;
  const p = new THREE.Vector3();
  for (let i = 0; i < end.count; i++) {
    p.fromBufferAttribute(end, i);
    if (relative) p.add(new THREE.Vector3().fromBufferAttribute(object.geometry.attributes.position, i));
    box.expandByPoint(p.applyMatrix4(object.matrixWorld));
  }
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3()).length();
  camera.position.copy(centre).add(new THREE.Vector3(0.9, 0.6, 1.2).multiplyScalar(size * 0.75));
  camera.lookAt(centre);
}

new GLTFLoader().load(params.get('model') || 'pip.glb', (gltf) => {
  scene.add(gltf.scene);
  gltf.scene.updateMatrixWorld(true);
  pip = morphMesh(gltf.scene);
  if (!pip) { fail('no mesh with a morph target in the file'); return; }
  pip.material = new THREE.MeshStandardMaterial({ roughness: 0.6, flatShading: true });
  frame(pip);
  clip = gltf.animations[0] ?? null;
  if (clip && heldT === null) {
    mixer = new THREE.AnimationMixer(gltf.scene);
    mixer.clipAction(clip).setLoop(THREE.LoopPingPong).play();
  }
}, undefined, (error) => fail(String(error)));

function fail(message) {
  document.body.dataset.state = 'error: ' + message;
  label.textContent = 'error: ' + message;
}

renderer.setAnimationLoop(() => {
  if (pip) {
    if (heldT !== null) pip.morphTargetInfluences[0] = heldT;
    else if (mixer) mixer.update(clock.getDelta());
    else pip.morphTargetInfluences[0] = 0.5 - 0.5 * Math.cos(clock.getElapsedTime());
    const t = pip.morphTargetInfluences[0];
    pip.material.color.copy(BROWN).lerp(BLUE, t);
    label.textContent = `t = ${t.toFixed(2)}` + (clip ? ` (glTF animation "${clip.name}")` : '');
  }
  renderer.render(scene, camera);
  if (pip && document.body.dataset.state === 'loading') document.body.dataset.state = 'rendered';
});

addEventListener('resize', () => {
  camera.aspect = innerWidth / innerHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(innerWidth, innerHeight);
});
