// vkshade explore: the page. Plain JavaScript, no library, nothing fetched but this server's API.
//
// The page keeps the scene as a document with the keys of the TOML file (`doc`), edits it as the
// controls move, and sends all of it with every request; the server merges it into the start
// scene and validates it as a scene file. Each image view has at most one request in flight and
// remembers only the newest wanted one: the last request wins and no queue builds up.
"use strict";

const DEBOUNCE_MS = 15;
const $ = (id) => document.getElementById(id);

// What tests (and curious people) can read: window.explore.
const explore = {
  renders: 0,        // images shown
  probes: 0,         // probes shown
  compiles: 0,       // compile answers shown
  grades: 0,         // grade answers shown
  lastError: null,   // the last error shown, or null
  lastProbe: null,   // the last probe's JSON
  lastDiagnostics: [],
  lastGrade: null,
  timings: [],       // per image: {frame_ms (server), round_trip_ms, input_to_image_ms}
  doc: null,
  inputs: 0,         // changes of the scene (each slider step)
  sent: 0,           // render requests sent
  inFlight: 0,       // render requests being answered now
  maxInFlight: {},   // per view: the most requests it ever had in flight at once
  shown: {},         // per view ("left", "right"): the request body of the image it shows
  images: {},        // per view: the PNG it shows, as a Blob
  splitAt: 0.5,
  scene: null,       // the scene of the scene folders the page shows (?scene=NAME), or null
  tips: [],          // the notes' tips the shown scene does not follow (X-Scene-Tips)
  orbits: 0,         // camera drags that moved the view
  camera: null,      // {yaw, pitch, distance} of the orbit
};
window.explore = explore;

let start = null;      // GET /api/scene
let doc = null;        // the scene document being edited
let objectIndex = 0;   // the object whose material and mesh the controls edit
let probePixel = null; // [x, y] of the probed pixel, or null
let probeSide = "left";
let splitAt = 0.5;     // where the divider is, as a share of the width

// ---- small helpers -----------------------------------------------------------------------

// The course page (and its section) that explains each term the probe shows.
const DOCS = {
  vectors: ["phong-model.md", "The vectors"],
  diffuse: ["phong-model.md", "Diffuse: k_d I_l (N·L)"],
  specular: ["phong-model.md", "Specular: k_s I_l (R·V)^n"],
  ambient: ["phong-model.md", "Ambient: k_a I_a"],
  emission: ["phong-model.md", "Emission and attenuation"],
  sum: ["phong-model.md", "Many lights: the sum over l"],
  cosine: ["specular.md", "Phong's R·V and Blinn's N·H"],
  shininess: ["specular.md", "The shininess n"],
  radial: ["lights.md", "Radial attenuation: 1 / (c + l·d + q·d²)"],
  angular: ["lights.md", "Angular attenuation: the spot's cone"],
  tips: ["parameters.md", "The tips as warnings"],
  flat: ["flat-vs-smooth.md", "Flat shading"],
  gouraud: ["gouraud-vs-phong.md", "Gouraud: the Phong model at the vertices"],
  phong: ["gouraud-vs-phong.md", "Phong: the Phong model at each fragment"],
  toon: ["toon.md", "Two tones and a highlight"],
  normals: ["vertex-normals.md", null],
};
window.explore.DOCS = DOCS;

// A heading's anchor as GitHub and most Markdown viewers make it.
function slug(heading) {
  return heading.toLowerCase().replace(/[^\p{L}\p{N} _-]/gu, "").replace(/ /g, "-");
}

// The address of the course page about `key` (a key of DOCS).
function docHref(key) {
  const [page, heading] = DOCS[key];
  const base = (start && start.docs) || "/docs/";
  return base + page + (heading ? "#" + slug(heading) : "");
}

function docLink(key, text) {
  const [page, heading] = DOCS[key];
  return el("a", { class: "doc", href: docHref(key), target: "_blank", rel: "noopener",
    title: `${page}${heading ? ": " + heading : ""}` }, text);
}

const clone = (v) => JSON.parse(JSON.stringify(v));

function el(tag, props, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props || {})) {
    if (k === "class") e.className = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (k in e) e[k] = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function fmt(v, digits = 5) {
  if (v === null || v === undefined) return "–";
  if (typeof v === "string") return v;
  if (typeof v === "boolean") return v ? "yes" : "no";
  if (Array.isArray(v)) return v.map((x) => fmt(x, digits)).join(", ");
  if (v === 0) return "0";
  const a = Math.abs(v);
  if (a >= 1e-3 && a < 1e5) {
    const s = v.toPrecision(digits);
    return s.includes(".") ? s.replace(/0+$/, "").replace(/\.$/, "") : s;
  }
  return v.toExponential(Math.min(2, digits - 1));
}

function showError(message) {
  explore.lastError = message;
  const p = $("view-error");
  p.textContent = message;
  p.hidden = !message;
}

async function post(path, body) {
  const response = await fetch(path, {
    method: "POST",
    headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body),
  });
  return response;
}

async function errorOf(response) {
  try {
    const j = await response.json();
    return `${response.status}: ${j.error}`;
  } catch (_) {
    return `${response.status} ${response.statusText}`;
  }
}

// A value as a field shows it: six significant digits (0.09, not 0.09000000000000001).
const shown = (v) => String(Number(Number(v).toPrecision(6)));

// A number control: a slider and a field, kept together.
function numberControl({ label, id, value, min, max, step, onInput, title }) {
  const range = el("input", { type: "range", min, max, step, value, id: id || "" });
  const field = el("input", { type: "number", min, max, step, value: shown(value), id: id ? id + "-num" : "" });
  range.addEventListener("input", () => { field.value = range.value; onInput(Number(range.value)); });
  field.addEventListener("input", () => {
    if (field.value === "" || !Number.isFinite(Number(field.value))) return;
    range.value = field.value;
    onInput(Number(field.value));
  });
  const row = el("div", { class: "row", title: title || "" }, el("span", { class: "label" }, label), range, field);
  return row;
}

// Three number controls in a grid: an RGB colour or an xyz vector.
function vectorControl({ label, id, value, min, max, step, onInput, names }) {
  const v = value.slice();
  const grid = el("div", { class: "rgb" }, el("span", { class: "label" }, label));
  (names || ["r", "g", "b"]).forEach((name, i) => {
    const range = el("input", { type: "range", min, max, step, value: v[i], id: `${id}-${name}`, title: `${label} ${name}` });
    const field = el("input", { type: "number", min, max, step, value: shown(v[i]), id: `${id}-${name}-num`, "aria-label": `${label} ${name}` });
    const update = (x) => { v[i] = x; onInput(v.slice()); };
    range.addEventListener("input", () => { field.value = range.value; update(Number(range.value)); });
    field.addEventListener("input", () => {
      if (field.value === "" || !Number.isFinite(Number(field.value))) return;
      range.value = field.value;
      update(Number(field.value));
    });
    grid.append(el("div", { class: "channel" }, range, field));
  });
  return grid;
}

function selectControl(label, id, options, value, onChange) {
  const select = el("select", { id });
  for (const [v, text] of options) select.append(el("option", { value: v }, text));
  select.value = value;
  select.addEventListener("change", () => onChange(select.value));
  return el("div", { class: "row" }, el("label", { htmlFor: id }, label), select);
}

// ---- the document ------------------------------------------------------------------------

function objects() {
  if (!Array.isArray(doc.objects)) doc.objects = [];
  return doc.objects;
}

function currentObject() {
  return objects()[objectIndex];
}

// The material (in doc.materials) the current object uses; made when it has none.
function currentMaterial(create) {
  const object = currentObject();
  if (!object) return null;
  doc.materials = doc.materials || {};
  let name = object.material;
  if (!name && create) {
    name = `explore_${objectIndex + 1}`;
    const m = start.resolved.objects[objectIndex].material;
    doc.materials[name] = { ka: m.ka, kd: m.kd, ks: m.ks, shininess: m.shininess };
    object.material = name;
  }
  return name ? { name, material: doc.materials[name] } : null;
}

function resolvedMaterial() {
  const r = start.resolved.objects[objectIndex];
  return r ? r.material : null;
}

// The document a view renders: the edited one, with every object's method set for a split half.
function viewDocument(side) {
  const d = clone(doc);
  if ($("split").checked) {
    const method = $(side === "left" ? "split-left" : "split-right").value;
    for (const o of d.objects || []) o.shading = method;
  }
  return d;
}

function shaderRequest() {
  if (!$("use-shader").checked) return null;
  const s = {};
  if (editor.use.frag) s.frag = editor.sources.frag;
  if (editor.use.vert) s.vert = editor.sources.vert;
  if (!s.frag && !s.vert) return null;
  s.pipeline = $("pipeline").value;
  return s;
}

function requestBody(side) {
  const body = viewDocument(side);
  if (explore.scene) body.scene = explore.scene;
  const aov = $("aov").value;
  if (aov !== "color") body.aov = aov;
  const shader = shaderRequest();
  if (shader) body.shader = shader;
  return body;
}

// ---- rendering: one request in flight per view, the newest wins ---------------------------

function makeView(side, img) {
  return { side, img, busy: false, pending: null, url: null };
}
const views = {};

let debounce = null;
let firstInput = null; // when the oldest change not yet on screen happened

function changed() {
  explore.doc = doc;
  explore.inputs += 1;
  if (firstInput === null) firstInput = performance.now();
  clearTimeout(debounce);
  debounce = setTimeout(renderAll, DEBOUNCE_MS);
}

function renderAll() {
  const input = firstInput ?? performance.now();
  firstInput = null;
  const sides = $("split").checked ? ["left", "right"] : ["left"];
  for (const side of sides) {
    const view = views[side];
    view.pending = { body: requestBody(side), input };
    if (!view.busy) pump(view);
  }
  if (probePixel) requestProbe();
}

async function pump(view) {
  view.busy = true;
  try {
    while (view.pending) {
      const job = view.pending;
      view.pending = null;
      const sent = performance.now();
      let response;
      explore.sent += 1;
      view.inFlight = (view.inFlight || 0) + 1;
      explore.maxInFlight[view.side] = Math.max(explore.maxInFlight[view.side] || 0, view.inFlight);
      try {
        response = await post("/api/render", job.body);
      } catch (e) {
        showError(`the server does not answer (${e.message}): is vkshade explore still running?`);
        continue;
      } finally {
        view.inFlight -= 1;
      }
      if (!response.ok) {
        showError(await errorOf(response));
        continue;
      }
      const frameMs = Number(response.headers.get("X-Frame-Time-Ms"));
      if (view.side === "left") {
        try { showTips(JSON.parse(response.headers.get("X-Scene-Tips") || "[]")); } catch (_) { showTips([]); }
      }
      const blob = await response.blob();
      const url = URL.createObjectURL(blob);
      await new Promise((resolve) => {
        view.img.onload = resolve;
        view.img.onerror = resolve;
        view.img.src = url;
      });
      if (view.url) URL.revokeObjectURL(view.url);
      view.url = url;
      explore.shown[view.side] = job.body;
      explore.images[view.side] = blob;
      const now = performance.now();
      const timing = {
        side: view.side,
        frame_ms: frameMs,
        round_trip_ms: now - sent,
        input_to_image_ms: now - job.input,
      };
      explore.timings.push(timing);
      if (explore.timings.length > 200) explore.timings.shift();
      explore.renders += 1;
      showError(null);
      $("status").textContent =
        `frame ${frameMs.toFixed(1)} ms on the server · ${timing.round_trip_ms.toFixed(0)} ms round trip · ` +
        `${timing.input_to_image_ms.toFixed(0)} ms from the change to the image`;
      layoutSplit();
    }
  } finally {
    view.busy = false;
  }
}

// ---- the split view ------------------------------------------------------------------------

function layoutSplit() {
  const on = $("split").checked;
  const right = $("image-right");
  right.hidden = !on;
  $("divider").hidden = !on;
  $("split-labels").hidden = !on;
  if (!on) return;
  explore.splitAt = splitAt;
  const width = $("image-left").clientWidth;
  const x = Math.round(splitAt * width);
  right.style.clipPath = `inset(0 0 0 ${x}px)`;
  $("divider").style.left = `${x}px`;
  $("label-left").textContent = $("split-left").selectedOptions[0]?.textContent || "";
  $("label-right").textContent = $("split-right").selectedOptions[0]?.textContent || "";
}

function setupDivider() {
  const divider = $("divider");
  let dragging = false;
  divider.addEventListener("pointerdown", (e) => {
    dragging = true;
    divider.setPointerCapture(e.pointerId);
    e.preventDefault();
  });
  divider.addEventListener("pointermove", (e) => {
    if (!dragging) return;
    const box = $("image-left").getBoundingClientRect();
    splitAt = Math.min(1, Math.max(0, (e.clientX - box.left) / box.width));
    layoutSplit();
  });
  divider.addEventListener("pointerup", () => { dragging = false; });
  window.addEventListener("resize", () => { layoutSplit(); alignGutter(); });
}

// ---- the pixel probe ----------------------------------------------------------------------

const probeView = { busy: false, pending: null };

function requestProbe() {
  if (!probePixel) return;
  const body = requestBody(probeSide);
  delete body.aov;
  body.x = probePixel[0];
  body.y = probePixel[1];
  probeView.pending = body;
  if (!probeView.busy) pumpProbe();
}

async function pumpProbe() {
  probeView.busy = true;
  try {
    while (probeView.pending) {
      const body = probeView.pending;
      probeView.pending = null;
      let response;
      try {
        response = await post("/api/probe", body);
      } catch (e) {
        showError(`the server does not answer (${e.message})`);
        continue;
      }
      if (!response.ok) {
        showError(await errorOf(response));
        continue;
      }
      const probe = await response.json();
      explore.lastProbe = probe;
      explore.probes += 1;
      showProbe(probe, probeSide);
    }
  } finally {
    probeView.busy = false;
  }
}

function onImageClick(e) {
  const img = $("image-left");
  const box = img.getBoundingClientRect();
  const fx = (e.clientX - box.left) / box.width;
  const fy = (e.clientY - box.top) / box.height;
  if (fx < 0 || fx >= 1 || fy < 0 || fy >= 1) return;
  const x = Math.floor(fx * img.naturalWidth);
  const y = Math.floor(fy * img.naturalHeight);
  probeSide = $("split").checked && fx >= splitAt ? "right" : "left";
  probePixel = [x, y];
  const marker = $("marker");
  marker.hidden = false;
  marker.style.left = `${((x + 0.5) / img.naturalWidth) * box.width}px`;
  marker.style.top = `${((y + 0.5) / img.naturalHeight) * box.height}px`;
  requestProbe();
}

function cell(v, cls) {
  return el("td", { class: cls || "" }, fmt(v));
}

function row(label, ...values) {
  const r = el("tr", {}, el("th", {}, label));  // label: text, or a link to its course page
  for (const v of values) r.append(v instanceof Node ? v : cell(v));
  return r;
}

function diffCell(d) {
  if (!d) return cell(null);
  const worst = Math.max(...d.map(Math.abs));
  return el("td", { class: worst > 1e-4 ? "off" : "good" }, fmt(d, 2));
}

function table(caption, head, rows) {
  const t = el("table", {}, el("caption", {}, caption));
  if (head) t.append(el("tr", {}, ...head.map((h) => el("th", {}, h))));
  for (const r of rows) t.append(r);
  return t;
}

function showProbe(p, side) {
  $("probe").hidden = false;
  $("probe-where").textContent = `(${p.x}, ${p.y})${$("split").checked ? `, ${side} half` : ""}`;
  const body = $("probe-body");
  body.replaceChildren();
  if (!p.covered) {
    body.append(el("p", {}, `GPU colour ${fmt(p.gpu.color)}`), ...p.notes.map((n) => el("p", { class: "note" }, n)));
    return;
  }
  const shading = DOCS[p.object.shading] ? docLink(p.object.shading, p.object.shading) : p.object.shading;
  body.append(el("p", {}, `${p.object.name} · `, shading, " · ", docLink("shininess", `n = ${fmt(p.material.shininess)}`),
    " · ", docLink("cosine", `${p.material.specular} specular`)));
  body.append(table("The surface point (view space)", null, [
    row(docLink("vectors", "P"), fmt(p.P)),
    row(docLink("normals", "N"), fmt(p.N)),
    row(docLink("vectors", "V = −P/|P|"), fmt(p.V)),
  ]));
  // One column per light.
  const cosines = p.lights.map((l) => (l.r_dot_v !== undefined
    ? { vector: "R", v: l.R, name: "R·V", c: l.r_dot_v }
    : { vector: "H", v: l.H, name: "N·H", c: l.n_dot_h }));
  const perLight = (label, f, key) => row(key ? docLink(key, label) : label, ...p.lights.map((l, i) => cell(f(l, cosines[i]))));
  const specularName = cosines.every((c) => c.name === cosines[0]?.name) ? cosines[0]?.name || "R·V" : "R·V | N·H";
  const head = ["", ...p.lights.map((l) => `light ${l.index + 1}: ${l.kind}${l.lit ? "" : " (faces away: adds nothing)"}`)];
  if (p.lights.length) {
    body.append(table("Each light", head, [
      perLight("L", (l) => fmt(l.L), "vectors"),
      perLight(cosines.every((c) => c.vector === "R") ? "R" : "R | H", (l, c) => fmt(c.v), "cosine"),
      perLight("N·L", (l) => l.n_dot_l, "diffuse"),
      perLight(specularName, (l, c) => c.c, "cosine"),
      perLight("d", (l) => (l.distance !== undefined ? l.distance : "–"), "radial"),
      perLight("f_rad", (l) => l.f_rad, "radial"),
      perLight("f_ang", (l) => l.f_ang, "angular"),
      perLight("k_d I_l (N·L)", (l) => fmt(l.kd_il_n_dot_l), "diffuse"),
      perLight(`k_s I_l (${specularName})^n`, (l) => fmt(l.ks_il_cos_n), "specular"),
      perLight("f_rad f_ang (…)", (l) => fmt(l.contribution), "sum"),
    ]));
  }
  const gpu = p.gpu;
  const terms = [
    ["I_emit", "emission"],
    ["k_a I_a", "ambient"],
    ["Σ diffuse", "diffuse"],
    ["Σ specular", "specular"],
  ].map(([label, key]) => row(docLink(key, label), fmt(p.reference[key], 4), fmt(gpu[key], 4), diffCell(p.difference[key])));
  const sum = row(docLink("sum", "I (sum)"), fmt(p.reference.sum, 4), fmt(gpu.color, 4), diffCell(p.difference.color));
  sum.className = "sum";
  body.append(table("The equation: f64 reference and GPU", ["term", "reference (f64)", "GPU", "GPU − reference"], [...terms, sum]));
  if (p.toon) {
    body.append(table("Toon shading", null, [
      row(docLink("toon", "diffuse amount"), p.toon.diffuse_amount),
      row(docLink("toon", "highlight amount"), p.toon.highlight_amount),
      row(docLink("toon", "thresholds"), fmt([p.toon.threshold, p.toon.highlight_threshold])),
      row(docLink("toon", "tone"), p.toon.tone),
    ]));
  }
  for (const n of p.notes) body.append(el("p", { class: "note" }, n));
}

// ---- the controls -------------------------------------------------------------------------

const METHODS = [
  ["flat", "flat"],
  ["gouraud", "Gouraud"],
  ["phong", "Phong"],
  ["toon", "toon"],
  ["vertex-colors", "vertex colors"],
];

function buildShadingControls() {
  const objectSelect = $("object");
  objectSelect.replaceChildren(...objects().map((o, i) => el("option", { value: i }, o.name || `object ${i + 1}`)));
  $("object-row").hidden = objects().length < 2;
  objectSelect.value = objectIndex;
  const object = currentObject();
  const shadings = new Set(objects().map((o) => o.shading || "phong"));
  $("method").value = shadings.size === 1 ? [...shadings][0] : "";
  $("outline").checked = !!(object && object.outline);
  const width = object && object.outline && object.outline.width_px !== undefined ? object.outline.width_px : 2;
  $("outline-width").value = width;
  $("outline-width-value").textContent = `${width} px`;
  $("normals").value = (object && object.normals) || "file";
  $("msaa").value = String((doc.image && doc.image.msaa) || 1);
}

function buildMaterialControls() {
  const box = $("material");
  box.replaceChildren();
  const r = resolvedMaterial();
  if (!r) return;
  const named = currentMaterial(false);
  const m = named ? { ...r, ...pick(named.material, ["ka", "kd", "ks", "emission", "shininess", "specular"]) } : r;
  $("material-name").textContent = named ? `(${named.name})` : "(the default grey plastic)";
  const note = $("material-note");
  note.hidden = !start.resolved.objects[objectIndex].file_materials;
  note.textContent = "This object has its OBJ file's materials; editing here replaces them with one.";
  const set = (key) => (value) => {
    currentMaterial(true).material[key] = value;
    changed();
  };
  box.append(
    vectorControl({ label: "k_a", id: "ka", value: m.ka, min: 0, max: 1, step: 0.01, onInput: set("ka") }),
    vectorControl({ label: "k_d", id: "kd", value: m.kd, min: 0, max: 1, step: 0.01, onInput: set("kd") }),
    vectorControl({ label: "k_s", id: "ks", value: m.ks, min: 0, max: 1, step: 0.01, onInput: set("ks") }),
    vectorControl({ label: "I_emit", id: "emission", value: m.emission, min: 0, max: 1, step: 0.01, onInput: set("emission") }),
    numberControl({ label: "n", id: "shininess", value: m.shininess, min: 0, max: 256, step: 1, onInput: set("shininess"), title: "shininess n of (R·V)^n" }),
    selectControl("specular", "specular", [["phong", "Phong (R·V)"], ["blinn", "Blinn (N·H)"]], m.specular, set("specular")),
  );
  buildToonControls();
  showTips(explore.tips);
}

// ---- toon shading: its tones and thresholds ----------------------------------------------

function isToon() {
  const object = currentObject();
  if (!object) return false;
  return (object.shading || start.resolved.objects[objectIndex]?.shading) === "toon";
}

function buildToonControls() {
  const box = $("toon-controls");
  box.replaceChildren();
  $("toon").hidden = !isToon();
  if (!isToon()) return;
  $("toon-doc").href = docHref("toon");
  const r = start.resolved.objects[objectIndex].toon;
  const named = currentMaterial(false);
  const m = (named && named.material) || {};
  const colors = m.toon_colors ? clone(m.toon_colors) : [r.dark, r.light];
  const set = (key) => (value) => { currentMaterial(true).material[key] = value; changed(); };
  const setTone = (i) => (value) => {
    colors[i] = value;
    currentMaterial(true).material.toon_colors = clone(colors);
    changed();
  };
  box.append(
    vectorControl({ label: "dark", id: "toon-dark", value: colors[0], min: 0, max: 1, step: 0.01, onInput: setTone(0) }),
    vectorControl({ label: "light", id: "toon-light", value: colors[1], min: 0, max: 1, step: 0.01, onInput: setTone(1) }),
    numberControl({ label: "N·L step", id: "toon-threshold", value: m.toon_threshold ?? r.threshold, min: 0, max: 1, step: 0.01,
      onInput: set("toon_threshold"), title: "the diffuse amount (N·L times the light's luminance) above which the light tone is used" }),
    vectorControl({ label: "highlight", id: "toon-highlight", value: m.highlight_color || r.highlight, min: 0, max: 1, step: 0.01, onInput: set("highlight_color") }),
    numberControl({ label: "highlight step", id: "toon-highlight-threshold", value: m.highlight_threshold ?? r.highlight_threshold, min: 0, max: 1, step: 0.01,
      onInput: set("highlight_threshold"), title: "the highlight amount ((R·V)^n times the luminance) above which the highlight colour is used" }),
  );
}

// ---- the notes' parameter tips, beside the sliders they concern ---------------------------

// Which sliders a tip is about, by the words it starts with.
function tipControls(tip) {
  if (tip.startsWith("k_a + k_d + k_s")) return ["ka", "kd", "ks"];
  if (tip.startsWith("k_a")) return ["ka"];
  if (tip.startsWith("shininess")) return ["shininess"];
  return [];
}

function showTips(tips) {
  explore.tips = tips || [];
  const list = $("material-tips");
  if (!list || !start) return;
  const mine = explore.tips.filter((t) => t.objects.includes(objectIndex));
  for (const e of document.querySelectorAll("#material .tip-warn")) e.classList.remove("tip-warn");
  const items = [];
  for (const t of mine) {
    for (const tip of t.tips) {
      items.push(el("li", {}, tip, " ", docLink("tips", "(the tips)")));
      for (const id of tipControls(tip)) {
        const control = $(id) || $(`${id}-r`);
        const row = control && control.closest(".row, .rgb");
        if (row) row.classList.add("tip-warn");
      }
    }
  }
  list.replaceChildren(...items);
  list.hidden = items.length === 0;
}

// ---- the camera: orbit (drag the image) and distance --------------------------------------

const v3 = {
  sub: (a, b) => a.map((x, i) => x - b[i]),
  add: (a, b) => a.map((x, i) => x + b[i]),
  scale: (a, s) => a.map((x) => x * s),
  dot: (a, b) => a.reduce((s, x, i) => s + x * b[i], 0),
  cross: (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]],
  norm: (a) => { const l = Math.hypot(...a); return l > 0 ? a.map((x) => x / l) : a; },
};

const MAX_PITCH = (85 * Math.PI) / 180;
let orbit = null;        // the orbit's frame and angles, made from the scene's camera
let orbitDragged = false;

// The orbit of the document's camera: eye = target + distance · (cos p (cos y e1 + sin y e2) + sin p up).
function orbitFrame() {
  if (orbit) return orbit;
  const r = start.resolved.camera;
  const camera = doc.camera || {};
  const eye = camera.eye || r.eye;
  const target = camera.target || r.target;
  const up = v3.norm(camera.up || r.up);
  const offset = v3.sub(eye, target);
  const distance = Math.hypot(...offset) || 1;
  let flat = v3.sub(offset, v3.scale(up, v3.dot(offset, up)));
  if (Math.hypot(...flat) < 1e-9 * distance) flat = Math.abs(up[0]) < 0.9 ? v3.cross(up, [1, 0, 0]) : v3.cross(up, [0, 1, 0]);
  const e1 = v3.norm(flat);
  const e2 = v3.cross(up, e1);
  const pitch = Math.asin(Math.max(-1, Math.min(1, v3.dot(offset, up) / distance)));
  orbit = { target, up, e1, e2, yaw: 0, pitch, distance, start: distance };
  explore.camera = { yaw: 0, pitch, distance };
  return orbit;
}

function applyOrbit() {
  const o = orbitFrame();
  const c = Math.cos(o.pitch);
  const direction = v3.add(v3.add(v3.scale(o.e1, c * Math.cos(o.yaw)), v3.scale(o.e2, c * Math.sin(o.yaw))), v3.scale(o.up, Math.sin(o.pitch)));
  const eye = v3.add(o.target, v3.scale(direction, o.distance)).map((x) => Number(x.toPrecision(7)));
  doc.camera = { ...(doc.camera || {}), eye };
  explore.camera = { yaw: o.yaw, pitch: o.pitch, distance: o.distance };
  changed();
}

function buildCameraControls() {
  orbit = null;
  const o = orbitFrame();
  const step = Number((o.start / 100).toPrecision(2));
  $("camera").replaceChildren(numberControl({
    label: "distance", id: "distance", value: Number(o.distance.toPrecision(4)),
    min: Number((o.start * 0.2).toPrecision(2)), max: Number((o.start * 5).toPrecision(2)), step,
    title: "the eye's distance from the camera's target",
    onInput: (v) => { if (v > 0) { orbitFrame().distance = v; applyOrbit(); } },
  }));
}

function setupOrbit() {
  const viewport = $("viewport");
  let from = null;
  viewport.addEventListener("pointerdown", (e) => {
    if (e.button !== 0 || e.target === $("divider")) return;
    from = { x: e.clientX, y: e.clientY, moved: false };
    orbitDragged = false;
  });
  viewport.addEventListener("pointermove", (e) => {
    if (!from || !(e.buttons & 1)) return;
    const dx = e.clientX - from.x;
    const dy = e.clientY - from.y;
    if (!from.moved && Math.hypot(dx, dy) < 4) return;
    if (!from.moved) viewport.setPointerCapture(e.pointerId);
    from.moved = true;
    const o = orbitFrame();
    // A drag across the image's width turns the camera half way round.
    const radians = Math.PI / Math.max(1, $("image-left").clientWidth);
    o.yaw -= dx * radians;
    o.pitch = Math.max(-MAX_PITCH, Math.min(MAX_PITCH, o.pitch + dy * radians));
    from.x = e.clientX;
    from.y = e.clientY;
    applyOrbit();
  });
  const end = () => {
    if (from && from.moved) { orbitDragged = true; explore.orbits += 1; }
    from = null;
  };
  viewport.addEventListener("dragstart", (e) => e.preventDefault());
  viewport.addEventListener("pointerup", end);
  viewport.addEventListener("pointercancel", end);
  viewport.addEventListener("wheel", (e) => {
    e.preventDefault();
    const o = orbitFrame();
    o.distance = Math.max(o.start * 0.2, Math.min(o.start * 5, o.distance * Math.exp(e.deltaY * 0.001)));
    const field = $("distance-num");
    if (field) { field.value = Number(o.distance.toPrecision(4)); $("distance").value = field.value; }
    applyOrbit();
  }, { passive: false });
}

// ---- the view: background; the per-term images' legend ------------------------------------

function buildViewControls() {
  const value = (doc.image && doc.image.background) || start.resolved.image.background;
  $("background").replaceChildren(vectorControl({
    label: "colour", id: "background", value, min: 0, max: 1, step: 0.01,
    onInput: (v) => { doc.image = { ...(doc.image || {}), background: v }; changed(); },
  }));
  showLegend();
}

const rgbCss = (c) => `rgb(${c.map((v) => Math.round(v)).join(", ")})`;

// (Styles set through the CSSOM: the page's content security policy forbids style attributes.)
function gradient(stops, left, right) {
  const bar = el("span", { class: "bar" });
  bar.style.background = `linear-gradient(to right, ${stops.join(", ")})`;
  return el("div", { class: "legend-bar" }, el("span", {}, left), bar, el("span", {}, right));
}

function swatch(color, text) {
  const box = el("span", { class: "swatch" });
  box.style.background = color;
  return el("span", { class: "swatch-item" }, box, text);
}

function showLegend() {
  const aov = $("aov").value;
  const box = $("legend");
  box.hidden = aov === "color";
  if (aov === "color") { box.replaceChildren(); return; }
  const items = [];
  const none = swatch("repeating-conic-gradient(#22252c 0% 25%, #1b1d22 0% 50%) 50% / 8px 8px", "no object (checkerboard)");
  if (["emission", "ambient", "diffuse", "specular"].includes(aov)) {
    items.push(el("div", {}, "The term's value as the colour image shows light: linear, sRGB-encoded, clipped at 1."),
      gradient(["#000", "#fff"], "0", "≥ 1 (per channel)"));
  } else if (aov === "normal") {
    items.push(el("div", {}, "The view-space normal N as a colour: (r, g, b) = 0.5 + 0.5 · (x, y, z)."),
      el("div", { class: "swatches" },
        swatch("rgb(255, 128, 128)", "+x (right)"), swatch("rgb(0, 128, 128)", "−x"),
        swatch("rgb(128, 255, 128)", "+y (up)"), swatch("rgb(128, 0, 128)", "−y"),
        swatch("rgb(128, 128, 255)", "+z (toward the camera)")));
  } else if (aov === "position") {
    items.push(el("div", {}, "The view-space position P as a colour: 0.5 + 0.5 · P / (its largest coordinate), r = x, g = y, b = z; the camera looks along −z."),
      gradient(["rgb(0, 0, 0)", "rgb(128, 128, 128)", "rgb(255, 255, 255)"], "−max", "+max"));
  } else if (aov === "n_dot_l" || aov === "r_dot_v") {
    const name = aov === "n_dot_l" ? "N·L" : "R·V";
    items.push(el("div", {}, `${name} of the first light: grey where positive, blue where negative (the side it does not light).`),
      gradient(["rgb(0, 0, 255)", "rgb(0, 0, 0)", "rgb(255, 255, 255)"], "−1", "0 … 1"));
  } else if (aov === "object_id") {
    items.push(el("div", {}, "Each object in its own colour:"),
      el("div", { class: "swatches" }, ...objects().map((o, i) => {
        const c = start.object_palette[i % start.object_palette.length];
        const item = swatch(rgbCss(c), o.name || start.resolved.objects[i]?.name || `object ${i + 1}`);
        item.dataset.object = i;
        return item;
      })));
  }
  items.push(el("div", { class: "swatches" }, none));
  box.replaceChildren(...items);
}


function pick(object, keys) {
  const out = {};
  for (const k of keys) if (object && object[k] !== undefined) out[k] = object[k];
  return out;
}

function buildAmbientControls() {
  const value = (doc.ambient && doc.ambient.intensity) || start.resolved.ambient;
  $("ambient").replaceChildren(vectorControl({
    label: "I_a", id: "ambient", value, min: 0, max: 1, step: 0.01,
    onInput: (v) => { doc.ambient = { ...(doc.ambient || {}), intensity: v }; changed(); },
  }));
}

// A light as the page edits it: every field, whatever the kind.
function lightModel(fileLight, resolved) {
  const r = resolved || { kind: "point", position: [2, 2, 3], direction: [0, 0, -1], intensity: [1, 1, 1],
    attenuation: [1, 0, 0], cutoff_deg: 30, inner_deg: 30, exponent: 0 };
  return {
    kind: fileLight.kind || r.kind,
    position: fileLight.position || r.position,
    direction: fileLight.direction || r.direction,
    intensity: fileLight.intensity || r.intensity,
    attenuation: fileLight.attenuation || r.attenuation,
    cutoff_deg: fileLight.cutoff_deg ?? r.cutoff_deg,
    inner_deg: fileLight.inner_deg ?? r.inner_deg,
    exponent: fileLight.exponent ?? r.exponent,
  };
}

// The keys a light of its kind has in a scene file.
function lightDocument(m) {
  const out = { kind: m.kind, intensity: m.intensity };
  if (m.kind !== "directional") {
    out.position = m.position;
    out.attenuation = m.attenuation;
  }
  if (m.kind !== "point") out.direction = m.direction;
  if (m.kind === "spot") {
    out.cutoff_deg = m.cutoff_deg;
    out.inner_deg = Math.min(m.inner_deg, m.cutoff_deg);
    out.exponent = m.exponent;
  }
  return out;
}

let lightModels = [];

function buildLightControls() {
  const box = $("lights");
  box.replaceChildren();
  const write = () => { doc.lights = lightModels.map(lightDocument); changed(); };
  lightModels.forEach((m, i) => {
    const card = el("div", { class: "light" });
    const remove = el("button", { type: "button", title: "remove this light", onclick: () => {
      lightModels.splice(i, 1);
      write();
      buildLightControls();
    } }, "remove");
    card.append(el("h3", {}, `Light ${i + 1}`, remove));
    card.append(selectControl("kind", `light${i}-kind`, [["directional", "directional"], ["point", "point"], ["spot", "spot"]], m.kind, (v) => {
      m.kind = v;
      write();
      buildLightControls();
    }));
    const set = (key) => (v) => { m[key] = v; write(); };
    if (m.kind !== "directional") {
      card.append(vectorControl({ label: "position", id: `light${i}-position`, value: m.position, min: -10, max: 10, step: 0.1, names: ["x", "y", "z"], onInput: set("position") }));
    }
    if (m.kind !== "point") {
      card.append(vectorControl({ label: "direction", id: `light${i}-direction`, value: m.direction, min: -1, max: 1, step: 0.05, names: ["x", "y", "z"], onInput: set("direction") }));
    }
    card.append(vectorControl({ label: "I_l", id: `light${i}-intensity`, value: m.intensity, min: 0, max: 4, step: 0.01, onInput: set("intensity") }));
    if (m.kind !== "directional") {
      card.append(vectorControl({ label: "c, l, q", id: `light${i}-attenuation`, value: m.attenuation, min: 0, max: 2, step: 0.01, names: ["c", "l", "q"], onInput: set("attenuation") }));
    }
    if (m.kind === "spot") {
      card.append(
        numberControl({ label: "cutoff °", id: `light${i}-cutoff`, value: m.cutoff_deg, min: 0, max: 90, step: 0.5, onInput: set("cutoff_deg") }),
        numberControl({ label: "inner °", id: `light${i}-inner`, value: m.inner_deg, min: 0, max: 90, step: 0.5, onInput: set("inner_deg") }),
        numberControl({ label: "exponent", id: `light${i}-exponent`, value: m.exponent, min: 0, max: 64, step: 0.5, onInput: set("exponent") }),
      );
    }
    box.append(card);
  });
  $("add-light").disabled = lightModels.length >= 16;
}

const MESHES = {
  sphere: { segments: 64 },
  torus: { major: 1.0, minor: 0.3, segments: 48, sides: 24 },
  icosphere: { subdivisions: 3 },
  cube: { size: 1.4 },
  plane: { size: 2.0 },
};

function meshKind(mesh) {
  if (!mesh) return "sphere";
  if (mesh.obj !== undefined) return `obj:${mesh.obj}`;
  return Object.keys(mesh)[0];
}

function buildMeshControls() {
  const object = currentObject();
  const select = $("mesh-kind");
  const options = [["sphere", "UV sphere"], ["icosphere", "icosphere"], ["torus", "torus"], ["cube", "cube"], ["plane", "plane"]];
  for (const obj of start.obj_meshes) options.push([`obj:${obj}`, `the scene's ${obj}`]);
  select.replaceChildren(...options.map(([v, t]) => el("option", { value: v }, t)));
  const box = $("mesh");
  box.replaceChildren();
  if (!object) return;
  const kind = meshKind(object.mesh);
  select.value = kind;
  if (kind.startsWith("obj:")) return;
  const params = object.mesh[kind] || {};
  const set = (key) => (v) => {
    object.mesh = { [kind]: { ...(object.mesh[kind] || {}), [key]: v } };
    if (kind === "sphere" && key === "segments") delete object.mesh.sphere.rings;
    changed();
  };
  const value = (key, fallback) => (params[key] !== undefined ? params[key] : fallback);
  if (kind === "sphere") {
    box.append(numberControl({ label: "segments", id: "segments", value: value("segments", 64), min: 3, max: 256, step: 1, onInput: set("segments"), title: "S: the sphere has S segments and S/2 rings" }));
  } else if (kind === "icosphere") {
    box.append(numberControl({ label: "subdiv.", id: "subdivisions", value: value("subdivisions", 3), min: 0, max: 6, step: 1, onInput: set("subdivisions") }));
  } else if (kind === "torus") {
    box.append(
      numberControl({ label: "segments", id: "torus-segments", value: value("segments", 48), min: 3, max: 256, step: 1, onInput: set("segments") }),
      numberControl({ label: "sides", id: "torus-sides", value: value("sides", 24), min: 3, max: 128, step: 1, onInput: set("sides") }),
      numberControl({ label: "major", id: "torus-major", value: value("major", 1.0), min: 0.1, max: 2, step: 0.05, onInput: set("major") }),
      numberControl({ label: "minor", id: "torus-minor", value: value("minor", 0.3), min: 0.05, max: 1, step: 0.05, onInput: set("minor") }),
    );
  } else if (kind === "cube" || kind === "plane") {
    box.append(numberControl({ label: "size", id: "size", value: value("size", MESHES[kind].size), min: 0.1, max: 4, step: 0.05, onInput: set("size") }));
  }
}

function buildAll() {
  buildShadingControls();
  buildViewControls();
  buildCameraControls();
  buildMaterialControls();
  buildAmbientControls();
  buildLightControls();
  buildMeshControls();
  layoutSplit();
}

function setupControls() {
  $("object").addEventListener("change", () => { objectIndex = Number($("object").value); buildAll(); });
  $("method").addEventListener("change", () => {
    const method = $("method").value;
    if (!method) {
      // Back to the scene's own methods.
      start.scene.objects?.forEach((o, i) => {
        if (!objects()[i]) return;
        if (o.shading) objects()[i].shading = o.shading;
        else delete objects()[i].shading;
      });
    } else {
      for (const o of objects()) o.shading = method;
      if (method === "toon" && !objects().some((o) => o.outline)) {
        for (const o of objects()) o.outline = { width_px: Number($("outline-width").value) };
        $("outline").checked = true;
      }
    }
    buildToonControls();
    changed();
  });
  const outline = () => {
    const object = currentObject();
    if (!object) return;
    const width = Number($("outline-width").value);
    $("outline-width-value").textContent = `${width} px`;
    if ($("outline").checked) object.outline = { ...(object.outline || {}), width_px: width };
    else delete object.outline;
    changed();
  };
  $("outline").addEventListener("change", outline);
  $("outline-width").addEventListener("input", outline);
  $("normals").addEventListener("change", () => {
    const object = currentObject();
    if (!object) return;
    const v = $("normals").value;
    if (v === "file") delete object.normals;
    else object.normals = v;
    delete object.crease_deg;
    changed();
  });
  $("msaa").addEventListener("change", () => {
    doc.image = { ...(doc.image || {}), msaa: Number($("msaa").value) };
    changed();
  });
  $("aov").addEventListener("change", () => { showLegend(); changed(); });
  $("reset-view").addEventListener("click", () => {
    doc.camera = clone(start.scene.camera || {});
    if (!start.scene.camera) delete doc.camera;
    buildCameraControls();
    changed();
  });
  for (const id of ["split", "split-left", "split-right"]) {
    $(id).addEventListener("change", () => { layoutSplit(); changed(); });
  }
  $("mesh-kind").addEventListener("change", () => {
    const object = currentObject();
    if (!object) return;
    const kind = $("mesh-kind").value;
    object.mesh = kind.startsWith("obj:") ? { obj: kind.slice(4) } : { [kind]: clone(MESHES[kind]) };
    buildMeshControls();
    changed();
  });
  $("add-light").addEventListener("click", () => {
    lightModels.push(lightModel({ kind: "point", position: [-2, 1, 3] }, null));
    doc.lights = lightModels.map(lightDocument);
    buildLightControls();
    changed();
  });
  $("save").addEventListener("click", saveScene);
  $("reset").addEventListener("click", () => { resetDocument(); buildAll(); changed(); });
  $("viewport").addEventListener("click", (e) => {
    // The end of a drag that orbited the camera is not a click on a pixel.
    if (orbitDragged) { orbitDragged = false; return; }
    onImageClick(e);
  });
  setupDivider();
}

function resetDocument() {
  doc = clone(start.scene);
  explore.doc = doc;
  orbit = null;
  lightModels = (doc.lights || []).map((l, i) => lightModel(l, start.resolved.lights[i]));
}

async function saveScene() {
  const body = clone(doc);
  if (explore.scene) body.scene = explore.scene;
  const response = await post("/api/save", body);
  if (!response.ok) {
    showError(await errorOf(response));
    return;
  }
  const blob = await response.blob();
  const a = el("a", { href: URL.createObjectURL(blob), download: "explore-scene.toml" });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

// ---- the shader editor --------------------------------------------------------------------

const editor = {
  stage: "frag",
  sources: { frag: "", vert: "" },
  use: { frag: true, vert: false },
  diagnostics: { frag: [], vert: [] },
};

function fileName(stage) {
  return stage === "frag" ? "shader.frag" : "shader.vert";
}

function renderMarks() {
  const source = $("source");
  const lines = source.value.split("\n");
  const errors = new Map();
  for (const d of editor.diagnostics[editor.stage]) {
    if (d.line && (d.file === fileName(editor.stage) || d.file === null)) {
      errors.set(d.line, (errors.get(d.line) ? errors.get(d.line) + "\n" : "") + d.message);
    }
  }
  const gutter = $("gutter");
  gutter.replaceChildren(...lines.map((_, i) => {
    const n = i + 1;
    const line = el("div", { class: errors.has(n) ? "err" : "", "data-line": n }, String(n));
    if (errors.has(n)) line.title = errors.get(n);
    return line;
  }));
  let inComment = false;
  $("marks").replaceChildren(...lines.map((text, i) => {
    const [tokens, stillInComment] = highlight(text, inComment);
    inComment = stillInComment;
    return el("div", { class: errors.has(i + 1) ? "err" : "", "data-line": i + 1 }, ...tokens, "\u200b");
  }));
  alignGutter();
  syncScroll();
}

// Each line number as tall as its line, which may wrap.
function alignGutter() {
  const marks = $("marks").children;
  const numbers = $("gutter").children;
  for (let i = 0; i < marks.length && i < numbers.length; i++) {
    numbers[i].style.height = `${marks[i].getBoundingClientRect().height}px`;
  }
}

// ---- light GLSL highlighting: the marks layer under the (transparent) text shows it --------

const GLSL_TYPES = new Set(("void bool int uint float double vec2 vec3 vec4 ivec2 ivec3 ivec4 uvec2 uvec3 uvec4 " +
  "bvec2 bvec3 bvec4 mat2 mat3 mat4 mat2x2 mat3x3 mat4x4 sampler2D struct").split(" "));
const GLSL_KEYWORDS = new Set(("if else for while do break continue return discard const in out inout uniform " +
  "layout flat smooth noperspective highp mediump lowp precision true false location binding set std140").split(" "));
const GLSL_FUNCTIONS = new Set(("normalize dot cross reflect length distance max min clamp mix pow exp log sqrt " +
  "inversesqrt abs sign floor ceil fract mod step smoothstep sin cos tan asin acos atan radians degrees transpose " +
  "inverse dFdx dFdy fwidth any all").split(" "));

// One line's tokens (text nodes and spans), and whether a /* comment is still open at its end.
function highlight(text, inComment) {
  const out = [];
  const span = (cls, t) => out.push(el("span", { class: cls }, t));
  let i = 0;
  if (!inComment && /^\s*#/.test(text)) {
    span("tok-pp", text);
    return [out, false];
  }
  while (i < text.length) {
    if (inComment) {
      const end = text.indexOf("*/", i);
      const stop = end < 0 ? text.length : end + 2;
      span("tok-com", text.slice(i, stop));
      i = stop;
      inComment = end < 0;
      continue;
    }
    const rest = text.slice(i);
    let m;
    if (rest.startsWith("//")) { span("tok-com", rest); break; }
    if (rest.startsWith("/*")) { inComment = true; span("tok-com", "/*"); i += 2; continue; }
    if ((m = /^(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?[uUfF]?/.exec(rest))) { span("tok-num", m[0]); i += m[0].length; continue; }
    if ((m = /^[A-Za-z_]\w*/.exec(rest))) {
      const w = m[0];
      if (GLSL_TYPES.has(w)) span("tok-type", w);
      else if (GLSL_KEYWORDS.has(w)) span("tok-kw", w);
      else if (GLSL_FUNCTIONS.has(w)) span("tok-fn", w);
      else if (w.startsWith("gl_")) span("tok-kw", w);
      else out.push(document.createTextNode(w));
      i += w.length;
      continue;
    }
    m = /^[^A-Za-z_\d/.]+|^[/.]/.exec(rest);
    out.push(document.createTextNode(m[0]));
    i += m[0].length;
  }
  return [out, inComment];
}

function syncScroll() {
  const source = $("source");
  $("gutter").scrollTop = source.scrollTop;
  $("marks").scrollTop = source.scrollTop;
  $("marks").scrollLeft = source.scrollLeft;
}

function showStage(stage) {
  editor.sources[editor.stage] = $("source").value;
  editor.stage = stage;
  $("tab-frag").setAttribute("aria-selected", String(stage === "frag"));
  $("tab-vert").setAttribute("aria-selected", String(stage === "vert"));
  $("source").value = editor.sources[stage];
  $("use-stage").checked = editor.use[stage];
  const starts = start.shaders.starts.filter((s) => s.stage === stage);
  $("start-from").replaceChildren(...starts.map((s) => el("option", { value: s.name }, s.name)));
  showDiagnostics();
  renderMarks();
}

function showDiagnostics() {
  const list = $("diagnostics");
  list.replaceChildren(...editor.diagnostics[editor.stage].map((d) => {
    const where = d.line ? `${d.file}:${d.line}${d.column ? ":" + d.column : ""}: ` : d.file ? `${d.file}: ` : "";
    const after = d.after ? ` (found with line${d.after.length > 1 ? "s" : ""} ${d.after.join(", ")} set aside: it may follow from ${d.after.length > 1 ? "them" : "it"})` : "";
    const item = el("li", { class: d.after ? "after" : "" }, where + d.message, el("span", { class: "dim" }, after));
    if (d.line && d.file === fileName(editor.stage)) item.addEventListener("click", () => goToLine(d.line));
    return item;
  }));
}

function goToLine(n) {
  const source = $("source");
  const lines = source.value.split("\n");
  const at = lines.slice(0, n - 1).reduce((sum, l) => sum + l.length + 1, 0);
  source.focus();
  source.setSelectionRange(at, at + (lines[n - 1] || "").length);
}

async function compileStage() {
  editor.sources[editor.stage] = $("source").value;
  const status = $("compile-status");
  status.className = "";
  status.textContent = "compiling…";
  let response;
  try {
    response = await post("/api/compile", { stage: editor.stage, source: editor.sources[editor.stage], pipeline: $("pipeline").value });
  } catch (e) {
    status.textContent = `the server does not answer (${e.message})`;
    return;
  }
  if (!response.ok) {
    status.className = "failed";
    status.textContent = await errorOf(response);
    return;
  }
  const result = await response.json();
  editor.diagnostics[editor.stage] = result.ok ? [] : result.diagnostics;
  explore.lastDiagnostics = editor.diagnostics[editor.stage];
  explore.compiles += 1;
  if (result.ok) {
    status.className = "ok";
    status.textContent = `compiled: replaces ${result.replaces.join(" + ")} (${result.pipeline} pipeline)`;
    if ($("use-shader").checked) changed();
  } else {
    status.className = "failed";
    status.textContent = `${result.diagnostics.length} error(s)`;
  }
  showDiagnostics();
  renderMarks();
}

async function gradeShader() {
  editor.sources[editor.stage] = $("source").value;
  const box = $("grade-results");
  box.replaceChildren(el("p", {}, "grading…"));
  const body = { pipeline: $("pipeline").value };
  if (editor.use.frag) body.frag = editor.sources.frag;
  if (editor.use.vert) body.vert = editor.sources.vert;
  if (!body.frag && !body.vert) {
    box.replaceChildren(el("p", { class: "error" }, "tick \"replace this stage\" for the stage(s) to grade"));
    return;
  }
  let response;
  try {
    response = await post("/api/grade", body);
  } catch (e) {
    box.replaceChildren(el("p", { class: "error" }, `the server does not answer (${e.message})`));
    return;
  }
  if (!response.ok) {
    box.replaceChildren(el("p", { class: "error" }, await errorOf(response)));
    return;
  }
  const g = await response.json();
  explore.lastGrade = g;
  explore.grades += 1;
  if (!g.ok) {
    editor.diagnostics[editor.stage] = g.diagnostics;
    showDiagnostics();
    renderMarks();
    box.replaceChildren(el("p", { class: "error" }, "the shader does not compile: see the errors above"));
    return;
  }
  box.replaceChildren(el("p", {}, `${g.passed ? "every scene passes" : "some scenes fail"}: against ${g.replaces.join(" + ")}; ` +
    `a scene passes with max |Δ| ≤ ${g.tolerance.max_abs} and RMSE ≤ ${g.tolerance.rmse} (reference | yours | difference, pale yellow = ${g.heatmap_scale} off)`));
  for (const s of g.scenes) {
    const scene = el("div", { class: "scene" },
      el("span", { class: s.passed ? "pass" : "fail" }, s.passed ? "PASS " : "FAIL "),
      `${s.scene}: RMSE ${s.rmse.toExponential(2)}, max |Δ| ${s.max_abs.toExponential(2)} at (${s.worst[0]}, ${s.worst[1]})`,
      el("div", { class: "note" }, s.tests));
    if (s.hint) scene.append(el("div", { class: "hint-line" }, `likely: ${s.hint}`));
    scene.append(el("img", { src: s.image, alt: `${s.scene}: reference, yours, difference` }));
    if (s.signed) {
      scene.append(el("div", { class: "note" }, "signed: blue where the reference is brighter, orange where yours is"),
        el("img", { src: s.signed, alt: `${s.scene}: signed difference`, class: "signed" }));
    }
    box.append(scene);
  }
}

function setupEditor() {
  const source = $("source");
  source.addEventListener("input", () => {
    editor.sources[editor.stage] = source.value;
    renderMarks();
  });
  source.addEventListener("scroll", syncScroll);
  source.addEventListener("keydown", (e) => {
    if (e.key === "Tab" && !e.shiftKey && !e.ctrlKey && !e.altKey) {
      e.preventDefault();
      source.setRangeText("    ", source.selectionStart, source.selectionEnd, "end");
      editor.sources[editor.stage] = source.value;
      renderMarks();
    } else if (e.key === "Enter" && (e.ctrlKey || e.metaKey)) {
      e.preventDefault();
      compileStage();
    }
  });
  $("tab-frag").addEventListener("click", () => showStage("frag"));
  $("tab-vert").addEventListener("click", () => showStage("vert"));
  $("load-start").addEventListener("click", () => {
    const s = start.shaders.starts.find((x) => x.name === $("start-from").value);
    if (!s) return;
    source.value = s.source;
    editor.sources[editor.stage] = s.source;
    $("pipeline").value = s.pipeline;
    editor.diagnostics[editor.stage] = [];
    showDiagnostics();
    renderMarks();
  });
  $("use-stage").addEventListener("change", () => {
    editor.use[editor.stage] = $("use-stage").checked;
    if ($("use-shader").checked) changed();
  });
  $("pipeline").addEventListener("change", () => { if ($("use-shader").checked) changed(); });
  $("use-shader").addEventListener("change", () => {
    $("method").disabled = $("use-shader").checked;
    changed();
  });
  $("compile").addEventListener("click", compileStage);
  $("grade").addEventListener("click", gradeShader);
}

// ---- start --------------------------------------------------------------------------------

async function main() {
  const name = new URLSearchParams(location.search).get("scene");
  const response = await fetch(name ? `/api/scene?scene=${encodeURIComponent(name)}` : "/api/scene");
  if (!response.ok) {
    showError(await errorOf(response));
    return;
  }
  start = await response.json();
  explore.scene = start.name;
  explore.start = start;
  $("scene-label").textContent = start.label;
  document.title = `vkshade explore: ${start.label}`;
  $("device").textContent = start.device;
  for (const name of start.aovs) $("aov").append(el("option", { value: name }, name.replace(/_/g, " ")));
  for (const id of ["split-left", "split-right"]) {
    $(id).replaceChildren(...METHODS.map(([v, t]) => el("option", { value: v }, t)));
  }
  $("split-left").value = "gouraud";
  $("split-right").value = "phong";
  views.left = makeView("left", $("image-left"));
  views.right = makeView("right", $("image-right"));
  const template = start.shaders.starts.find((s) => s.name === "student-template.frag");
  const vertex = start.shaders.starts.find((s) => s.name === "fragment_lit.vert");
  editor.sources.frag = template ? template.source : "";
  editor.sources.vert = vertex ? vertex.source : "";
  $("source").value = editor.sources.frag;
  resetDocument();
  setupControls();
  setupEditor();
  setupOrbit();
  showStage("frag");
  buildAll();
  showTips(start.tips);
  changed();
}

main();
