// The Strata node editor (strata edit): a graph of the network held by the server, the
// properties of the selected processor, and a live preview. Every edit is a request to the
// server, which applies it with the engine's own calls; the page only shows the state the
// server sends back (GET /api/state, refreshed on each server-sent "change" event).
"use strict";

const token = takeToken();
const $ = (id) => document.getElementById(id);
const SVG = "http://www.w3.org/2000/svg";
const NODE_W = 190, HEAD_H = 34, PORT_H = 18;

let types = {};          // type -> description (strata info --json)
let state = null;        // the server's state
let selected = new Set(); // selected node ids
let selectedEdge = null; // [from, to]
let clipboard = null;
let view = { x: 40, y: 40, k: 1 };
let drag = null;         // the pointer interaction in progress
let fieldErrors = {};    // property path -> message

// --- Requests ---------------------------------------------------------------------------------

// The token comes once in the address strata edit printed (?token=). The page keeps it in memory
// and in this tab's sessionStorage, which is per origin (a page served from another port cannot
// read it), and takes it out of the address bar, so that it stays out of the history and of
// copied links; a reload finds it in sessionStorage. The preview image and the event stream
// cannot send headers: their URLs carry it.
function takeToken() {
  const url = new URL(location.href);
  const given = url.searchParams.get("token");
  if (!given) {
    try { return sessionStorage.getItem("strataToken") || ""; } catch (e) { return ""; }
  }
  try { sessionStorage.setItem("strataToken", given); } catch (e) { /* memory only */ }
  url.searchParams.delete("token");
  history.replaceState(history.state, "", url.pathname + url.search + url.hash);
  return given;
}

const UNREACHABLE = "The editor's server cannot be reached: has strata edit stopped? " +
                    "Unsaved edits are held by the server, not by this page.";

async function api(method, path, body) {
  let response, text;
  try {
    response = await fetch(path, {
      method, headers: { "X-Strata-Token": token, "Content-Type": "application/json" },
      body: body === undefined ? undefined : JSON.stringify(body),
    });
    text = await response.text();
  } catch (e) {
    throw new Error(UNREACHABLE);  // fetch says only "Failed to fetch"
  }
  let data = null;
  try { data = JSON.parse(text); } catch (e) { /* not JSON: an error page */ }
  if (!response.ok)
    throw new Error((data && data.error) || `${path}: ${response.status} ${response.statusText}`);
  return data;
}

function say(text, isError) {
  const m = $("message");
  m.textContent = text;
  m.title = text;
  m.className = isError ? "error" : "";
}

async function edit(request) {
  try {
    show(await api("POST", "/api/edit", request));
    say("");
    return true;
  } catch (e) {
    say(e.message, true);
    return false;
  }
}

// A request without a body whose answer is the state (undo, redo, cancel, render).
async function post(path) {
  try { show(await api("POST", path)); say(""); } catch (e) { say(e.message, true); }
}

// --- Colours per data type --------------------------------------------------------------------

const typeColours = { Mesh: "#2e9e5b", Volume: "#d9822b", Image: "#7b52c7",
                      FragmentList: "#2f6fed", Molecule: "#c2417a" };
function colourOf(dataType) {
  if (typeColours[dataType]) return typeColours[dataType];
  let h = 0;
  for (const c of dataType) h = (h * 31 + c.charCodeAt(0)) % 360;
  return `hsl(${h}, 55%, 45%)`;
}

// --- The palette ------------------------------------------------------------------------------

function buildPalette() {
  const filter = $("search").value.trim().toLowerCase();
  const byCategory = {};
  for (const t of Object.values(types)) {
    const text = `${t.type} ${t.name} ${t.help}`.toLowerCase();
    if (filter && !text.includes(filter)) continue;
    (byCategory[t.category] = byCategory[t.category] || []).push(t);
  }
  const list = $("types");
  list.replaceChildren();
  for (const category of Object.keys(byCategory).sort()) {
    const head = document.createElement("div");
    head.className = "category";
    head.textContent = category;
    list.append(head);
    for (const t of byCategory[category].sort((a, b) => a.type.localeCompare(b.type))) {
      const item = document.createElement("div");
      item.className = "type";
      item.textContent = t.name;
      item.title = `${t.type}: ${t.help}`;
      item.dataset.type = t.type;
      item.addEventListener("click", () => addNode(t.type));
      list.append(item);
    }
  }
}

// A new node goes to the right of the rightmost node in the top row of the visible area (left
// of the view if the graph is empty), so that nodes never land on each other. The new node is
// selected, so that its properties show.
async function addNode(type) {
  const rect = $("graph").getBoundingClientRect();
  const top = (40 - view.y) / view.k;
  let x = (40 - view.x) / view.k, y = top;
  const placed = Object.values(layout);
  if (placed.length) {
    const right = Math.max(...placed.map((l) => l.pos.x));
    x = right + NODE_W + 40;
    const inColumn = placed.filter((l) => l.pos.x === right);
    y = Math.min(...inColumn.map((l) => l.pos.y));
    if ((x + NODE_W) * view.k + view.x > rect.width) {  // wrap below everything
      x = (40 - view.x) / view.k;
      y = Math.max(...placed.map((l) => l.pos.y + nodeHeight(l.node))) + 40;
    }
  }
  const before = new Set(state.nodes.map((n) => n.id));
  if (!await edit({ op: "add", type, x: Math.round(x), y: Math.round(y) })) return;
  const added = state.nodes.map((n) => n.id).filter((id) => !before.has(id));
  if (!added.length) return;
  selected = new Set(added);
  selectedEdge = null;
  redraw();
}

// --- The graph --------------------------------------------------------------------------------

// Nodes without a saved position are laid out in columns by their depth in the graph (sources
// on the left), in workspace order within a column.
let autoPositions = {};
function layoutUnplaced() {
  const depth = {};
  const ids = state.nodes.map((n) => n.id);
  for (const id of ids) depth[id] = 0;
  for (let pass = 0; pass < ids.length; ++pass) {
    let moved = false;
    for (const [from, to] of state.workspace.connections) {
      const f = from.split(".")[0], t = to.split(".")[0];
      if (depth[t] < depth[f] + 1) { depth[t] = depth[f] + 1; moved = true; }
    }
    if (!moved) break;
  }
  const rows = {};
  autoPositions = {};
  for (const node of state.nodes) {
    const d = depth[node.id], r = rows[d] || 0;
    autoPositions[node.id] = { x: 20 + d * 240, y: 20 + r * 150 };
    rows[d] = r + 1;
  }
}

function positionOf(id) {
  const p = state.workspace.editor && state.workspace.editor.positions &&
            state.workspace.editor.positions[id];
  if (p) return { x: p[0], y: p[1] };
  return autoPositions[id] || { x: 20, y: 20 };
}

function nodeHeight(node) {
  const rows = Math.max((node.inports || []).length, (node.outports || []).length, 1);
  return HEAD_H + rows * PORT_H + 22;
}

function portPoint(node, pos, kind, index) {
  return { x: pos.x + (kind === "in" ? 0 : NODE_W), y: pos.y + HEAD_H + index * PORT_H + 10 };
}

function svg(tag, attributes, parent) {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attributes || {})) e.setAttribute(k, v);
  if (parent) parent.append(e);
  return e;
}

function edgePath(a, b) {
  const dx = Math.max(40, Math.abs(b.x - a.x) / 2);
  return `M${a.x},${a.y} C${a.x + dx},${a.y} ${b.x - dx},${b.y} ${b.x},${b.y}`;
}

let layout = {}; // id -> {node, pos}
let drawnKey = null;

function footerText(node) {
  const running = state.preview.running;
  return running && running.id === node.id ? `running ${seconds(runningElapsed().node)}`
       : node.error ? "failed: " + node.error.slice(0, 28) + "…"
       : node.milliseconds !== undefined ? `${node.milliseconds.toFixed(1)} ms`
       : node.valid ? "" : "not run";
}

// The processor the render runs now (a class on its node), and each node's footer.
function drawNodeStatus(g, node) {
  const running = state.preview.running;
  g.classList.toggle("failed", !!node.error);
  g.classList.toggle("running", !!running && running.id === node.id);
  const foot = g.querySelector("text.foot");
  foot.textContent = footerText(node);
  foot.setAttribute("class", "foot " + (node.error ? "error" : "time"));
}

// Rebuilds the graph's elements only when its structure changed (nodes, ports, positions,
// connections, selection); otherwise updates each node's run time and error in place, so that
// the elements under the pointer stay the same while renders finish.
function drawGraph() {
  const moving = drag && drag.kind === "move";
  const key = JSON.stringify([state.nodes.map((n) => [n.id, n.type, n.inports, n.outports]),
                              state.workspace.connections, state.workspace.links,
                              state.workspace.editor,
                              [...selected], selectedEdge, moving ? drag.positions : null]);
  if (key === drawnKey) {
    for (const node of state.nodes) {
      const g = $("nodes").querySelector(`g.node[data-id="${CSS.escape(node.id)}"]`);
      if (!g) continue;
      drawNodeStatus(g, node);
      g.querySelector("title").textContent = node.error ? node.error : `${node.type}: ${node.help}`;
    }
    return;
  }
  drawnKey = key;
  const nodesGroup = $("nodes"), edgesGroup = $("edges");
  nodesGroup.replaceChildren();
  edgesGroup.replaceChildren();
  layout = {};
  layoutUnplaced();
  state.nodes.forEach((node) => {
    const pos = drag && drag.kind === "move" && drag.positions[node.id] ? drag.positions[node.id]
                                                                       : positionOf(node.id);
    layout[node.id] = { node, pos };
  });
  for (const [from, to] of state.workspace.connections) {
    const [fid, fport] = from.split("."), [tid, tport] = to.split(".");
    const f = layout[fid], t = layout[tid];
    if (!f || !t) continue;
    const a = portPoint(f.node, f.pos, "out", f.node.outports.findIndex((p) => p.id === fport));
    const b = portPoint(t.node, t.pos, "in", t.node.inports.findIndex((p) => p.id === tport));
    const path = svg("path", { d: edgePath(a, b), class: "edge", "data-from": from,
                               "data-to": to }, edgesGroup);
    if (selectedEdge && selectedEdge[0] === from && selectedEdge[1] === to)
      path.classList.add("selected");
    path.addEventListener("mousedown", (ev) => {
      ev.stopPropagation();
      selectedEdge = [from, to];
      selected.clear();
      redraw();
    });
  }
  // Property links: a dashed line from the source node's head to the target's, drawn under
  // the nodes; their properties' panels list and remove them.
  for (const [from, to] of state.workspace.links || []) {
    const f = layout[from.split(".")[0]], t = layout[to.split(".")[0]];
    if (!f || !t) continue;
    const a = { x: f.pos.x + NODE_W, y: f.pos.y + HEAD_H / 2 };
    const b = { x: t.pos.x + NODE_W, y: t.pos.y + HEAD_H / 2 };
    const bend = 40 + Math.abs(a.y - b.y) / 4;
    const path = svg("path", { d: `M${a.x},${a.y} C${a.x + bend},${a.y} ${b.x + bend},${b.y} ${b.x},${b.y}`,
                               class: "link", "data-from": from, "data-to": to }, edgesGroup);
    svg("title", {}, path).textContent = `link: ${from} → ${to} (the value is copied on every change)`;
  }
  for (const { node, pos } of Object.values(layout)) {
    const g = svg("g", { class: "node", transform: `translate(${pos.x},${pos.y})`,
                         "data-id": node.id }, nodesGroup);
    if (selected.has(node.id)) g.classList.add("selected");
    const h = nodeHeight(node);
    svg("rect", { class: "body", width: NODE_W, height: h }, g);
    const head = svg("rect", { class: "head", width: NODE_W, height: HEAD_H }, g);
    svg("text", { x: 8, y: 14 }, g).textContent = node.id;
    svg("text", { x: 8, y: 28, class: "type" }, g).textContent = node.type;
    const title = svg("title", {}, g);
    title.textContent = node.error ? node.error : `${node.type}: ${node.help}`;
    (node.inports || []).forEach((p, k) => {
      const c = portPoint(node, { x: 0, y: 0 }, "in", k);
      const dot = svg("circle", { class: "port in", cx: c.x, cy: c.y, r: 6,
                                  fill: colourOf(p.type), "data-port": `${node.id}.${p.id}`,
                                  "data-type": p.type }, g);
      svg("title", {}, dot).textContent = `${p.id} (${p.type}${p.multi ? ", many" : ""}` +
                                          `${p.optional ? ", optional" : ""}): ${p.help}`;
      svg("text", { x: 10, y: c.y + 4 }, g).textContent = p.id;
    });
    (node.outports || []).forEach((p, k) => {
      const c = portPoint(node, { x: 0, y: 0 }, "out", k);
      const dot = svg("circle", { class: "port out", cx: c.x, cy: c.y, r: 6,
                                  fill: colourOf(p.type), "data-port": `${node.id}.${p.id}`,
                                  "data-type": p.type }, g);
      svg("title", {}, dot).textContent = `${p.id} (${p.type}): ${p.help}`;
      const label = svg("text", { x: NODE_W - 10, y: c.y + 4, "text-anchor": "end" }, g);
      label.textContent = p.id;
      dot.addEventListener("mousedown", (ev) => startConnect(ev, `${node.id}.${p.id}`, c, pos));
    });
    svg("text", { x: 8, y: h - 7, class: "foot" }, g);
    drawNodeStatus(g, node);
    head.addEventListener("mousedown", (ev) => startMove(ev, node.id));
    g.querySelector("rect.body").addEventListener("mousedown", (ev) => startMove(ev, node.id));
  }
  drawView();
}

function drawView() {
  $("viewport").setAttribute("transform", `translate(${view.x},${view.y}) scale(${view.k})`);
}

function toGraph(ev) {
  const rect = $("graph").getBoundingClientRect();
  return { x: (ev.clientX - rect.left - view.x) / view.k, y: (ev.clientY - rect.top - view.y) / view.k };
}

function startMove(ev, id) {
  ev.stopPropagation();
  if (ev.button !== 0) return;
  if (ev.shiftKey) {
    selected.has(id) ? selected.delete(id) : selected.add(id);
  } else if (!selected.has(id)) {
    selected = new Set([id]);
  }
  selectedEdge = null;
  const start = toGraph(ev), positions = {};
  for (const s of selected) if (layout[s]) positions[s] = { ...layout[s].pos };
  drag = { kind: "move", start, origin: JSON.parse(JSON.stringify(positions)), positions,
           moved: false };
  redraw();
}

function startConnect(ev, from, c, pos) {
  ev.stopPropagation();
  drag = { kind: "connect", from, a: { x: pos.x + c.x, y: pos.y + c.y } };
}

function setupGraph() {
  const graph = $("graph");
  graph.addEventListener("mousedown", (ev) => {
    graph.focus();
    if (ev.shiftKey) {
      drag = { kind: "box", start: toGraph(ev), screen: { x: ev.offsetX, y: ev.offsetY } };
    } else {
      drag = { kind: "pan", x: ev.clientX, y: ev.clientY, view: { ...view } };
      selected.clear();
      selectedEdge = null;
      redraw();
    }
  });
  window.addEventListener("mousemove", (ev) => {
    if (!drag) return;
    if (drag.kind === "pan") {
      view.x = drag.view.x + ev.clientX - drag.x;
      view.y = drag.view.y + ev.clientY - drag.y;
      drawView();
    } else if (drag.kind === "move") {
      const p = toGraph(ev);
      for (const id of Object.keys(drag.positions)) {
        drag.positions[id] = { x: Math.round(drag.origin[id].x + p.x - drag.start.x),
                               y: Math.round(drag.origin[id].y + p.y - drag.start.y) };
      }
      drag.moved = true;
      drawGraph();
    } else if (drag.kind === "connect") {
      $("dragEdge").setAttribute("d", edgePath(drag.a, toGraph(ev)));
    } else if (drag.kind === "box") {
      const rect = $("graph").getBoundingClientRect();
      const x0 = drag.screen.x, y0 = drag.screen.y, x1 = ev.clientX - rect.left, y1 = ev.clientY - rect.top;
      const box = $("box");
      box.setAttribute("x", Math.min(x0, x1));
      box.setAttribute("y", Math.min(y0, y1));
      box.setAttribute("width", Math.abs(x1 - x0));
      box.setAttribute("height", Math.abs(y1 - y0));
      box.setAttribute("visibility", "visible");
      drag.end = toGraph(ev);
    }
  });
  window.addEventListener("mouseup", async (ev) => {
    const d = drag;
    drag = null;
    if (!d) return;
    if (d.kind === "move" && d.moved) {
      const positions = {};
      for (const [id, p] of Object.entries(d.positions)) positions[id] = [p.x, p.y];
      await edit({ op: "move", positions });
    } else if (d.kind === "connect") {
      $("dragEdge").setAttribute("d", "");
      const target = document.elementFromPoint(ev.clientX, ev.clientY);
      if (target && target.classList.contains("port") && target.classList.contains("in"))
        await edit({ op: "connect", from: d.from, to: target.dataset.port });
    } else if (d.kind === "box") {
      $("box").setAttribute("visibility", "hidden");
      if (d.end) {
        const x0 = Math.min(d.start.x, d.end.x), x1 = Math.max(d.start.x, d.end.x);
        const y0 = Math.min(d.start.y, d.end.y), y1 = Math.max(d.start.y, d.end.y);
        selected = new Set(Object.values(layout).filter(({ node, pos }) =>
          pos.x < x1 && pos.x + NODE_W > x0 && pos.y < y1 && pos.y + nodeHeight(node) > y0)
          .map(({ node }) => node.id));
      }
      redraw();
    } else if (d.kind === "move") {
      redraw();
    }
  });
  graph.addEventListener("wheel", (ev) => {
    ev.preventDefault();
    const rect = graph.getBoundingClientRect();
    const mx = ev.clientX - rect.left, my = ev.clientY - rect.top;
    // Down to 0.2, or further if a fit of a large graph went further.
    const k = Math.min(3, Math.max(Math.min(0.2, view.k), view.k * Math.exp(-ev.deltaY * 0.0015)));
    view.x = mx - (mx - view.x) * (k / view.k);
    view.y = my - (my - view.y) * (k / view.k);
    view.k = k;
    drawView();
  }, { passive: false });
  $("fitGraph").addEventListener("click", fitGraph);
}

// Fits every node into the view, centred (on load, with the Fit graph button and the F key).
// No smallest zoom: a large graph is small but whole; no more than 1.2 for a small one.
function fitGraph() {
  const all = Object.values(layout);
  if (!all.length) return;
  const rect = $("graph").getBoundingClientRect();
  const margin = 20, top = 44;  // below the Fit graph button
  const x0 = Math.min(...all.map((l) => l.pos.x)), y0 = Math.min(...all.map((l) => l.pos.y));
  const x1 = Math.max(...all.map((l) => l.pos.x + NODE_W));
  const y1 = Math.max(...all.map((l) => l.pos.y + nodeHeight(l.node)));
  const width = rect.width - 2 * margin, height = rect.height - top - margin;
  view.k = Math.max(0.01, Math.min(1.2, width / (x1 - x0), height / (y1 - y0)));
  view.x = margin + (width - (x1 - x0) * view.k) / 2 - x0 * view.k;
  view.y = top + (height - (y1 - y0) * view.k) / 2 - y0 * view.k;
  drawView();
}

// --- Keys: delete, copy, paste, undo, redo, save ----------------------------------------------

function setupKeys() {
  window.addEventListener("keydown", async (ev) => {
    const inField = ["INPUT", "SELECT", "TEXTAREA"].includes(document.activeElement.tagName);
    const mod = ev.ctrlKey || ev.metaKey;
    if (mod && ev.key.toLowerCase() === "s") { ev.preventDefault(); save(""); return; }
    if (inField) return;
    const onGraph = [$("graph"), document.body].includes(document.activeElement);
    if (!mod && !ev.altKey && ev.key.toLowerCase() === "f" && onGraph) { fitGraph(); return; }
    if (mod && ev.key.toLowerCase() === "z") { ev.preventDefault(); ev.shiftKey ? redo() : undo(); }
    else if (mod && ev.key.toLowerCase() === "y") { ev.preventDefault(); redo(); }
    else if (mod && ev.key.toLowerCase() === "c") copy();
    else if (mod && ev.key.toLowerCase() === "v") paste();
    else if (ev.key === "Delete" || ev.key === "Backspace") {
      ev.preventDefault();
      if (selectedEdge) {
        const [from, to] = selectedEdge;
        selectedEdge = null;
        await edit({ op: "disconnect", from, to });
      } else if (selected.size) {
        const ids = [...selected];
        selected.clear();
        await edit({ op: "remove", ids });
      }
    }
  });
}

function copy() {
  if (!selected.size) return;
  const processors = state.workspace.processors.filter((p) => selected.has(p.id));
  const connections = state.workspace.connections.filter(([f, t]) =>
    selected.has(f.split(".")[0]) && selected.has(t.split(".")[0]));
  const positions = {};
  for (const id of selected) if (layout[id]) positions[id] = [layout[id].pos.x, layout[id].pos.y];
  clipboard = { processors, connections, positions };
  say(`copied ${processors.length} processor(s)`);
}

async function paste() {
  if (!clipboard) return;
  const before = new Set(state.nodes.map((n) => n.id));
  if (await edit({ op: "paste", ...clipboard, offset: [40, 40] }))
    selected = new Set(state.nodes.map((n) => n.id).filter((id) => !before.has(id)));
  redraw();
}

const undo = () => post("/api/undo");
const redo = () => post("/api/redo");
async function save(name) {
  try {
    show(await api("POST", "/api/save", { name }));
    say(`saved ${state.file}`);
  } catch (e) { say(e.message, true); }
}

// --- Properties -------------------------------------------------------------------------------

function isColour(p) {
  return (p.type === "vec3" || p.type === "vec4") && /colou?r|background/i.test(p.identifier) &&
         p.min && p.min.every((v) => v === 0) && p.max.every((v) => v === 1);
}

const toHex = (c) => "#" + c.slice(0, 3).map((v) =>
  Math.round(Math.pow(Math.min(1, Math.max(0, v)), 1 / 2.2) * 255).toString(16).padStart(2, "0")).join("");
const fromHex = (h) => [1, 3, 5].map((i) => Math.pow(parseInt(h.substr(i, 2), 16) / 255, 2.2));

async function setProperty(path, value) {
  try {
    show(await api("POST", "/api/edit", { op: "set", path, value }));
    delete fieldErrors[path];
    say("");
  } catch (e) {
    fieldErrors[path] = e.message;
    drawProperties(true);
  }
}

// A slider acts while it is dragged: each move sends a set marked "dragging" (the server renders
// a cheaper preview), at most one in flight, then the newest value if it moved on; the release
// sends the plain set, after the one in flight, and the server renders the still frame. The
// panel is not rebuilt under a held slider (the drag would lose its element).
let sliderHeld = null;                 // the path of the slider the pointer holds
const sliders = {};                    // path -> {busy, sent, moving, released}

function slide(path, value, released) {
  const s = sliders[path] || (sliders[path] = { busy: false });
  if (released) s.released = value;
  else s.moving = value;
  pumpSlider(path, s);
}

function setupSliders() {
  // Later than the release's change event (the same task), which must still find its slider.
  const letGo = () => setTimeout(() => {
    sliderHeld = null;
    if (state) drawProperties(false);
  });
  window.addEventListener("pointerup", letGo);
  window.addEventListener("pointercancel", letGo);
}

async function pumpSlider(path, s) {
  while (!s.busy) {
    if (s.released !== undefined) {
      const value = s.released;
      s.released = s.moving = s.sent = undefined;
      s.busy = true;
      await setProperty(path, value);
    } else if (s.moving !== undefined && s.moving !== s.sent) {
      const value = s.sent = s.moving;
      s.busy = true;
      try {
        show(await api("POST", "/api/edit", { op: "set", path, value, dragging: true }));
      } catch (e) { say(e.message, true); }
    } else {
      return;
    }
    s.busy = false;
  }
}

function number(value, step, onChange) {
  const input = document.createElement("input");
  input.type = "number";
  input.value = value;
  input.step = step;
  input.addEventListener("change", () => { if (input.value !== "") onChange(Number(input.value)); });
  return input;
}

function propertyEditor(node, p) {
  const path = `${node.id}.${p.identifier}`;
  const box = document.createElement("div");
  box.className = "prop";
  box.dataset.path = path;
  const label = document.createElement("label");
  label.textContent = p.name;
  label.title = `${p.identifier} (${p.type}): ${p.help}` +
                (p.invalidates === "resources" ? " (rebuilds shaders)" : "");
  box.append(label);
  const row = document.createElement("div");
  row.className = "row";
  box.append(row);
  const v = p.value;
  if (p.type === "bool") {
    const c = document.createElement("input");
    c.type = "checkbox";
    c.checked = v;
    c.addEventListener("change", () => setProperty(path, c.checked));
    row.append(c);
  } else if ((p.type === "int" || p.type === "float") && "min" in p) {
    const step = p.type === "int" ? 1 : (p.max - p.min) / 1000;
    const slider = document.createElement("input");
    slider.type = "range";
    slider.min = p.min; slider.max = p.max; slider.step = step; slider.value = v;
    const field = number(v, p.type === "int" ? 1 : "any", (x) => setProperty(path, x));
    slider.addEventListener("pointerdown", () => { sliderHeld = path; });
    slider.addEventListener("input", () => {
      field.value = slider.value;
      slide(path, Number(slider.value), false);
    });
    slider.addEventListener("change", () => slide(path, Number(slider.value), true));
    row.append(slider, field);
  } else if (p.type === "option") {
    const s = document.createElement("select");
    for (const o of p.options) {
      const opt = document.createElement("option");
      opt.value = o; opt.textContent = o; opt.selected = o === v;
      s.append(opt);
    }
    s.addEventListener("change", () => setProperty(path, s.value));
    row.append(s);
  } else if (p.type === "file") {
    const t = document.createElement("input");
    t.type = "text"; t.value = v;
    t.addEventListener("change", () => setProperty(path, t.value));
    const pick = document.createElement("select");
    pick.innerHTML = "<option value=''>Browse…</option>";
    pick.addEventListener("focus", async () => {
      if (pick.options.length > 1) return;
      const files = await api("GET", `/api/files?extensions=${encodeURIComponent((p.extensions || []).join(","))}`);
      for (const f of files) {
        const opt = document.createElement("option");
        opt.value = f.name; opt.textContent = f.name; opt.title = f.folder;
        pick.append(opt);
      }
    });
    pick.addEventListener("change", () => { if (pick.value) setProperty(path, pick.value); });
    row.append(t, pick);
  } else if (isColour(p)) {
    const c = document.createElement("input");
    c.type = "color";
    c.value = toHex(v);
    c.title = "linear RGB " + v.map((x) => x.toFixed(3)).join(", ");
    const alpha = p.type === "vec4" ? number(v[3], 0.01, (a) => setProperty(path, [...fromHex(c.value), a])) : null;
    c.addEventListener("change", () => setProperty(path, p.type === "vec4" ? [...fromHex(c.value), Number(alpha.value)] : fromHex(c.value)));
    row.append(c);
    if (alpha) { alpha.title = "alpha"; row.append(alpha); }
  } else if (/^i?vec[234]$/.test(p.type)) {
    const fields = v.map((x) => number(x, p.type.startsWith("i") ? 1 : "any", () =>
      setProperty(path, fields.map((f) => Number(f.value)))));
    row.append(...fields);
  } else if (p.type === "floatList") {
    const t = document.createElement("input");
    t.type = "text"; t.value = v.join(", ");
    t.addEventListener("change", () => setProperty(path, t.value.trim() === "" ? [] :
      t.value.split(",").map((x) => Number(x.trim()))));
    row.append(t);
  } else if (p.type === "camera") {
    box.append(cameraEditor(path, v));
    row.remove();
  } else if (p.type === "transferFunction") {
    box.append(transferFunctionEditor(node, path, v));
    row.remove();
  } else {
    const t = document.createElement("input");
    t.type = "text";
    t.value = typeof v === "string" ? v : JSON.stringify(v);
    t.addEventListener("change", () => {
      let value = t.value;
      if (typeof v !== "string") { try { value = JSON.parse(t.value); } catch (e) { /* as text */ } }
      setProperty(path, value);
    });
    row.append(t);
  }
  if (fieldErrors[path]) {
    const e = document.createElement("div");
    e.className = "error";
    e.textContent = fieldErrors[path];
    box.append(e);
  }
  box.append(linkControls(node, p, path, label));
  return box;
}

// The links of one property (each with a button that removes it) and a menu that links it to
// a property of the same type on another processor, either way: "copy into" makes this
// property the source, "take from" the target (a two-way link is both).
function linkControls(node, p, path, label) {
  const links = state.workspace.links || [];
  const list = document.createElement("div");
  list.className = "links";
  for (const [from, to] of links) {
    if (from !== path && to !== path) continue;
    const item = document.createElement("div");
    item.className = "link";
    item.dataset.from = from;
    item.dataset.to = to;
    const text = document.createElement("span");
    text.textContent = from === path ? `→ ${to}` : `← ${from}`;
    text.title = from === path ? `This value is copied into ${to}` : `${from} is copied into this value`;
    const remove = document.createElement("button");
    remove.className = "unlink";
    remove.textContent = "✕";
    remove.title = "Remove this link";
    remove.addEventListener("click", () => edit({ op: "unlink", from, to }));
    item.append(text, remove);
    list.append(item);
  }
  const candidates = [];
  for (const other of state.nodes) {
    if (other.id === node.id) continue;
    for (const q of other.properties) {
      if (q.type === p.type) candidates.push(`${other.id}.${q.identifier}`);
    }
  }
  if (candidates.length) {
    const menu = document.createElement("select");
    menu.className = "linkTarget";
    menu.title = "Link this property to another processor's property of the same type";
    menu.innerHTML = "<option value=''>Link…</option>";
    for (const [direction, title] of [["to", "Copy this value into"], ["from", "Take this value from"]]) {
      const group = document.createElement("optgroup");
      group.label = title;
      for (const c of candidates) {
        const exists = links.some(([f, t]) => direction === "to" ? f === path && t === c
                                                                 : f === c && t === path);
        if (exists) continue;
        const opt = document.createElement("option");
        opt.value = `${direction}:${c}`;
        opt.textContent = c;
        group.append(opt);
      }
      if (group.children.length) menu.append(group);
    }
    menu.addEventListener("change", () => {
      if (!menu.value) return;
      const [direction, other] = [menu.value.slice(0, menu.value.indexOf(":")),
                                  menu.value.slice(menu.value.indexOf(":") + 1)];
      edit(direction === "to" ? { op: "link", from: path, to: other }
                              : { op: "link", from: other, to: path });
    });
    label.append(menu);
  }
  return list;
}

// The camera's fields; any change sends the whole camera as the fields show it (so that edits
// made before the server's answer came back are not undone by a stale copy).
function cameraEditor(path, camera) {
  const box = document.createElement("div");
  const inputs = {};
  const current = () => {
    const c = { projection: inputs.projection.value };
    for (const key of ["from", "to", "up"]) c[key] = inputs[key].map((f) => Number(f.value));
    for (const key of ["fovY", "height", "near", "far"])
      if (inputs[key].value !== "") c[key] = Number(inputs[key].value);  // absent: the default
    return c;
  };
  const update = () => setProperty(path, current());
  const projection = document.createElement("select");
  for (const o of ["perspective", "orthographic"]) {
    const opt = document.createElement("option");
    opt.value = o; opt.textContent = o; opt.selected = camera.projection === o;
    projection.append(opt);
  }
  projection.addEventListener("change", update);
  inputs.projection = projection;
  const first = document.createElement("div");
  first.className = "row";
  first.append(projection);
  box.append(first);
  for (const key of ["from", "to", "up"]) {
    const row = document.createElement("div");
    row.className = "row";
    const l = document.createElement("span");
    l.textContent = key;
    l.style.width = "40px";
    inputs[key] = camera[key].map((x) => number(+x.toFixed(4), "any", update));
    row.append(l, ...inputs[key]);
    box.append(row);
  }
  const row = document.createElement("div");
  row.className = "row";
  for (const key of ["fovY", "height", "near", "far"]) {
    const l = document.createElement("span");
    l.textContent = key;
    inputs[key] = number(camera[key] === undefined ? "" : camera[key], "any", update);
    row.append(l, inputs[key]);
  }
  box.append(row);
  return box;
}

// The colour maps a transfer function can name (modules/data/color_maps.cpp, docs/workspaces.md).
// The renderer samples each map 33 times; the page keeps every fourth sample (linear RGB), enough
// to draw a map's colour bar.
const COLOR_MAPS = {
  viridis: [[0.058, 0, 0.089], [0.063, 0.026, 0.199], [0.043, 0.085, 0.259], [0.025, 0.17, 0.272],
            [0.015, 0.281, 0.264], [0.021, 0.425, 0.216], [0.112, 0.585, 0.121],
            [0.418, 0.718, 0.03], [0.985, 0.8, 0.018]],
  magma: [[0, 0, 0.001], [0.012, 0.005, 0.062], [0.082, 0.006, 0.201], [0.226, 0.019, 0.221],
          [0.472, 0.038, 0.192], [0.796, 0.083, 0.125], [0.97, 0.248, 0.121],
          [0.993, 0.554, 0.248], [0.971, 0.981, 0.522]],
  coolWarm: [[0.043, 0.073, 0.528], [0.122, 0.224, 0.823], [0.268, 0.434, 0.99],
             [0.483, 0.629, 0.946], [0.724, 0.719, 0.715], [0.91, 0.549, 0.412],
             [0.904, 0.316, 0.194], [0.721, 0.114, 0.071], [0.456, 0.001, 0.02]],
  grey: [[0, 0, 0], [0.014, 0.014, 0.014], [0.051, 0.051, 0.051], [0.116, 0.116, 0.116],
         [0.214, 0.214, 0.214], [0.349, 0.349, 0.349], [0.523, 0.523, 0.523],
         [0.739, 0.739, 0.739], [1, 1, 1]],
  electrostatics: [[1, 0, 0], [1, 0.051, 0.051], [1, 0.214, 0.214], [1, 0.523, 0.523], [1, 1, 1],
                   [0.523, 0.523, 1], [0.214, 0.214, 1], [0.051, 0.051, 1], [0, 0, 1]],
};

// Piecewise linear through [x, ...y] rows (ascending x), ends held.
function interpolate(rows, x) {
  if (!rows.length) return null;
  if (x <= rows[0][0]) return rows[0].slice(1);
  for (let i = 1; i < rows.length; ++i) {
    if (x > rows[i][0]) continue;
    const a = rows[i - 1], b = rows[i], span = b[0] - a[0];
    const t = span > 0 ? (x - a[0]) / span : 1;
    return a.slice(1).map((y, k) => y + t * (b[k + 1] - y));
  }
  return rows[rows.length - 1].slice(1);
}

// A map this page does not know (a newer server's) draws grey.
function colorMapAt(name, t) {
  const stops = COLOR_MAPS[name] || [[0.5, 0.5, 0.5]];
  return interpolate(stops.map((c, i) => [i / Math.max(1, stops.length - 1), ...c]), t);
}

// The volume whose values a processor's transfer function colours: one on a single (not multi)
// volume inport, the last connected one (StreamTubes colours by its scalars when they are
// connected, else by its vectors' speed). A mesh's scalars, a multi inport's several volumes (the
// compositor's) and a legend's map have no histogram to show.
function histogramPort(node) {
  let port = null;
  for (const inport of node.inports || []) {
    if (inport.type !== "Volume" || inport.multi) continue;
    const inbound = state.workspace.connections.find(([, to]) => to === `${node.id}.${inport.id}`);
    if (inbound) port = inbound[0];
  }
  return port;
}

// The transfer-function editor, for both forms a workspace stores (docs/workspaces.md): control
// points [value, r, g, b, opacity], or a named colour map over a range with opacity points
// [value, opacity] (none: opaque). The chooser picks a map, or turns a map into points to edit
// one by one. The canvas shows the colours as a bar and the opacity as a curve over the histogram
// of the volume the processor colours: drag a point; double-click empty space to add one;
// right-click a point to delete it; click a point of a point list to pick its colour.
function transferFunctionEditor(node, path, tf) {
  let current = JSON.parse(JSON.stringify(tf));
  const isPreset = typeof current.preset === "string";
  // The points the canvas edits, and where each keeps its opacity.
  const points = () => isPreset ? current.alpha || [] : current.points;
  const A = isPreset ? 1 : 4;
  const box = document.createElement("div");
  box.className = "tf";
  const chooser = document.createElement("select");
  chooser.className = "preset";
  chooser.title = "A named colour map, or a list of points";
  const known = !isPreset || current.preset in COLOR_MAPS;
  const names = [...Object.keys(COLOR_MAPS), ...(known ? [] : [current.preset])];
  for (const name of [...names, ...(known ? ["points"] : [])]) {
    const opt = document.createElement("option");
    opt.value = name;
    opt.textContent = name !== "points" ? name : isPreset ? "points (from this map)" : "points";
    opt.selected = name === (isPreset ? current.preset : "points");
    chooser.append(opt);
  }
  // The other form needs the other editor: rebuilt once the server has the value.
  chooser.addEventListener("change", () => {
    commit(chooser.value === "points" ? asPoints() : asPreset(chooser.value), true);
  });
  const canvas = document.createElement("canvas");
  canvas.width = 340; canvas.height = 120;
  const colour = document.createElement("input");
  colour.type = "color";
  colour.title = "colour of the selected point";
  colour.hidden = isPreset;
  const lo = number(tf.range[0], "any", (x) => commit({ ...current, range: [x, current.range[1]] }));
  const hi = number(tf.range[1], "any", (x) => commit({ ...current, range: [current.range[0], x] }));
  lo.className = "rangeLow"; hi.className = "rangeHigh";
  const row = document.createElement("div");
  row.className = "row";
  row.append(chooser, "range", lo, hi, colour);
  const hint = document.createElement("div");
  hint.className = "hint";
  hint.textContent = isPreset ? "The curve is the opacity: double-click to add a point, " +
                                "right-click to remove one (none: opaque)."
                              : "Double-click to add a point, right-click to remove one, " +
                                "click one to pick its colour.";
  box.append(row, canvas, hint);
  let histogram = null, active = -1, dragging = false;
  const port = histogramPort(node);
  if (port) {
    api("GET", `/api/histogram?port=${encodeURIComponent(port)}`)
      .then((h) => { histogram = h; paint(); }).catch(() => {});
  }
  const BAR = 12;  // the colour bar's height at the bottom
  const span = () => (current.range[1] - current.range[0]) || 1;
  const px = (value) => ((value - current.range[0]) / span()) * canvas.width;
  const bottom = canvas.height - BAR - 4;  // opacity 0
  const tall = canvas.height - BAR - 10;   // opacity 0 to 1
  const py = (alpha) => bottom - alpha * tall;
  const toValue = (x) => current.range[0] + x / canvas.width * span();
  const toAlpha = (y) => Math.min(1, Math.max(0, (bottom - y) / tall));
  const colourAt = (value) => isPreset
    ? colorMapAt(current.preset, (value - current.range[0]) / span())
    : (interpolate(current.points, value) || [0, 0, 0]).slice(0, 3);
  const alphaAt = (value) => points().length
    ? interpolate(points().map((p) => [p[0], p[A]]), value)[0] : 1;
  // A colour map's points: its colours at each of its samples and each opacity point.
  function asPoints() {
    const stops = COLOR_MAPS[current.preset].length;
    const values = [...Array(stops).keys()].map((i) => current.range[0] + span() * i / (stops - 1));
    for (const [v] of points()) if (!values.includes(v)) values.push(v);
    values.sort((a, b) => a - b);
    return { range: current.range, points: values.map((v) => [v, ...colourAt(v), alphaAt(v)]) };
  }
  // A named map over the same range with the same opacity (a point list's opacity at its points).
  function asPreset(name) {
    const next = { preset: name, range: current.range };
    const alpha = points().map((p) => [p[0], p[A]]);
    if (alpha.some(([, a]) => a !== 1)) next.alpha = alpha;
    return next;
  }
  function paint() {
    const g = canvas.getContext("2d");
    g.clearRect(0, 0, canvas.width, canvas.height);
    if (histogram && histogram.counts) {
      const max = Math.max(...histogram.counts.map((c) => Math.log1p(c))) || 1;
      const [h0, h1] = histogram.range;
      g.fillStyle = "#d8dce6";
      histogram.counts.forEach((c, i) => {
        const v0 = h0 + (h1 - h0) * i / histogram.counts.length;
        const v1 = h0 + (h1 - h0) * (i + 1) / histogram.counts.length;
        const hgt = Math.log1p(c) / max * tall;
        g.fillRect(px(v0), bottom - hgt, Math.max(1, px(v1) - px(v0)), hgt);
      });
    }
    for (let x = 0; x < canvas.width; x += 2) {
      g.fillStyle = toHex(colourAt(toValue(x + 1)));
      g.fillRect(x, canvas.height - BAR, 2, BAR);
    }
    g.strokeStyle = "#333";
    g.setLineDash(points().length ? [] : [4, 3]);
    g.beginPath();
    g.moveTo(0, py(alphaAt(current.range[0])));
    points().forEach((p) => g.lineTo(px(p[0]), py(p[A])));
    g.lineTo(canvas.width, py(alphaAt(current.range[1])));
    g.stroke();
    g.setLineDash([]);
    points().forEach((p, i) => {
      g.fillStyle = isPreset ? "#fff" : toHex(p.slice(1, 4));
      g.strokeStyle = i === active ? "#2f6fed" : "#333";
      g.lineWidth = i === active ? 3 : 1;
      g.beginPath();
      g.arc(px(p[0]), py(p[A]), 6, 0, 2 * Math.PI);
      g.fill();
      g.stroke();
    });
    g.lineWidth = 1;
  }
  function pointAt(ev) {
    const r = canvas.getBoundingClientRect();
    const x = (ev.clientX - r.left) * canvas.width / r.width, y = (ev.clientY - r.top) * canvas.height / r.height;
    return { x, y, index: points().findIndex((p) => Math.hypot(px(p[0]) - x, py(p[A]) - y) < 8) };
  }
  // A copy of the current function with its points replaced.
  function withPoints(list) {
    const next = JSON.parse(JSON.stringify(current));
    if (!isPreset) next.points = list;
    else if (list.length) next.alpha = list;
    else delete next.alpha;
    return next;
  }
  function commit(next, rebuild) {
    current = next;
    paint();
    setProperty(path, next).then(() => { if (rebuild) drawProperties(true); });
  }
  canvas.addEventListener("mousedown", (ev) => {
    const hit = pointAt(ev);
    if (ev.button === 0 && hit.index >= 0) {
      active = hit.index;
      dragging = true;
      if (!isPreset) colour.value = toHex(points()[active].slice(1, 4));
      paint();
    }
  });
  canvas.addEventListener("mousemove", (ev) => {
    if (!dragging || active < 0) return;
    const hit = pointAt(ev), list = points();
    const p = list[active];
    const left = active > 0 ? list[active - 1][0] : -Infinity;
    const right = active < list.length - 1 ? list[active + 1][0] : Infinity;
    p[0] = Math.min(right, Math.max(left, toValue(hit.x)));
    p[A] = toAlpha(hit.y);
    paint();
  });
  canvas.addEventListener("mouseup", () => {
    if (dragging) { dragging = false; commit(current); }
  });
  canvas.addEventListener("dblclick", (ev) => {
    const hit = pointAt(ev);
    if (hit.index >= 0) return;
    const value = toValue(hit.x), list = JSON.parse(JSON.stringify(points()));
    let i = list.findIndex((p) => p[0] > value);
    if (i < 0) i = list.length;
    const alpha = toAlpha(hit.y);
    list.splice(i, 0, isPreset ? [value, alpha] : [value, ...colourAt(value), alpha]);
    active = i;
    commit(withPoints(list));
  });
  canvas.addEventListener("contextmenu", (ev) => {
    ev.preventDefault();
    const hit = pointAt(ev);
    if (hit.index < 0 || (!isPreset && points().length <= 1)) return;
    const list = JSON.parse(JSON.stringify(points()));
    list.splice(hit.index, 1);
    active = -1;
    commit(withPoints(list));
  });
  colour.addEventListener("change", () => {
    if (active < 0 || isPreset) return;
    const list = JSON.parse(JSON.stringify(points()));
    list[active].splice(1, 3, ...fromHex(colour.value));
    commit(withPoints(list));
  });
  paint();
  return box;
}

let shownFor = null;
function drawProperties(force) {
  const pane = $("properties");
  const id = selected.size === 1 ? [...selected][0] : null;
  const node = id && state.nodes.find((n) => n.id === id);
  const key = node ? JSON.stringify([node.id, node.properties.map((p) => p.value), fieldErrors,
                                     state.workspace.links]) : null;
  if (!force && key === shownFor) return;
  if (!force && sliderHeld) return;
  // Do not rebuild the panel under a field being typed in.
  if (!force && pane.contains(document.activeElement) && document.activeElement.tagName === "INPUT" &&
      document.activeElement.type !== "range" && key && shownFor && JSON.parse(shownFor)[0] === id) return;
  shownFor = key;
  pane.replaceChildren();
  if (!node) {
    pane.innerHTML = "<div class='hint'>Select a processor to edit its properties.</div>";
    return;
  }
  const h = document.createElement("h3");
  h.textContent = `${node.id} · ${node.name}`;
  const help = document.createElement("div");
  help.className = "help";
  help.textContent = node.help;
  pane.append(h, help);
  if (node.error) {
    const e = document.createElement("div");
    e.className = "prop error";
    e.textContent = node.error;
    pane.append(e);
  }
  for (const p of node.properties) pane.append(propertyEditor(node, p));
}

// --- Preview ----------------------------------------------------------------------------------

let shownRender = -1;
function drawPreview() {
  const select = $("previewPort");
  const ports = [];
  for (const n of state.nodes)
    for (const o of n.outports || []) if (o.type === "Image") ports.push(`${n.id}.${o.id}`);
  const options = ports.join("|");
  if (select.dataset.options !== options || select.value !== state.preview.port) {
    select.replaceChildren();
    for (const p of ports) {
      const opt = document.createElement("option");
      opt.value = p; opt.textContent = p; opt.selected = p === state.preview.port;
      select.append(opt);
    }
    select.dataset.options = options;
  }
  drawProgress();
  if (state.preview.error) say(state.preview.error, true);
  // Only an image that exists: after a render (0 is none yet) whose producer ran (one with an
  // inport left open does not).
  const port = state.preview.port;
  const producer = port && state.nodes.find((n) => n.id === port.slice(0, port.indexOf(".")));
  if (state.preview.number !== shownRender && state.preview.number > 0 && !state.preview.error &&
      producer && producer.valid) {
    shownRender = state.preview.number;
    $("preview").src = `/api/preview.png?token=${encodeURIComponent(token)}&n=${shownRender}`;
    $("preview").dataset.render = shownRender;
  }
}

// The render's progress: the processor running now (state.preview.running: its index in the
// render's plan, and how long it and the whole render had run when the state was taken), the
// time ticking on here between states, Cancel while it runs, and Render after a cancel.
let runningSince = { state: null, at: 0 };  // the state whose running times hold at `at`
let renderShown = { number: -1, ms: 0 };    // the time shown never counts back in one render
let lastPoll = 0;

function runningElapsed() {
  const running = state.preview.running;
  if (!running) return { node: 0, render: 0 };
  if (runningSince.state !== state) runningSince = { state, at: performance.now() };
  const since = performance.now() - runningSince.at;
  let render = running.renderElapsedMs + since;
  if (renderShown.number === state.preview.number) render = Math.max(render, renderShown.ms);
  renderShown = { number: state.preview.number, ms: render };
  return { node: running.elapsedMs + since, render };
}

const seconds = (ms) => `${(ms / 1000).toFixed(1)} s`;
// A processor's own progress, where it reports one (the compositor's resolve, by bands of rows).
const stageText = (running) => running.stage === undefined ? "" :
  `, ${running.stage} ${Math.round(running.fraction * 100)} %`;

function drawProgress() {
  const preview = state.preview, running = preview.running;
  const status = $("previewStatus");
  if (preview.error) status.textContent = "error";
  else if (running) status.textContent = `Rendering ${running.id} (${running.type}), ` +
                                         `${running.index} of ${running.count}` +
                                         stageText(running) + " — " +
                                         seconds(runningElapsed().render);
  else if (preview.pending) status.textContent = "rendering…";
  else if (preview.cancelled) status.textContent = "Render cancelled";
  else status.textContent = "";
  status.title = preview.error ||
                 (running ? `${running.id} has run ${seconds(runningElapsed().node)}` : "");
  $("cancelRender").hidden = !running;
  $("render").hidden = !(preview.cancelled && !running && !preview.pending);
}

// While a render runs: the elapsed times tick, and the state is asked for now and then in case
// no change event comes between processors.
function tickProgress() {
  if (!state || !state.preview.running) return;
  drawProgress();
  const id = state.preview.running.id, node = state.nodes.find((n) => n.id === id);
  const g = $("nodes").querySelector(`g.node[data-id="${CSS.escape(id)}"]`);
  if (g && node) drawNodeStatus(g, node);
  const now = performance.now();
  if (now - runningSince.at > 1000 && now - lastPoll > 1000) { lastPoll = now; refresh(); }
}

// The view the preview's drags move: the first processor with the view role (a
// FragmentCollector, or a plugin's view), as the server reports it.
function collectorId() {
  const n = state.nodes.find((x) => (x.roles || []).includes("view"));
  return n ? n.id : null;
}

function setupPreview() {
  $("previewPort").addEventListener("change", () => edit({ op: "preview", port: $("previewPort").value }));
  $("cancelRender").addEventListener("click", () => post("/api/cancel"));
  $("render").addEventListener("click", () => post("/api/render"));
  setInterval(tickProgress, 100);
  const img = $("preview");
  let last = null, inFlight = false, pending = null;
  async function send(request) {
    if (inFlight) { pending = request; return; }  // the newest motion supersedes queued ones
    inFlight = true;
    try { show(await api("POST", "/api/camera", request)); } catch (e) { say(e.message, true); }
    inFlight = false;
    if (pending) { const p = pending; pending = null; send(p); }
  }
  img.addEventListener("mousedown", (ev) => {
    ev.preventDefault();
    last = { x: ev.clientX, y: ev.clientY, pan: ev.shiftKey, acc: { x: 0, y: 0 } };
  });
  window.addEventListener("mousemove", (ev) => {
    if (!last) return;
    const id = collectorId();
    if (!id) return;
    const dx = ev.clientX - last.x, dy = ev.clientY - last.y;
    last.x = ev.clientX; last.y = ev.clientY;
    last.acc.x += dx; last.acc.y += dy;
    const h = img.getBoundingClientRect().height || 1;
    const request = last.pan ? { id, action: "pan", dx: -last.acc.x / h, dy: last.acc.y / h }
                             : { id, action: "orbit", dx: -last.acc.x * 0.4, dy: last.acc.y * 0.4 };
    if (!inFlight) last.acc = { x: 0, y: 0 };
    else return;
    send(request);
  });
  window.addEventListener("mouseup", () => {
    if (!last) return;
    last = null;
    const id = collectorId();
    if (id) send({ id, action: "release" });
  });
  $("fit").addEventListener("click", () => {
    const id = collectorId();
    if (id) send({ id, action: "fit" });
  });
  img.addEventListener("wheel", (ev) => {
    ev.preventDefault();
    const id = collectorId();
    if (id) send({ id, action: "zoom", factor: Math.exp(ev.deltaY * 0.001) });
  }, { passive: false });
}

// --- State ------------------------------------------------------------------------------------

function redraw() {
  if (!state) return;
  drawGraph();
  drawProperties(false);
}

// Requests overlap (each change event starts a refresh, and a render publishes many changes),
// and their answers can come back out of order: a state older than the one shown is dropped,
// or a node just removed would come back and stay until the next change.
function show(next) {
  if (state && next.change < state.change) return;
  state = next;
  for (const id of [...selected]) if (!state.nodes.some((n) => n.id === id)) selected.delete(id);
  $("file").textContent = state.file;
  $("dirty").textContent = state.dirty ? " ●" : "";
  document.title = (state.dirty ? "● " : "") + state.file + " — Strata editor";
  $("undo").disabled = !state.canUndo;
  $("redo").disabled = !state.canRedo;
  if (!drag) redraw();
  drawPreview();
}

async function refresh() {
  try { show(await api("GET", "/api/state")); } catch (e) { say(e.message, true); }
}

async function main() {
  for (const t of await api("GET", "/api/processors")) types[t.type] = t;
  buildPalette();
  $("search").addEventListener("input", buildPalette);
  $("save").addEventListener("click", () => save(""));
  $("saveAs").addEventListener("click", () => {
    const name = prompt("Save as (a .json name in the workspace's folder):", "");
    if (name) save(name);
  });
  $("undo").addEventListener("click", undo);
  $("redo").addEventListener("click", redo);
  setupGraph();
  setupKeys();
  setupSliders();
  setupPreview();
  await refresh();
  fitGraph();
  const events = new EventSource(`/api/events?token=${encodeURIComponent(token)}`);
  let seen = -1;
  events.addEventListener("change", (ev) => {
    const n = JSON.parse(ev.data).change;
    if (n !== seen) { seen = n; refresh(); }
  });
  // The stream retries by itself; the state request says whether the server is gone.
  events.addEventListener("error", () => refresh());
  window.addEventListener("beforeunload", (ev) => { if (state && state.dirty) ev.preventDefault(); });
}

main().catch((e) => say(e.message, true));
