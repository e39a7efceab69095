// Play a .glb's first animation with three.js in node and print bone world positions (JSON).
// Usage: node tests/three_play.mjs NODE_MODULES_DIR FILE.glb t1 t2 ...   (times in seconds)
// NODE_MODULES_DIR holds the npm package "three"; positions are in glTF axes [m].
import fs from "fs";
import path from "path";
import { pathToFileURL } from "url";

const [modules, file, ...times] = process.argv.slice(2);
globalThis.self = globalThis;
const load = (rel) => import(pathToFileURL(path.join(modules, "three", rel)).href);
const THREE = await load("build/three.module.js");
const { GLTFLoader } = await load("examples/jsm/loaders/GLTFLoader.js");

const bytes = fs.readFileSync(file);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const warn = console.warn;
console.warn = () => {};            // node has no image decoder: the texture is skipped
new GLTFLoader().parse(data, "", (gltf) => {
  console.warn = warn;
  const clip = gltf.animations[0];
  const mixer = new THREE.AnimationMixer(gltf.scene);
  const action = mixer.clipAction(clip);
  action.setLoop(THREE.LoopOnce);   // hold the last frame at t = duration (no wrap to 0)
  action.clampWhenFinished = true;
  action.play();
  const out = { revision: THREE.REVISION, duration: clip.duration, tracks: clip.tracks.length,
                frames: [] };
  for (const t of times.map(Number)) {
    mixer.setTime(t);
    gltf.scene.updateMatrixWorld(true);
    const bones = {};
    gltf.scene.traverse((o) => {
      if (o.isBone) {
        const p = new THREE.Vector3();
        o.getWorldPosition(p);
        bones[o.name] = [p.x, p.y, p.z];
      }
    });
    out.frames.push({ t, bones });
  }
  process.stdout.write(JSON.stringify(out));
}, (err) => { process.stderr.write(String(err) + "\n"); process.exit(1); });
