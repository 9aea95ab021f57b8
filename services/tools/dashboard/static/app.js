// The classroom page: cards kept live from the server's event feed, the
// teacher's controls, and the sessions list. Every text goes in through
// textContent: nothing from the bus is ever parsed as markup.
"use strict";

const SVG = "http://www.w3.org/2000/svg";
const STRIP_SEC = 60;
const STALE_SEC = 3;  // the engagement service ignores observations older than 2 s
const TRIGGERS = {
  hand_raised: "hand raised", face_absent: "face not seen", no_answer: "no answer",
  head_turned: "looked away", no_movement: "very still", struggling: "finding it hard",
};
const SERVICES = {
  sensing: "camera (sensing)", engagement: "engagement", quiz: "quiz", speech_out: "voice (speech-out)",
  speech_in: "listening (speech-in)", marty: "motors (marty)", logger: "recording (logger)",
};
const STATES = {
  idle: "starting", asking: "asking", waiting: "waiting for an answer", feedback: "giving feedback", finished: "finished",
  conversing: "talking with the child",
};

const robots = new Map();   // id -> {data, el}
let clockOffset = 0;        // server time minus this browser's time, in seconds

function el(root, selector) { return root.querySelector(selector); }
function show(node, visible) { node.hidden = !visible; }
function now() { return Date.now() / 1000 + clockOffset; }

function ago(t) {
  if (t == null) return "";
  const sec = Math.max(0, Math.round(now() - t));
  if (sec < 60) return `${sec} s ago`;
  const min = Math.floor(sec / 60);
  return min < 60 ? `${min} min ago` : new Date(t * 1000).toLocaleTimeString([], {hour: "2-digit", minute: "2-digit"});
}

async function send(method, url, body) {
  let response;
  try {
    response = await fetch(url, {
      method, headers: {"Content-Type": "application/json", "X-Heedful": "1"}, body: JSON.stringify(body),
    });
  } catch (error) {
    response = {ok: false, status: 0, json: async () => ({error: "the dashboard cannot be reached"})};
  }
  if (response.status === 401) window.location.assign("/login");
  else if (!response.ok) {
    const problem = await response.json().catch(() => ({}));
    const status = document.getElementById("status");
    status.textContent = `Not sent: ${problem.error || response.status}`;
    status.className = "status lost";
  }
  return response;
}

// cards -----------------------------------------------------------------------

function newCard(id) {
  const node = document.getElementById("card-template").content.firstElementChild.cloneNode(true);
  node.dataset.robot = id;
  el(node, ".robot-name").textContent = id;
  el(node, ".pause").addEventListener("click", () => togglePause(id));
  el(node, ".estop").addEventListener("click", () => toggleStop(id));
  el(node, ".clear-alert").addEventListener("click", () => clearAlerts(id));
  const cards = document.getElementById("cards");
  const after = [...cards.children].find((c) => c.dataset.robot > id);
  cards.insertBefore(node, after || null);
  return node;
}

function drawStrip(svg, strip) {
  svg.replaceChildren();
  const end = now();
  const x = (t) => Math.max(0, Math.min(300, 300 - ((end - t) / STRIP_SEC) * 300));
  const points = [];
  for (const [t, gaze, face, hand] of strip) {
    if (end - t > STRIP_SEC) continue;
    if (!face) {
      const gap = document.createElementNS(SVG, "rect");
      gap.setAttribute("class", "away");
      gap.setAttribute("x", x(t) - 2); gap.setAttribute("y", 0); gap.setAttribute("width", 4); gap.setAttribute("height", 40);
      svg.appendChild(gap);
    }
    if (hand) {
      const dot = document.createElementNS(SVG, "circle");
      dot.setAttribute("class", "hand");
      dot.setAttribute("cx", x(t)); dot.setAttribute("cy", 5); dot.setAttribute("r", 3);
      svg.appendChild(dot);
    }
    points.push(`${x(t).toFixed(1)},${(38 - gaze * 34).toFixed(1)}`);
  }
  if (points.length) {
    const line = document.createElementNS(SVG, "polyline");
    line.setAttribute("class", "gaze-line");
    line.setAttribute("points", points.join(" "));
    svg.appendChild(line);
  }
}

function setValue(node, text, tone) {
  node.textContent = text;
  node.className = node.className.split(" ").filter((c) => !["good", "bad", "note"].includes(c)).join(" ");
  if (tone) node.classList.add(tone);
}

function drawCard(entry) {
  const {data: d, el: node} = entry;
  node.classList.toggle("gone", !d.connected);
  const link = el(node, ".link");
  link.textContent = d.connected ? "connected" : "gone";
  link.className = `link ${d.connected ? "connected" : "gone"}`;

  const warning = el(node, ".down-warning");
  const down = d.connected ? d.down.map((s) => SERVICES[s] || s) : [];
  warning.textContent = down.length ? `Not running: ${down.join(", ")}` : "";
  show(warning, down.length > 0);
  drawMissing(entry);

  const n = d.now;
  setValue(el(node, ".face"), n ? (n.face ? "seen" : "not seen") : "–", n ? (n.face ? "good" : "bad") : "");
  el(node, ".gaze-fill").style.width = n ? `${Math.round(n.gaze * 100)}%` : "0";
  setValue(el(node, ".gaze"), n ? `${Math.round(n.gaze * 100)}%` : "–", n && n.gaze < 0.4 ? "note" : "");
  setValue(el(node, ".hand"), n ? (n.hand ? "up" : "down") : "–", n && n.hand ? "bad" : "");
  setValue(el(node, ".still"), n ? `${Math.round(n.still_sec)} s` : "–", n && n.still_sec >= 15 ? "note" : "");
  drawStrip(el(node, ".spark"), d.strip);
  drawStale(entry);

  const q = d.quiz;
  const score = q && q.answered ? `${q.correct} of ${q.answered} right` : "no answers yet";
  const where = q ? [q.number ? `Question ${q.number}` : null, `level ${q.level}`, score,
                     STATES[q.state] || q.state].filter(Boolean).join(" · ") : "No quiz running";
  el(node, ".quiz-where").textContent = where;
  el(node, ".question").textContent = q && q.state !== "finished" ? q.question : "";
  const words = d.words;
  el(node, ".words").textContent = words ? `“${words.text}”` : "";
  el(node, ".words-kind").textContent = words ? `${words.kind}, ${ago(words.t)}` : "";
  show(el(node, ".words-line"), Boolean(words));
  show(el(node, ".paused-badge"), Boolean(q && q.paused));
  const alerts = d.alerts || [];
  const what = {distress: "They spoke of being very sad or of hurting themselves.", harm: "They spoke of being hurt or afraid.",
                abuse: "They spoke of being touched or treated in a way that is not right."};
  el(node, ".alert-what").textContent = alerts.map((a) => what[a.concern] || a.concern).join(" ");
  show(el(node, ".alert"), alerts.length > 0);

  const trigger = el(node, ".trigger");
  trigger.textContent = d.trigger ? (TRIGGERS[d.trigger.type] || d.trigger.type) : "none yet";
  trigger.dataset.triggerId = d.trigger ? d.trigger.id : "";
  trigger.dataset.triggerType = d.trigger ? d.trigger.type : "";
  const said = d.said && d.trigger && d.said.trigger_id === d.trigger.id ? d.said : null;
  el(node, ".said").textContent = said ? `“${said.text}”` : (d.trigger ? "…" : "–");
  show(el(node, ".fallback-badge"), Boolean(said && said.fallback));
  const why = el(node, ".fallback-why");
  why.textContent = said && said.fallback ? `A pre-written phrase: ${said.reason}.` : "";
  show(why, Boolean(said && said.fallback));

  const pause = el(node, ".pause");
  if (!entry.pending || (q && q.paused === entry.pending.paused) || Date.now() > entry.pending.until) {
    entry.pending = null;
    pause.disabled = !q || q.state === "finished";
    pause.textContent = q && q.paused ? "Resume quiz" : "Pause quiz";
  }
  const estop = el(node, ".estop");
  estop.textContent = d.stopped ? "Release motors" : "Stop motors";
  estop.classList.toggle("released", Boolean(d.stopped));
  show(el(node, ".stopped-note"), Boolean(d.stopped));
  drawAgo(entry);
}

function drawAgo(entry) {
  const d = entry.data;
  el(entry.el, ".trigger-ago").textContent = d.trigger ? ago(d.trigger.t) : "";
  if (d.words) el(entry.el, ".words-kind").textContent = `${d.words.kind}, ${ago(d.words.t)}`;
}

function drawMissing(entry) {
  // A service the robot should run and that never started, once the others had time to.
  const d = entry.data;
  const late = d.first_seen != null && now() - d.first_seen > d.grace_sec;
  const missing = d.connected && late ? d.missing.map((s) => SERVICES[s] || s) : [];
  const warning = el(entry.el, ".missing-warning");
  warning.textContent = missing.length ? `Never started: ${missing.join(", ")}` : "";
  show(warning, missing.length > 0);
}

function drawStale(entry) {
  // Old numbers must not look current: dim them and say since when nothing came.
  const n = entry.data.now;
  const stale = Boolean(n) && now() - n.t > STALE_SEC;
  el(entry.el, ".strip").classList.toggle("stale", stale);
  el(entry.el, ".spark").classList.toggle("stale", stale);
  el(entry.el, ".stale-note").textContent = stale ? `Last camera data ${ago(n.t)}. ` : "";
}

function update(view) {
  clockOffset = view.now - Date.now() / 1000;
  for (const data of view.robots) {
    let entry = robots.get(data.id);
    if (!entry) {
      entry = {el: newCard(data.id), pending: null};
      robots.set(data.id, entry);
    }
    entry.data = data;
    drawCard(entry);
  }
  show(document.getElementById("no-robots"), robots.size === 0);
  const gateway = document.getElementById("gateway");
  const unwell = (view.gateway_status || []).filter((g) => g.state === "degraded" || g.state === "starting");
  if (view.gateways.length === 0) {
    gateway.textContent = "The model server (gateway) is not running: robots answer with their pre-written phrases.";
  } else if (unwell.length && unwell.length === view.gateways.length) {
    const g = unwell[0];
    const down = g.backends.find((b) => !b.up);
    gateway.textContent = g.state === "starting" ? `The gateway ${g.id} is still starting: robots answer with their pre-written phrases for now.`
      : `The model server behind gateway ${g.id} is down${down && down.detail ? ` (${down.detail})` : ""}: `
        + "robots answer with their pre-written phrases while it keeps retrying.";
  } else {
    gateway.textContent = "";
  }
  gateway.dataset.state = unwell.length ? unwell[0].state : (view.gateways.length ? "serving" : "absent");
  show(gateway, robots.size > 0 && gateway.textContent !== "");
}

async function togglePause(id) {
  const entry = robots.get(id);
  const paused = !(entry.data.quiz && entry.data.quiz.paused);
  const button = el(entry.el, ".pause");
  button.disabled = true;
  button.textContent = paused ? "Pausing…" : "Resuming…";
  entry.pending = {paused, until: Date.now() + 5000};
  const response = await send("POST", `/api/robots/${encodeURIComponent(id)}/pause`, {paused});
  if (!response.ok) { entry.pending = null; drawCard(entry); }
}

async function clearAlerts(id) {
  await send("POST", `/api/robots/${encodeURIComponent(id)}/alert/clear`, {alert_id: ""});
}

async function toggleStop(id) {
  const entry = robots.get(id);
  await send("POST", `/api/robots/${encodeURIComponent(id)}/estop`, {engaged: !entry.data.stopped});
}

function listen() {
  const status = document.getElementById("status");
  const feed = new EventSource("/api/events");
  feed.onopen = () => { status.textContent = "live"; status.className = "status live"; };
  feed.onmessage = (event) => update(JSON.parse(event.data));
  feed.onerror = () => { status.textContent = "connection lost, retrying…"; status.className = "status lost"; };
}

// sessions --------------------------------------------------------------------

function length(sec) {
  const s = Math.round(sec);
  return `${Math.floor(s / 60)}:${String(s % 60).padStart(2, "0")}`;
}

function cell(row, text) {
  const td = document.createElement("td");
  td.textContent = text;
  row.appendChild(td);
  return td;
}

function link(parent, text, href, download) {
  const a = document.createElement("a");
  a.textContent = text;
  a.href = href;
  if (download) a.setAttribute("download", download);
  else { a.target = "_blank"; a.rel = "noopener"; }
  parent.appendChild(a);
}

function button(parent, text, cls, onclick) {
  const b = document.createElement("button");
  b.type = "button";
  b.textContent = text;
  if (cls) b.className = cls;
  b.addEventListener("click", onclick);
  parent.appendChild(b);
  return b;
}

function askDelete(actions, s) {
  actions.replaceChildren();
  const question = document.createElement("span");
  question.textContent = `Delete this session of ${s.robot_id} for good?`;
  actions.appendChild(question);
  button(actions, "Yes, delete", "danger confirm-delete", async () => {
    const response = await send("DELETE", `/api/sessions/${encodeURIComponent(s.session_id)}`, {confirm: s.session_id});
    if (response.ok) loadSessions();
  });
  button(actions, "Keep it", "keep", () => loadSessions());
}

async function loadSessions() {
  const response = await fetch("/api/sessions");
  if (response.status === 401) { window.location.assign("/login"); return; }
  const sessions = await response.json();
  const rows = document.getElementById("session-rows");
  rows.replaceChildren();
  for (const s of sessions) {
    const row = document.createElement("tr");
    row.dataset.session = s.session_id;
    cell(row, s.session_id).className = "session-id";
    cell(row, s.robot_id || "?");
    cell(row, new Date(s.started_at * 1000).toLocaleString([], {dateStyle: "medium", timeStyle: "short"}));
    cell(row, length(s.length_sec) + (s.finished ? "" : " (running)"));
    cell(row, String(s.triggers));
    cell(row, `${s.correct} of ${s.answered}`);
    const actions = cell(row, "");
    actions.className = "actions";
    link(actions, "Report", `/sessions/${encodeURIComponent(s.session_id)}/report`);
    link(actions, "Export", `/sessions/${encodeURIComponent(s.session_id)}/export`, `${s.session_id}.json`);
    button(actions, "Delete…", "danger delete", () => askDelete(actions, s));
    rows.appendChild(row);
  }
  show(document.getElementById("session-table"), sessions.length > 0);
  show(document.getElementById("no-sessions"), sessions.length === 0);
}

// tabs ------------------------------------------------------------------------

function route() {
  const sessions = window.location.hash === "#sessions";
  show(document.getElementById("robots"), !sessions);
  show(document.getElementById("sessions"), sessions);
  document.getElementById("tab-robots").classList.toggle("active", !sessions);
  document.getElementById("tab-sessions").classList.toggle("active", sessions);
  if (sessions) loadSessions();
}

window.addEventListener("hashchange", route);
document.getElementById("refresh-sessions").addEventListener("click", loadSessions);
setInterval(() => {
  for (const entry of robots.values()) {
    drawAgo(entry);
    drawStale(entry);
    drawMissing(entry);
    drawStrip(el(entry.el, ".spark"), entry.data.strip);
  }
}, 1000);
route();
listen();
