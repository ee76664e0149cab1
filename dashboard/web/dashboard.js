// MASA dashboard: listens to /events (server-sent events, one JSON object each) and draws
// θ_est as a polar plot, θ_corr and quality over time, the sound class and agent timing.
"use strict";

const state = { events: 0, errors: 0, refDoa: null, tracks: new Map(), lastT: 0 };
window.addEventListener("error", () => { state.errors++; document.body.dataset.errors = state.errors; });

const palette = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"];
const colorOf = (id) => palette[Math.abs(id) % palette.length];

function makeChart(el, label, series, yRange) {
  const opts = {
    width: 640, height: 220, scales: { x: { time: false }, y: yRange ? { range: yRange } : {} },
    axes: [{ label: "time (s)" }, { label }],
    series: [{ label: "t" }, ...series],
  };
  return new uPlot(opts, [[], ...series.map(() => [])], el);
}

const thetaData = { t: [], theta: [], ref: [] };
const thetaChart = makeChart(document.getElementById("theta"), "azimuth (°)",
  [{ label: "θ_corr", stroke: "#1f77b4", width: 2 }, { label: "reference", stroke: "#000", dash: [6, 4] }]);
const statsByProcess = new Map();  // process name -> its agents' rows
const qualData = { t: [], STOI: [], SDR: [] };
// /STOI and /SDR arrive as separate events, so each series has a null wherever the other has a
// value: spanGaps joins a series' own points (without it no segment has two ends and nothing
// is drawn).
const qualChart = makeChart(document.getElementById("quality"), "Q",
  [{ label: "STOI", stroke: "#2ca02c", width: 2, spanGaps: true },
   { label: "SDR (dB)", stroke: "#ff7f0e", width: 2, spanGaps: true }]);

// Pixels of each series' colour on a chart's canvas: the page reports what it drew (data-drawn-*)
// so that a test can check every panel with data shows it.
function drawnPixels(chart, colours) {
  const cv = chart.root.querySelector("canvas");
  const d = cv.getContext("2d").getImageData(0, 0, cv.width, cv.height).data;
  return colours.map((hex) => {
    const [r, g, b] = [1, 3, 5].map((i) => parseInt(hex.substr(i, 2), 16));
    let n = 0;
    for (let i = 0; i < d.length; i += 4) {
      if (d[i + 3] > 200 && Math.abs(d[i] - r) + Math.abs(d[i + 1] - g) + Math.abs(d[i + 2] - b) < 30) n++;
    }
    return n;
  });
}
function reportDrawn() {
  const [theta] = drawnPixels(thetaChart, ["#1f77b4"]);
  const [stoi, sdr] = drawnPixels(qualChart, ["#2ca02c", "#ff7f0e"]);
  Object.assign(document.body.dataset, { drawnTheta: theta, drawnStoi: stoi, drawnSdr: sdr });
}

let redrawPending = false;
function scheduleRedraw() {
  if (redrawPending) return;
  redrawPending = true;
  // A timer, not requestAnimationFrame: headless browsers (and background tabs) may never run
  // animation frames, and then nothing was drawn at all.
  setTimeout(() => {
    redrawPending = false;
    thetaChart.setData([thetaData.t, thetaData.theta, thetaData.ref]);
    qualChart.setData([qualData.t, qualData.STOI, qualData.SDR]);
    drawPolar();
    document.getElementById("clock").textContent = "t = " + state.lastT.toFixed(1) + " s";
    setTimeout(reportDrawn, 0);  // after uPlot's own (deferred) drawing
  }, 50);
}

function drawPolar() {
  const c = document.getElementById("polar"), g = c.getContext("2d");
  const cx = c.width / 2, cy = c.height / 2, R = c.width / 2 - 20;
  g.clearRect(0, 0, c.width, c.height);
  g.strokeStyle = "#ccc";
  for (const f of [1 / 3, 2 / 3, 1]) { g.beginPath(); g.arc(cx, cy, R * f, 0, 2 * Math.PI); g.stroke(); }
  g.fillStyle = "#555";
  g.font = "11px sans-serif";
  // docs/design.md §2.1: 0° = front (up on screen), +90° = left.
  for (const [a, txt] of [[0, "0°"], [90, "90°"], [180, "180°"], [-90, "−90°"]]) {
    const r = (a * Math.PI) / 180;
    g.fillText(txt, cx - Math.sin(r) * (R + 10) - 10, cy - Math.cos(r) * (R + 10) + 4);
  }
  let maxConf = 1;
  for (const tr of state.tracks.values()) maxConf = Math.max(maxConf, tr.confidence);
  for (const [id, tr] of state.tracks) {
    const r = (tr.azimuth * Math.PI) / 180, rad = R * Math.min(1, tr.confidence / maxConf);
    g.fillStyle = colorOf(id);
    g.beginPath(); g.arc(cx - Math.sin(r) * rad, cy - Math.cos(r) * rad, 6, 0, 2 * Math.PI); g.fill();
  }
  if (state.refDoa !== null) {
    const r = (state.refDoa * Math.PI) / 180;
    g.strokeStyle = "#000"; g.setLineDash([4, 4]);
    g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx - Math.sin(r) * R, cy - Math.cos(r) * R); g.stroke(); g.setLineDash([]);
  }
}

function onEvent(e) {
  state.events++;
  document.body.dataset.events = state.events;
  if (typeof e.t === "number") state.lastT = Math.max(state.lastT, e.t);
  switch (e.type) {
    case "meta":
      document.getElementById("set").textContent = e.set || "";
      if (typeof e.ref_doa === "number") state.refDoa = e.ref_doa;
      break;
    case "tracks":
      state.tracks = new Map(e.tracks.map((t) => [t.id, t]));
      break;
    case "theta_est":
      // Without track ids, number the directions by confidence rank.
      state.tracks = new Map(e.doas.map((d, i) => [i, { azimuth: d, confidence: e.confs[i] }]));
      break;
    case "theta":
      thetaData.t.push(e.t); thetaData.theta.push(e.value); thetaData.ref.push(state.refDoa);
      break;
    case "quality":
      qualData.t.push(e.t);
      qualData.STOI.push(e.metric === "STOI" ? e.value : null);
      qualData.SDR.push(e.metric === "SDR" ? e.value : null);
      break;
    case "sound_class":
      document.getElementById("class").textContent = e.name;
      break;
    case "frequencies":
      document.getElementById("freqs").textContent =
        e.hz.length ? "masked: " + e.hz.map((f) => f.toFixed(0)).join(", ") + " Hz" : "no masked frequencies";
      break;
    case "stats": {
      // Live: one event per process (/masa/stats), kept side by side; a replay sends one for all.
      statsByProcess.set(e.process ?? "", e.agents);
      const body = document.querySelector("#agents tbody");
      body.innerHTML = "";
      for (const a of [...statsByProcess.values()].flat()) {
        const row = document.createElement("tr");
        for (const v of [a.name, a.calls, a.mean_us.toFixed(1), a.max_us.toFixed(1), a.dropped, a.xruns ?? 0]) {
          const td = document.createElement("td"); td.textContent = v; row.appendChild(td);
        }
        body.appendChild(row);
      }
      break;
    }
    case "end":
      // The run is over: stop listening (EventSource would reconnect and replay it all).
      source.close();
      document.getElementById("status").textContent = "finished";
      break;
  }
  scheduleRedraw();
}

const source = new EventSource("events");
source.onopen = () => { document.getElementById("status").textContent = "live"; };
source.onmessage = (m) => onEvent(JSON.parse(m.data));
source.onerror = () => { document.getElementById("status").textContent = "disconnected"; };
