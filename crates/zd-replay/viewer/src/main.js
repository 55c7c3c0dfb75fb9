// The zd replay page (docs/replay.md): the run's data is the JSON in the
// page's #zd-data element; everything shown from it is set as text
// (textContent, option labels), never as markup, and nothing is loaded
// from anywhere (the page's Content-Security-Policy forbids it).
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { ColladaLoader } from 'three/examples/jsm/loaders/ColladaLoader.js';
import URDFLoader from 'urdf-loader';

const PALETTE = ['#d62728', '#ff7f0e', '#2ca02c', '#1f77b4', '#9467bd', '#8c564b', '#e377c2', '#17becf', '#bcbd22', '#7f7f7f'];
/** Run i's colour: the palette, then hues spread by the golden angle. */
const color = (i) => (i < PALETTE.length ? PALETTE[i] : `hsl(${(i * 137.5) % 360}, 65%, 45%)`);
/** A number as text, a dash for a missing one (JSON's null for NaN). */
const shown = (v, f) => (typeof v === 'number' && Number.isFinite(v) ? f(v) : '-');
const data = JSON.parse(document.getElementById('zd-data').textContent);

/** An element with its text (never markup) and class. */
function el(tag, text, cls) {
    const e = document.createElement(tag);
    if (text !== undefined) e.textContent = String(text);
    if (cls) e.className = cls;
    return e;
}

// ---- the scene -------------------------------------------------------
const view = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color('#f4f5f7');
const camera = new THREE.PerspectiveCamera(45, 1, 1e-4, 1e4);
camera.up.set(0, 0, 1);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.AmbientLight(0xffffff, 0.7));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(2, -3, 4);
scene.add(sun);

const linkMaterial = new THREE.MeshStandardMaterial({ color: '#8a97a8', metalness: 0.1, roughness: 0.6 });
const jointMaterial = new THREE.MeshStandardMaterial({ color: '#3b4a5e' });

/** A cylinder of radius r from a to b (updated in place by setSpan). */
function span(r, material) {
    const m = new THREE.Mesh(new THREE.CylinderGeometry(r, r, 1, 16), material);
    m.matrixAutoUpdate = false;
    return m;
}
const UP = new THREE.Vector3(0, 1, 0);
function setSpan(mesh, a, b) {
    const d = new THREE.Vector3().subVectors(b, a);
    const len = Math.max(d.length(), 1e-9);
    const q = new THREE.Quaternion().setFromUnitVectors(UP, d.clone().divideScalar(len));
    mesh.matrix.compose(a.clone().add(b).multiplyScalar(0.5), q, new THREE.Vector3(1, len, 1));
    mesh.matrixWorldNeedsUpdate = true;
}

// ---- the robot -------------------------------------------------------
/** The URDF with every link and joint renamed to a plain id (urdf-loader
 *  finds elements by CSS selectors, which a name holding quotes breaks),
 *  and the ids of the original names. */
function plainNames(text) {
    const doc = new DOMParser().parseFromString(text, 'application/xml');
    const ids = new Map();
    const id = (kind, name) => {
        const key = `${kind}:${name}`;
        if (!ids.has(key)) ids.set(key, `zd_${kind}${ids.size}`);
        return ids.get(key);
    };
    const rename = (e, attr, kind) => { if (e.hasAttribute(attr)) e.setAttribute(attr, id(kind, e.getAttribute(attr))); };
    const robot = doc.documentElement;
    // A material's texture is an image file: never fetched.
    [...doc.getElementsByTagName('texture')].forEach((t) => t.remove());
    for (const e of robot.children) {
        if (e.tagName === 'link') rename(e, 'name', 'l');
        if (e.tagName !== 'joint') continue;
        rename(e, 'name', 'j');
        for (const c of e.children) {
            if (c.tagName === 'parent' || c.tagName === 'child') rename(c, 'link', 'l');
            if (c.tagName === 'mimic') rename(c, 'joint', 'j');
        }
    }
    return { text: new XMLSerializer().serializeToString(doc), link: (n) => id('l', n), joint: (n) => id('j', n) };
}

/** The bytes of a base64 text. */
function bytes(text) {
    const raw = atob(text);
    const out = new Uint8Array(raw.length);
    for (let i = 0; i < raw.length; i++) out[i] = raw.charCodeAt(i);
    return out.buffer;
}

// A mesh's own textures and images are never fetched: every URL a loader
// asks for is one transparent pixel.
const PIXEL = 'data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAQAAAC1HAwCAAAAC0lEQVR42mNkYAAAAAYAAjCB0C8AAAAASUVORK5CYII=';
const quiet = new THREE.LoadingManager();
quiet.setURLModifier(() => PIXEL);

/** The embedded mesh `path` names (the URDF's own name for it), as an
 *  object drawn in the URDF's material; null when it is not embedded. */
const meshCount = { drawn: 0, missing: 0 };
function embeddedMesh(meshes, path, material) {
    const m = meshes[path];
    if (!m) { meshCount.missing += 1; return null; }
    let obj;
    if (m.format === 'stl') obj = new THREE.Mesh(new STLLoader(quiet).parse(bytes(m.base64)), material);
    else if (m.format === 'obj') obj = new OBJLoader(quiet).parse(new TextDecoder().decode(bytes(m.base64)));
    else if (m.format === 'dae') obj = new ColladaLoader(quiet).parse(new TextDecoder().decode(bytes(m.base64)), '').scene;
    else return null;
    obj.traverse((c) => { if (c.isMesh) c.material = material; });
    meshCount.drawn += 1;
    return obj;
}

/** Serial arm: the URDF (its visual geometry, its collision geometry when
 *  the visual meshes were too large to embed) and a skeleton through the
 *  chain's joints to the tip. */
function serialArm(robot, size) {
    const loader = new URDFLoader(quiet);
    // package://P/R stays as the URDF wrote it: the key of its embedded data.
    loader.packages = (pkg) => `package://${pkg}`;
    loader.parseVisual = robot.geometry !== 'collision';
    loader.parseCollision = robot.geometry === 'collision';
    const meshes = robot.meshes || {};
    loader.loadMeshCb = (path, manager, material, done) => done(embeddedMesh(meshes, path, material));
    const names = plainNames(robot.urdf);
    const urdf = loader.parse(names.text);
    const joint = (name) => urdf.joints[names.joint(name)];
    const holder = new THREE.Group();
    holder.matrixAutoUpdate = false;
    holder.add(urdf);
    scene.add(holder);
    // The chain's base frame is the scene's frame.
    urdf.updateMatrixWorld(true);
    const base = urdf.links[names.link(robot.base)] || urdf;
    holder.matrix.copy(base.matrixWorld.clone().invert());
    const r = size * (Object.keys(meshes).length ? 0.006 : 0.015);
    const points = robot.joints.map(joint).concat([urdf.links[names.link(robot.tip)]]);
    const balls = points.map(() => new THREE.Mesh(new THREE.SphereGeometry(r * 1.4, 16, 12), jointMaterial));
    // From the base (the origin) through each joint to the tip.
    const bones = points.map(() => span(r, linkMaterial));
    const baseBall = new THREE.Mesh(new THREE.SphereGeometry(r * 1.6, 16, 12), jointMaterial);
    balls.concat(bones, [baseBall]).forEach((m) => scene.add(m));
    const world = (o) => { scene.updateMatrixWorld(true); return o.getWorldPosition(new THREE.Vector3()); };
    return {
        set(q) {
            robot.joints.forEach((name, i) => joint(name).setJointValue(q[i]));
            scene.updateMatrixWorld(true);
            const at = points.map((p) => p.getWorldPosition(new THREE.Vector3()));
            at.forEach((p, i) => balls[i].position.copy(p));
            const from = [new THREE.Vector3()].concat(at);
            bones.forEach((b, i) => setSpan(b, from[i], from[i + 1]));
            return at;
        },
        tip() { const p = world(points[points.length - 1]); return [p.x, p.y, p.z]; },
    };
}

/** Stewart platform: base and platform hexagons and the six legs. */
function stewart(robot, size) {
    const anchors = (list) => list.map((a) => new THREE.Vector3(a[0], a[1], a[2]));
    const base = anchors(robot.base_anchors);
    const top = anchors(robot.platform_anchors);
    const plate = (pts, color) => {
        const shape = new THREE.Shape(pts.map((p) => new THREE.Vector2(p.x, p.y)));
        return new THREE.Mesh(new THREE.ShapeGeometry(shape), new THREE.MeshStandardMaterial({ color, side: THREE.DoubleSide, transparent: true, opacity: 0.8 }));
    };
    scene.add(plate(base, '#8a97a8'));
    const platform = new THREE.Group();
    platform.add(plate(top, '#3b6ea8'));
    scene.add(platform);
    const legs = base.map(() => span(size * 0.012, linkMaterial));
    legs.forEach((l) => scene.add(l));
    return {
        set(q, p, R) {
            platform.position.set(p[0], p[1], p[2]);
            if (R) {
                const m = new THREE.Matrix4().set(R[0], R[1], R[2], 0, R[3], R[4], R[5], 0, R[6], R[7], R[8], 0, 0, 0, 0, 1);
                platform.quaternion.setFromRotationMatrix(m);
            }
            scene.updateMatrixWorld(true);
            const ends = top.map((a) => a.clone().applyMatrix4(platform.matrixWorld));
            legs.forEach((leg, i) => setSpan(leg, base[i], ends[i]));
            return base.concat(ends);
        },
        tip() { scene.updateMatrixWorld(true); const p = platform.getWorldPosition(new THREE.Vector3()); return [p.x, p.y, p.z]; },
        legs() { scene.updateMatrixWorld(true); return base.map((b, i) => b.distanceTo(top[i].clone().applyMatrix4(platform.matrixWorld))); },
    };
}

// ---- paths and obstacles ----------------------------------------------
function line(points, color, width) {
    const g = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p[0], p[1], p[2])));
    return new THREE.Line(g, new THREE.LineBasicMaterial({ color, linewidth: width || 1 }));
}

/** An obstacle at its pose; one that moves follows its sampled path. */
function obstacle(o) {
    const mat = new THREE.MeshStandardMaterial({ color: '#c0504d', transparent: true, opacity: 0.55 });
    let g;
    if (o.shape === 'box') g = new THREE.BoxGeometry(o.size[0], o.size[1], o.size[2]);
    else if (o.shape === 'sphere') g = new THREE.SphereGeometry(o.radius, 24, 16);
    else if (o.shape === 'cylinder') g = new THREE.CylinderGeometry(o.radius, o.radius, o.length, 24).rotateX(Math.PI / 2);
    else if (o.shape === 'capsule') g = new THREE.CapsuleGeometry(o.radius, o.length, 8, 16).rotateX(Math.PI / 2);
    else return null;
    const m = new THREE.Mesh(g, mat);
    m.position.set(...o.xyz);
    m.quaternion.set(...o.quaternion);
    return { mesh: m, path: o.path || null };
}

/** Moves each moving obstacle to its sample nearest `t`. */
function placeObstacles(list, t) {
    list.forEach(({ mesh, path }) => {
        if (!path) return;
        let k = path.t.findIndex((s) => s >= t);
        if (k < 0) k = path.t.length - 1;
        mesh.position.set(...path.xyz[k]);
    });
}

// ---- the page ---------------------------------------------------------
const runs = data.runs;
const extent = (() => {
    const box = new THREE.Box3();
    runs.forEach((r) => r.desired.concat(r.p).forEach((p) => box.expandByPoint(new THREE.Vector3(p[0], p[1], p[2]))));
    box.expandByPoint(new THREE.Vector3(0, 0, 0));
    return box;
})();
const pathSize = Math.max(extent.getSize(new THREE.Vector3()).length(), 1e-6);
const robot = data.robot.kind === 'stewart' ? stewart(data.robot, pathSize) : serialArm(data.robot, pathSize);
// The view holds the robot where it starts as well as the paths.
robot.set(runs[0].q[0], runs[0].p[0], runs[0].R ? runs[0].R[0] : null).forEach((p) => extent.expandByPoint(p));
(data.obstacles || []).forEach((o) => extent.expandByPoint(new THREE.Vector3(...o.xyz)));
const size = Math.max(extent.getSize(new THREE.Vector3()).length(), 1e-6);
const obstacles = (data.obstacles || []).map(obstacle).filter(Boolean);
obstacles.forEach((o) => scene.add(o.mesh));
const grid = new THREE.GridHelper(2 * size, 20, '#c8ccd2', '#dde0e4');
grid.rotateX(Math.PI / 2);
scene.add(grid);

const panel = document.getElementById('panel');
panel.appendChild(el('h1', data.title));
const verdict = el('div', '', 'verdict');
if (data.robot.meshes_note) panel.appendChild(el('div', `meshes: ${data.robot.meshes_note}`, 'note'));
const select = el('select');
runs.forEach((r, i) => { const o = el('option', r.label); o.value = String(i); select.appendChild(o); });
const play = el('button', 'play');
const slider = el('input');
slider.type = 'range';
slider.min = '0';
const clock = el('div', '', 'clock');
const speed = el('select');
[1, 10, 100].forEach((s) => { const o = el('option', `${s}x`); o.value = String(s); speed.appendChild(o); });
const plot = el('canvas');
plot.width = 460;
plot.height = 220;
const legend = el('div', '', 'legend');
runs.forEach((r, i) => {
    const item = el('span', r.label, 'item');
    item.style.borderLeft = `12px solid ${color(i)}`;
    legend.appendChild(item);
});
const bars = el('div', '', 'bars');
[select, verdict, play, speed, slider, clock, plot, legend, bars].forEach((e) => panel.appendChild(e));

let current = 0;
let frame = 0;
let desiredLine = null;
let actualLine = null;
const marker = new THREE.Mesh(new THREE.SphereGeometry(size * 0.01, 12, 8), new THREE.MeshBasicMaterial({ color: '#d62728' }));
scene.add(marker);

function chooseRun(i) {
    // The same time in the run chosen (its frames may be other instants).
    const t = runs[current].t[frame] || 0;
    current = i;
    const r = runs[i];
    [desiredLine, actualLine].forEach((l) => l && scene.remove(l));
    desiredLine = line(r.desired, '#f4a3a3');
    actualLine = line(r.p, '#1f4e9c');
    scene.add(desiredLine, actualLine);
    verdict.textContent = `verdict: ${r.verdict}${r.warnings && r.warnings.length ? ` (${r.warnings[0]})` : ''}`;
    slider.max = String(r.t.length - 1);
    const k = r.t.findIndex((s) => s >= t - 1e-12);
    setFrame(k < 0 ? r.t.length - 1 : k);
}

function setFrame(k) {
    const r = runs[current];
    frame = Math.max(0, Math.min(r.t.length - 1, k | 0));
    slider.value = String(frame);
    const finite = (v) => Array.isArray(v) && v.every(Number.isFinite);
    if (finite(r.q[frame]) && finite(r.p[frame])) robot.set(r.q[frame], r.p[frame], r.R ? r.R[frame] : null);
    if (finite(r.desired[frame])) marker.position.set(...r.desired[frame]);
    placeObstacles(obstacles, r.t[frame]);
    clock.textContent = `t = ${shown(r.t[frame], (v) => v.toFixed(3))} s   error = ${shown(r.error[frame], (v) => v.toExponential(2))} m`;
    drawBars(r.q[frame]);
    drawPlot();
}

/** Each input's position within its limits: red within 2 % of a limit,
 *  orange within 10 %. */
function drawBars(q) {
    bars.replaceChildren();
    const lo = data.robot.lower || [];
    const hi = data.robot.upper || [];
    const names = data.robot.joints || q.map((_, i) => `leg ${i + 1}`);
    q.forEach((v, i) => {
        const row = el('div', '', 'bar');
        row.appendChild(el('span', names[i], 'name'));
        const track = el('span', '', 'track');
        const fill = el('span', '', 'fill');
        const a = lo[i];
        const b = hi[i];
        if (a !== null && a !== undefined && b !== null && b !== undefined && b > a) {
            const f = (v - a) / (b - a);
            const near = Math.min(f, 1 - f);
            fill.style.left = `${Math.max(0, Math.min(1, f)) * 100}%`;
            fill.style.background = near < 0.02 ? '#d62728' : near < 0.1 ? '#ff7f0e' : '#2ca02c';
        } else {
            fill.style.left = '50%';
            fill.style.background = '#9a9a9a';
        }
        track.appendChild(fill);
        row.appendChild(track);
        row.appendChild(el('span', shown(v, (x) => x.toFixed(3)), 'value'));
        bars.appendChild(row);
    });
}

/** Every run's error against time (log scale), the chosen run bold, a
 *  cursor at the frame's time. */
function drawPlot() {
    const c = plot.getContext('2d');
    const W = plot.width, H = plot.height, L = 48, B = 22;
    c.clearRect(0, 0, W, H);
    const all = runs.flatMap((r) => r.error.filter((e) => Number.isFinite(e) && e > 0));
    const lo = Math.floor(Math.log10(Math.min(...all, 1e-3)));
    const hi = Math.ceil(Math.log10(Math.max(...all, 1e-12)));
    const T = Math.max(...runs.map((r) => r.t[r.t.length - 1]), 1e-9);
    const x = (t) => L + (W - L - 6) * t / T;
    const y = (e) => (H - B) - (H - B - 6) * (Math.log10(Math.max(e, 10 ** lo)) - lo) / Math.max(hi - lo, 1);
    c.strokeStyle = '#ccc';
    c.fillStyle = '#333';
    c.font = '10px sans-serif';
    const every = Math.max(1, Math.ceil((hi - lo) / 12));
    for (let d = lo; d <= hi; d += every) {
        c.beginPath(); c.moveTo(L, y(10 ** d)); c.lineTo(W, y(10 ** d)); c.stroke();
        c.fillText(`1e${d}`, 4, y(10 ** d) + 3);
    }
    c.fillText('t (s)', W - 30, H - 6);
    c.fillText(`${T.toFixed(1)}`, W - 30, H - 14);
    runs.forEach((r, i) => {
        c.strokeStyle = color(i);
        c.lineWidth = i === current ? 2 : 0.8;
        c.beginPath();
        let up = false;
        r.t.forEach((t, k) => {
            const e = r.error[k];
            if (!Number.isFinite(e)) { up = false; return; }
            if (up) c.lineTo(x(t), y(e)); else c.moveTo(x(t), y(e));
            up = true;
        });
        c.stroke();
    });
    const t = runs[current].t[frame];
    c.strokeStyle = '#000';
    c.lineWidth = 1;
    c.beginPath(); c.moveTo(x(t), 0); c.lineTo(x(t), H - B); c.stroke();
}

plot.addEventListener('click', (ev) => {
    const r = runs[current];
    const T = Math.max(...runs.map((s) => s.t[s.t.length - 1]));
    const t = (ev.offsetX - 48) / (plot.width - 54) * T;
    let k = r.t.findIndex((s) => s >= t);
    setFrame(k < 0 ? r.t.length - 1 : k);
    playTime = r.t[frame];
});
select.addEventListener('change', () => chooseRun(Number(select.value)));
slider.addEventListener('input', () => { setFrame(Number(slider.value)); playTime = runs[current].t[frame]; });
let playing = false;
let last = 0;
let playTime = 0;
play.addEventListener('click', () => {
    playing = !playing;
    play.textContent = playing ? 'pause' : 'play';
    last = performance.now();
    const r = runs[current];
    // From the start again once at the end.
    playTime = frame >= r.t.length - 1 ? r.t[0] : r.t[frame];
});

function resize() {
    const w = view.clientWidth, h = view.clientHeight;
    renderer.setSize(w, h, false);
    renderer.domElement.style.width = `${w}px`;
    renderer.domElement.style.height = `${h}px`;
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);

function animate(now) {
    if (playing) {
        // The play time runs on its own; the frame is the last one before it.
        const r = runs[current];
        playTime += (now - last) / 1000 * Number(speed.value);
        last = now;
        let k = frame;
        while (k < r.t.length - 1 && r.t[k + 1] <= playTime) k++;
        if (k === r.t.length - 1) { playing = false; play.textContent = 'play'; }
        if (k !== frame) setFrame(k);
    }
    controls.update();
    renderer.render(scene, camera);
    requestAnimationFrame(animate);
}

const center = extent.getCenter(new THREE.Vector3());
controls.target.copy(center);
camera.position.copy(center).add(new THREE.Vector3(0.9, -1.2, 0.6).multiplyScalar(size));
// Near and far planes on the scene's scale: a 5 mm arm and a 5 km one.
camera.near = size * 1e-3;
camera.far = size * 100;
camera.updateProjectionMatrix();
resize();
chooseRun(0);
renderer.render(scene, camera);
requestAnimationFrame(animate);

// For tests and scripts: the drawn tip in the base frame at any frame.
window.zdReplay = {
    runs: runs.length,
    frames: (i) => runs[i].t.length,
    show(i, k) { if (i !== current) { select.value = String(i); chooseRun(i); } setFrame(k); renderer.render(scene, camera); return robot.tip(); },
    legs: robot.legs ? () => robot.legs() : undefined,
    meshes: () => ({ ...meshCount }),
    ready: true,
};
