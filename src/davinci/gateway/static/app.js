// The DAvinCi page: reads the REST API with the page's cookie and refreshes every second.
"use strict";

const API = "/api/v1";
const WRITE_HEADERS = { "X-Requested-With": "davinci-page" };

async function api(path, options = {}) {
  const response = await fetch(API + path, options);
  const body = await response.json();
  if (!response.ok) throw new Error(body.error || response.statusText);
  return body;
}

function cell(row, text) {
  const td = row.insertCell();
  td.textContent = text;
  return td;
}

function fill(tableId, items, addRow) {
  const body = document.querySelector(`#${tableId} tbody`);
  body.replaceChildren();
  for (const item of items) addRow(body.insertRow(), item);
}

const when = (seconds) => new Date(seconds * 1000).toISOString().replace("T", " ").slice(0, 19);

async function showRobotsAndBags() {
  const [{ robots }, { bags }] = await Promise.all([api("/robots"), api("/bags")]);
  fill("robots", robots, (row, robot) => {
    cell(row, robot.name);
    cell(row, robot.bags);
    cell(row, when(robot.last_bag_end));
  });
  fill("bags", bags, (row, bag) => {
    cell(row, bag.bag_id);
    cell(row, bag.robot);
    cell(row, when(bag.start));
    cell(row, `${(bag.end - bag.start).toFixed(1)} s`);
    cell(row, `${(bag.size / 1e6).toFixed(2)} MB`);
    cell(row, bag.uploader);
  });
}

async function showJobs() {
  const { jobs } = await api("/jobs");
  fill("jobs", jobs.slice().reverse(), (row, job) => {
    row.dataset.jobId = job.job_id;
    row.className = `job ${job.state_name}`;
    cell(row, job.job_id);
    cell(row, job.map_name);
    cell(row, job.state_name);
    const bar = document.createElement("progress");
    bar.max = 1;
    bar.value = job.progress;
    cell(row, "").append(bar, ` ${Math.round(job.progress * 100)} %`);
    cell(row, job.message);
  });
}

// Where a version came from: the version it refines (or "built anew") and the bags it added.
function lineage(info) {
  const bags = `${info.bag_ids.length} bag${info.bag_ids.length === 1 ? "" : "s"}`;
  return info.base_map ? `refines ${info.base_map} with ${bags}` : `built anew from ${bags}`;
}

async function showMaps() {
  const { maps } = await api("/maps");
  const latest = new Map();
  for (const info of maps) latest.set(info.name, info);  // oldest first: the last one wins
  const container = document.getElementById("maps");
  const shown = [...latest.values()].map((info) => `${info.name}@${info.version}`).join(",");
  if (container.dataset.shown === shown) return;  // keep the images; nothing new
  container.dataset.shown = shown;
  container.replaceChildren();
  if (latest.size === 0) {
    container.innerHTML = '<p class="empty">No maps yet.</p>';
    return;
  }
  for (const info of latest.values()) {
    const figure = document.createElement("figure");
    figure.className = "map";
    figure.dataset.map = info.name;
    figure.dataset.version = info.version;
    const image = document.createElement("img");
    image.alt = `map ${info.name} version ${info.version}`;
    image.src = `${API}/maps/${encodeURIComponent(info.name)}.png?version=${info.version}`;
    const caption = document.createElement("figcaption");
    caption.textContent = `${info.name} v${info.version}: ${info.width}×${info.height} cells at ` +
      `${info.resolution.toFixed(3)} m, robots ${info.robots.join(", ")}; ` +
      lineage(info);
    const link = document.createElement("a");
    link.href = `${API}/maps/${encodeURIComponent(info.name)}.zip?version=${info.version}`;
    link.textContent = " (map_server zip)";
    caption.append(link);
    const frame = document.createElement("div");
    frame.className = "map-frame";
    frame.append(image, planOverlay(info));
    figure.append(frame, caption);
    container.append(figure);
  }
}

// Two clicks on a map: the first sets the start, the second the goal; the plan is drawn between.
const SVG = "http://www.w3.org/2000/svg";

function svgElement(name, attributes) {
  const element = document.createElementNS(SVG, name);
  for (const [key, value] of Object.entries(attributes)) element.setAttribute(key, value);
  return element;
}

function planOverlay(info) {
  // One image pixel per cell, north up: pixel (u, v) is map point (x0 + u r, y0 + (h - v) r).
  const r = info.resolution, x0 = info.origin.position.x, y0 = info.origin.position.y;
  const toPixel = ([x, y]) => [(x - x0) / r, info.height - (y - y0) / r];
  const overlay = svgElement("svg", { class: "plan", viewBox: `0 0 ${info.width} ${info.height}` });
  let start = null;
  overlay.addEventListener("click", async (event) => {
    const box = overlay.getBoundingClientRect();
    const u = (event.clientX - box.left) * info.width / box.width;
    const v = (event.clientY - box.top) * info.height / box.height;
    const point = [x0 + u * r, y0 + (info.height - v) * r];
    const figure = overlay.closest("figure");
    if (start === null) {
      start = point;
      overlay.replaceChildren(svgElement("circle", { cx: u, cy: v, r: 4, class: "start" }));
      figure.dataset.planStatus = "start";
      return;
    }
    const body = JSON.stringify({ start, goal: point, version: info.version });
    start = null;
    overlay.append(svgElement("rect", { x: u - 4, y: v - 4, width: 8, height: 8, class: "goal" }));
    try {
      const plan = await api(`/maps/${encodeURIComponent(info.name)}/plan`, {
        method: "POST", body, headers: { ...WRITE_HEADERS, "Content-Type": "application/json" },
      });
      const points = plan.path.map((pose) => toPixel(pose).join(",")).join(" ");
      overlay.append(svgElement("polyline", { points, class: "path" }));
      figure.dataset.planPoints = plan.path.length;
      figure.dataset.planStatus = `${plan.length.toFixed(2)} m`;
    } catch (error) {
      figure.dataset.planStatus = `no plan: ${error.message}`;
    }
  });
  return overlay;
}

async function upload(event) {
  event.preventDefault();
  const status = document.getElementById("upload-status");
  const file = document.getElementById("upload-file").files[0];
  const query = new URLSearchParams({ robot: document.getElementById("upload-robot").value });
  if (document.getElementById("upload-build").checked) query.set("build", "1");
  const mapName = document.getElementById("upload-map").value.trim();
  if (mapName) query.set("map", mapName);
  status.className = "";
  status.textContent = `uploading ${file.name} (${(file.size / 1e6).toFixed(2)} MB)…`;
  try {
    const answer = await api(`/bags?${query}`, { method: "POST", body: file, headers: WRITE_HEADERS });
    status.dataset.bagId = answer.bag.bag_id;
    status.textContent = `${answer.created ? "stored" : "already stored"} as bag ` +
      `${answer.bag.bag_id}` + (answer.job_id ? `; map job ${answer.job_id} queued` : "");
    refresh();
  } catch (error) {
    status.className = "error";
    status.textContent = `upload refused: ${error.message}`;
  }
}

async function refresh() {
  try {
    await Promise.all([showRobotsAndBags(), showJobs(), showMaps()]);
    document.body.dataset.loaded = "true";
  } catch (error) {
    document.getElementById("who").textContent = `cannot reach the API: ${error.message}`;
  }
}

document.getElementById("upload-form").addEventListener("submit", upload);
refresh();
setInterval(refresh, 1000);
