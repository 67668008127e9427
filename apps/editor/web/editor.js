// The Strata node editor (strata edit): a graph of the network held by the server, the
// properties of the selected processor, and a live preview. Every edit is a request to the
// server, which applies it with the engine's own calls; the page only shows the state the
// server sends back (GET /api/state, refreshed on each server-sent "change" event).
"use strict";

const token = new URLSearchParams(location.search).get("token") || "";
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

async function api(method, path, body) {
  const response = await fetch(path, {
    method, headers: { "X-Strata-Token": token, "Content-Type": "application/json" },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const data = await response.json();
  if (!response.ok) throw new Error(data.error || response.statusText);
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
// of the view if the graph is empty), so that nodes never land on each other.
function addNode(type) {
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
  edit({ op: "add", type, x: Math.round(x), y: Math.round(y) });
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
  return node.error ? "failed: " + node.error.slice(0, 28) + "…"
       : node.milliseconds !== undefined ? `${node.milliseconds.toFixed(1)} ms`
       : node.valid ? "" : "not run";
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
      g.classList.toggle("failed", !!node.error);
      const foot = g.querySelector("text.foot");
      foot.textContent = footerText(node);
      foot.setAttribute("class", "foot " + (node.error ? "error" : "time"));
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
    if (node.error) g.classList.add("failed");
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
    const foot = svg("text", { x: 8, y: h - 7, class: "foot " + (node.error ? "error" : "time") }, g);
    foot.textContent = footerText(node);
    head.addEventListener("mousedown", (ev) => startMove(ev, node.id));
    g.querySelector("rect.body").addEventListener("mousedown", (ev) => startMove(ev, node.id));
  }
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
      $("viewport").setAttribute("transform", `translate(${view.x},${view.y}) scale(${view.k})`);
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
    const k = Math.min(3, Math.max(0.2, view.k * Math.exp(-ev.deltaY * 0.0015)));
    view.x = mx - (mx - view.x) * (k / view.k);
    view.y = my - (my - view.y) * (k / view.k);
    view.k = k;
    $("viewport").setAttribute("transform", `translate(${view.x},${view.y}) scale(${view.k})`);
  }, { passive: false });
}

// Shows every node (on load).
function fitView() {
  const all = Object.values(layout);
  if (!all.length) return;
  const rect = $("graph").getBoundingClientRect();
  const x0 = Math.min(...all.map((l) => l.pos.x)), y0 = Math.min(...all.map((l) => l.pos.y));
  const x1 = Math.max(...all.map((l) => l.pos.x + NODE_W));
  const y1 = Math.max(...all.map((l) => l.pos.y + nodeHeight(l.node)));
  view.k = Math.min(1.2, Math.max(0.75, Math.min((rect.width - 40) / (x1 - x0), (rect.height - 40) / (y1 - y0))));
  view.x = 20 - x0 * view.k;
  view.y = 20 - y0 * view.k;
  $("viewport").setAttribute("transform", `translate(${view.x},${view.y}) scale(${view.k})`);
}

// --- Keys: delete, copy, paste, undo, redo, save ----------------------------------------------

function setupKeys() {
  window.addEventListener("keydown", async (ev) => {
    const inField = ["INPUT", "SELECT", "TEXTAREA"].includes(document.activeElement.tagName);
    const mod = ev.ctrlKey || ev.metaKey;
    if (mod && ev.key.toLowerCase() === "s") { ev.preventDefault(); save(""); return; }
    if (inField) return;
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

async function undo() {
  try { show(await api("POST", "/api/undo")); say(""); } catch (e) { say(e.message, true); }
}
async function redo() {
  try { show(await api("POST", "/api/redo")); say(""); } catch (e) { say(e.message, true); }
}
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
    slider.addEventListener("input", () => { field.value = slider.value; });
    slider.addEventListener("change", () => setProperty(path, Number(slider.value)));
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

// The transfer-function editor: control points (value, opacity) over the histogram of the
// volume the processor's input receives. Drag a point; double-click empty space to add one;
// right-click a point to delete it; click a point to pick its colour.
function transferFunctionEditor(node, path, tf) {
  const box = document.createElement("div");
  box.className = "tf";
  const canvas = document.createElement("canvas");
  canvas.width = 340; canvas.height = 120;
  const colour = document.createElement("input");
  colour.type = "color";
  colour.title = "colour of the selected point";
  const lo = number(tf.range[0], "any", (x) => commit({ ...current, range: [x, current.range[1]] }));
  const hi = number(tf.range[1], "any", (x) => commit({ ...current, range: [current.range[0], x] }));
  const row = document.createElement("div");
  row.className = "row";
  row.append("range", lo, hi, colour);
  box.append(canvas, row);
  let current = JSON.parse(JSON.stringify(tf));
  let histogram = null, active = -1, dragging = false;
  const inbound = state.workspace.connections.find(([, to]) => to.startsWith(node.id + "."));
  if (inbound) {
    api("GET", `/api/histogram?port=${encodeURIComponent(inbound[0])}`).then((h) => { histogram = h; paint(); })
      .catch(() => {});
  }
  const span = () => (current.range[1] - current.range[0]) || 1;
  const px = (value) => ((value - current.range[0]) / span()) * canvas.width;
  const py = (alpha) => canvas.height - 6 - alpha * (canvas.height - 12);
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
        const hgt = Math.log1p(c) / max * (canvas.height - 12);
        g.fillRect(px(v0), canvas.height - 6 - hgt, Math.max(1, px(v1) - px(v0)), hgt);
      });
    }
    g.strokeStyle = "#333";
    g.beginPath();
    current.points.forEach((p, i) => (i ? g.lineTo : g.moveTo).call(g, px(p[0]), py(p[4])));
    g.stroke();
    current.points.forEach((p, i) => {
      g.fillStyle = toHex(p.slice(1, 4));
      g.strokeStyle = i === active ? "#2f6fed" : "#333";
      g.lineWidth = i === active ? 3 : 1;
      g.beginPath();
      g.arc(px(p[0]), py(p[4]), 6, 0, 2 * Math.PI);
      g.fill();
      g.stroke();
    });
    g.lineWidth = 1;
  }
  function pointAt(ev) {
    const r = canvas.getBoundingClientRect();
    const x = (ev.clientX - r.left) * canvas.width / r.width, y = (ev.clientY - r.top) * canvas.height / r.height;
    return { x, y, index: current.points.findIndex((p) => Math.hypot(px(p[0]) - x, py(p[4]) - y) < 8) };
  }
  const toValue = (x) => current.range[0] + x / canvas.width * span();
  const toAlpha = (y) => Math.min(1, Math.max(0, (canvas.height - 6 - y) / (canvas.height - 12)));
  function commit(next) { current = next; paint(); setProperty(path, next); }
  canvas.addEventListener("mousedown", (ev) => {
    const hit = pointAt(ev);
    if (ev.button === 0 && hit.index >= 0) {
      active = hit.index;
      dragging = true;
      colour.value = toHex(current.points[active].slice(1, 4));
      paint();
    }
  });
  canvas.addEventListener("mousemove", (ev) => {
    if (!dragging || active < 0) return;
    const hit = pointAt(ev);
    const p = current.points[active];
    const left = active > 0 ? current.points[active - 1][0] : -Infinity;
    const right = active < current.points.length - 1 ? current.points[active + 1][0] : Infinity;
    p[0] = Math.min(right, Math.max(left, toValue(hit.x)));
    p[4] = toAlpha(hit.y);
    paint();
  });
  canvas.addEventListener("mouseup", () => {
    if (dragging) { dragging = false; commit(current); }
  });
  canvas.addEventListener("dblclick", (ev) => {
    const hit = pointAt(ev);
    if (hit.index >= 0) return;
    const value = toValue(hit.x);
    const next = JSON.parse(JSON.stringify(current));
    let i = next.points.findIndex((p) => p[0] > value);
    if (i < 0) i = next.points.length;
    const near = next.points[Math.max(0, i - 1)] || [value, 1, 1, 1, 0];
    next.points.splice(i, 0, [value, near[1], near[2], near[3], toAlpha(hit.y)]);
    active = i;
    commit(next);
  });
  canvas.addEventListener("contextmenu", (ev) => {
    ev.preventDefault();
    const hit = pointAt(ev);
    if (hit.index < 0 || current.points.length <= 1) return;
    const next = JSON.parse(JSON.stringify(current));
    next.points.splice(hit.index, 1);
    active = -1;
    commit(next);
  });
  colour.addEventListener("change", () => {
    if (active < 0) return;
    const next = JSON.parse(JSON.stringify(current));
    const [r, g, b] = fromHex(colour.value);
    next.points[active].splice(1, 3, r, g, b);
    commit(next);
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
  const status = $("previewStatus");
  status.textContent = state.preview.error ? "error" : state.preview.pending ? "rendering…" : "";
  status.title = state.preview.error || "";
  if (state.preview.error) say(state.preview.error, true);
  if (state.preview.number !== shownRender && !state.preview.error && state.preview.port) {
    shownRender = state.preview.number;
    $("preview").src = `/api/preview.png?token=${encodeURIComponent(token)}&n=${shownRender}`;
    $("preview").dataset.render = shownRender;
  }
}

function collectorId() {
  const n = state.nodes.find((x) => x.type === "FragmentCollector");
  return n ? n.id : null;
}

function setupPreview() {
  $("previewPort").addEventListener("change", () => edit({ op: "preview", port: $("previewPort").value }));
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

function show(next) {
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
  setupPreview();
  await refresh();
  fitView();
  const events = new EventSource(`/api/events?token=${encodeURIComponent(token)}`);
  let seen = -1;
  events.addEventListener("change", (ev) => {
    const n = JSON.parse(ev.data).change;
    if (n !== seen) { seen = n; refresh(); }
  });
  window.addEventListener("beforeunload", (ev) => { if (state && state.dirty) ev.preventDefault(); });
}

main().catch((e) => say(e.message, true));
