// The drive's page: what the robot senses, drawn from the server's frames, and the person's
// keys and buttons sent back as motor commands. No library, nothing fetched but this server.
"use strict";

const drive = (window.drive = { status: "connecting", hello: null, frame: null, frames: 0 });
const keys = new Set(); // held directions: up, down, left, right
const KEYMAP = {
  ArrowUp: "up", KeyW: "up", ArrowDown: "down", KeyS: "down",
  ArrowLeft: "left", KeyA: "left", ArrowRight: "right", KeyD: "right",
};
const $ = (id) => document.getElementById(id);
const path = []; // the robot's positions, with the map shown
let socket = null;
let sent = "";
let drawn = true;

function setStatus(status, text) {
  drive.status = status;
  $("status").textContent = text;
  $("status").className = "status " + status;
}

function connect() {
  const url = new URL("socket", location.href);
  url.protocol = location.protocol === "https:" ? "wss:" : "ws:";
  socket = new WebSocket(url);
  socket.onmessage = (event) => receive(JSON.parse(event.data));
  socket.onclose = () => {
    if (drive.status !== "finished" && drive.status !== "taken") {
      setStatus("paused", "connection lost: reload the page to drive on");
    }
  };
}

function receive(message) {
  if (message.type === "hello") {
    drive.hello = message;
    $("steps").textContent = message.steps;
    showMotorRange(message);
    $("map-view").hidden = !message.map;
    setStatus("driving", "driving: hold the arrow keys");
    send({ type: "visibility", visible: !document.hidden });
  } else if (message.type === "frame") {
    drive.frame = message;
    drive.frames += 1;
    if (message.pose) path.push(message.pose);
    if (drawn) {
      drawn = false;
      requestAnimationFrame(draw);
    }
  } else if (message.type === "taken") {
    setStatus("taken", "the robot is taken: " + message.why);
  } else if (message.type === "finished") {
    setStatus("finished", `the drive is over (${message.status}, ${message.steps} steps)`);
  } else if (message.type === "refused") {
    console.warn("the server refused a message:", message.why);
  }
}

function send(message) {
  if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message));
}

// -- the commands ---------------------------------------------------------------------
function commands() {
  const h = drive.hello;
  if (!h) return [0, 0];
  const speed = h.high / 2;
  const forward = keys.has("up") - keys.has("down");
  const turn = keys.has("left") - keys.has("right"); // +1: to the left
  if (forward === 0) return [-turn * speed / 2, turn * speed / 2]; // on the spot
  const v = forward * speed;
  return [v * (1 - turn / 2), v * (1 + turn / 2)]; // a curve
}

function steer() {
  const [left, right] = commands();
  const text = `${left},${right}`;
  if (text === sent) return;
  sent = text;
  send({ type: "command", left, right });
}

document.addEventListener("keydown", (event) => {
  const key = KEYMAP[event.code] || KEYMAP[event.key];
  if (!key) return;
  event.preventDefault();
  keys.add(key);
  steer();
});
document.addEventListener("keyup", (event) => {
  const key = KEYMAP[event.code] || KEYMAP[event.key];
  if (!key) return;
  event.preventDefault();
  keys.delete(key);
  steer();
});
window.addEventListener("blur", () => {
  keys.clear();
  steer();
});
document.addEventListener("visibilitychange", () => {
  keys.clear();
  steer();
  send({ type: "visibility", visible: !document.hidden });
  if (drive.status === "driving" || drive.status === "paused") {
    setStatus(document.hidden ? "paused" : "driving", document.hidden ? "paused" : "driving");
  }
});
for (const button of document.querySelectorAll("#pad button")) {
  const held = button.dataset.keys.split(" ").filter(Boolean);
  const press = (event) => {
    event.preventDefault();
    button.setPointerCapture?.(event.pointerId);
    keys.clear();
    held.forEach((k) => keys.add(k));
    button.classList.add("held");
    steer();
  };
  const release = () => {
    button.classList.remove("held");
    keys.clear();
    steer();
  };
  button.addEventListener("pointerdown", press);
  for (const name of ["pointerup", "pointercancel", "lostpointercapture"]) {
    button.addEventListener(name, release);
  }
}

// -- drawing ----------------------------------------------------------------------------
function draw() {
  drawn = true;
  const f = drive.frame;
  const h = drive.hello;
  if (!f || !h) return;
  drawRobot(h, f);
  drawCamera(h, f);
  $("danger").className = "danger " + (f.danger ? "on" : "off");
  for (const side of ["left", "right"]) drawMotor(h, side, f[side]);
  $("time").textContent = f.time.toFixed(1);
  $("step").textContent = f.step;
  if (h.map) drawMap(h, f);
}

function motorPlace(h, command) {
  // where a command falls along the motor's track, 0 (its lowest) to 1 (its highest)
  return Math.max(0, Math.min(1, (command - h.low) / (h.high - h.low)));
}

function showMotorRange(h) {
  // the tracks' ends are the robot's lowest and highest commands, the zero mark where 0 is
  $("motors").style.setProperty("--zero", `${100 * motorPlace(h, 0)}%`);
  $("motor-low").textContent = h.low < 0 ? `${h.low} back` : `${h.low}`;
  $("motor-high").textContent = h.high > 0 ? `forward ${h.high}` : `${h.high}`;
  for (const side of ["left", "right"]) {
    $(side + "-bar").setAttribute("aria-valuemin", h.low);
    $(side + "-bar").setAttribute("aria-valuemax", h.high);
  }
}

function drawMotor(h, side, command) {
  // a bar from the zero mark to the command: right of it forward, left of it back
  const zero = motorPlace(h, 0);
  const at = motorPlace(h, command);
  const fill = $(side + "-bar").querySelector(".fill");
  fill.style.left = `${100 * Math.min(zero, at)}%`;
  fill.style.width = `${100 * Math.abs(at - zero)}%`;
  fill.classList.toggle("back", command < 0);
  $(side + "-bar").setAttribute("aria-valuenow", command);
  $(side).textContent = command.toFixed(1);
}

function sensorsOf(h) {
  // the robot file's sensors, or (a robot file without them) spread evenly round the body
  if (h.robot.sensors.length) return h.robot.sensors;
  const n = h.ir_names.length;
  const r = h.robot.diameter_mm / 2;
  return h.ir_names.map((name, i) => {
    const a = (2 * Math.PI * i) / n;
    return { name, x_mm: r * Math.cos(a), y_mm: r * Math.sin(a), heading_deg: (a * 180) / Math.PI };
  });
}

function drawRobot(h, f) {
  const c = $("robot").getContext("2d");
  const size = c.canvas.width;
  const radius = h.robot.diameter_mm / 2;
  const beam = radius * 1.6; // a full reading's bar
  const scale = (size / 2 - 10) / (radius + beam);
  c.clearRect(0, 0, size, size);
  c.save();
  c.translate(size / 2, size / 2);
  c.rotate(-Math.PI / 2); // the robot's x (forward) points up
  c.scale(scale, -scale); // its y (left) points left
  c.beginPath();
  c.arc(0, 0, radius, 0, 2 * Math.PI);
  c.fillStyle = "#e8e8e8";
  c.fill();
  c.lineWidth = 1 / scale;
  c.strokeStyle = "#444";
  c.stroke();
  c.beginPath(); // the front
  c.moveTo(radius * 0.9, 0);
  c.lineTo(radius * 0.55, radius * 0.2);
  c.lineTo(radius * 0.55, -radius * 0.2);
  c.closePath();
  c.fillStyle = "#888";
  c.fill();
  const ir = f.ir || [];
  sensorsOf(h).forEach((s, i) => {
    const a = (s.heading_deg * Math.PI) / 180;
    const value = Math.max(0, Math.min(1, (ir[i] || 0) / h.ir_max));
    const dx = Math.cos(a);
    const dy = Math.sin(a);
    c.lineCap = "butt";
    c.lineWidth = 6 / scale;
    c.strokeStyle = "#ddd";
    c.beginPath();
    c.moveTo(s.x_mm, s.y_mm);
    c.lineTo(s.x_mm + dx * beam, s.y_mm + dy * beam);
    c.stroke();
    c.strokeStyle = `rgb(${Math.round(255 * value)}, ${Math.round(120 * (1 - value))}, 40)`;
    c.beginPath();
    c.moveTo(s.x_mm, s.y_mm);
    c.lineTo(s.x_mm + dx * beam * value, s.y_mm + dy * beam * value);
    c.stroke();
  });
  c.restore();
}

function drawCamera(h, f) {
  const c = $("camera").getContext("2d");
  const row = f.camera_row || [];
  const n = row.length / 3;
  c.clearRect(0, 0, c.canvas.width, c.canvas.height);
  if (!n) return;
  const w = c.canvas.width / n;
  for (let i = 0; i < n; i += 1) {
    c.fillStyle = `rgb(${row[3 * i]}, ${row[3 * i + 1]}, ${row[3 * i + 2]})`;
    c.fillRect(i * w, 0, Math.ceil(w), c.canvas.height);
  }
}

function rgb(color) {
  return `rgb(${color.map((v) => Math.round(255 * v)).join(",")})`;
}

function drawMap(h, f) {
  const m = h.map;
  const c = $("map").getContext("2d");
  const size = c.canvas.width;
  const scale = (size - 10) / Math.max(m.size[0], m.size[1]);
  c.clearRect(0, 0, size, size);
  c.save();
  c.translate(size / 2, size / 2);
  c.scale(scale, -scale); // metres, y up, the origin at the centre
  c.fillStyle = rgb(m.floor_color);
  c.fillRect(-m.size[0] / 2, -m.size[1] / 2, m.size[0], m.size[1]);
  for (const s of m.shapes) {
    c.fillStyle = rgb(s.color);
    c.beginPath();
    if (s.kind === "cylinder") {
      c.arc(s.center[0], s.center[1], s.radius, 0, 2 * Math.PI);
    } else {
      c.save();
      c.translate(s.center[0], s.center[1]);
      c.rotate((s.yaw_deg * Math.PI) / 180);
      c.rect(-s.size[0] / 2, -s.size[1] / 2, s.size[0], s.size[1]);
      c.restore();
    }
    c.fill();
  }
  if (path.length) {
    c.lineWidth = 2 / scale;
    c.strokeStyle = "#0969da";
    c.beginPath();
    path.forEach(([x, y], i) => (i ? c.lineTo(x, y) : c.moveTo(x, y)));
    c.stroke();
    const [x, y, theta] = path[path.length - 1];
    c.beginPath();
    c.arc(x, y, h.robot.diameter_mm / 2000, 0, 2 * Math.PI);
    c.fillStyle = "#0969da";
    c.fill();
    c.beginPath();
    c.moveTo(x, y);
    c.lineTo(x + Math.cos(theta) * 0.06, y + Math.sin(theta) * 0.06);
    c.stroke();
  }
  c.restore();
}

connect();
