// sotshell's plot panel, over MuJoCo's web viewer: the signals of each WebPlot entity as time plots.
// It asks /sot/data for the samples it does not have yet (4 times a second) and draws the last WINDOW
// seconds of each panel; /sot/NAME.csv downloads a WebPlot's samples. window.sotPlots.points counts the
// samples received (the tests read it).
(function () {
  "use strict";
  const WINDOW = 10.0; // seconds shown
  const KEEP = 6000; // samples kept per WebPlot in the page
  const COLORS = ["#e6194b", "#3cb44b", "#4c7bff", "#f58231", "#c77dff", "#42d4f4", "#f032e6", "#bfef45",
    "#fabed4", "#46c9a0", "#ffe119", "#dcbeff"];

  const css = document.createElement("style");
  css.textContent = `
    #sot-panel { position: fixed; top: 8px; right: 8px; bottom: 44px; width: min(36vw, 520px); z-index: 10;
      background: rgba(18, 20, 28, 0.84); color: #e4e4e4; font: 12px system-ui, sans-serif;
      border-radius: 6px; padding: 6px 8px; box-sizing: border-box; display: flex; flex-direction: column;
      user-select: text; -webkit-user-select: text; overflow: hidden; }
    #sot-panel.sot-hidden { bottom: auto; width: auto; }
    #sot-panel.sot-hidden .sot-body { display: none; }
    #sot-panel header { display: flex; gap: 8px; align-items: baseline; }
    #sot-panel header b { font-size: 13px; }
    #sot-panel header span { flex: 1; color: #aaa; }
    #sot-panel button { background: #333a4a; color: #ddd; border: 0; border-radius: 3px; cursor: pointer; }
    #sot-panel a { color: #8fb4ff; margin-right: 8px; }
    #sot-panel .sot-body { flex: 1; display: flex; flex-direction: column; min-height: 0; }
    #sot-panel .sot-plots { flex: 1; display: flex; flex-direction: column; gap: 4px; min-height: 0; }
    #sot-panel canvas { width: 100%; flex: 1; min-height: 60px; background: rgba(0, 0, 0, 0.25); }
    #sot-panel .sot-hint { color: #aaa; margin-top: 6px; }`;
  document.head.appendChild(css);

  const panel = document.createElement("div");
  panel.id = "sot-panel";
  panel.dataset.points = "0";
  panel.innerHTML = `<header><b>signals</b><span id="sot-time"></span>
      <button id="sot-toggle" title="hide / show the plots">–</button></header>
    <div class="sot-body"><div id="sot-links"></div><div class="sot-plots" id="sot-plots"></div>
    <div class="sot-hint" id="sot-hint">No signal plotted. In a script: <code>new WebPlot plots</code>,
      <code>plots.add dyn.com com</code></div></div>`;
  // keep the viewer's mouse and keyboard handling off the panel
  for (const ev of ["mousedown", "mouseup", "mousemove", "wheel", "pointerdown", "pointermove", "pointerup",
    "touchstart", "touchmove", "keydown", "contextmenu"]) {
    panel.addEventListener(ev, (e) => e.stopPropagation());
  }
  document.body.appendChild(panel);
  document.getElementById("sot-toggle").onclick = () => panel.classList.toggle("sot-hidden");

  const state = { layout: -1, plots: [], points: 0, time: 0, errors: 0 };
  window.sotPlots = state;

  function reset(data) {
    state.layout = data.layout;
    state.plots = data.plots.map((p) => {
      const cols = p.columns || [];
      const panels = [];
      cols.forEach(([name, label], i) => {
        let pn = panels.find((q) => q.name === name);
        if (!pn) panels.push((pn = { name: name, cols: [] }));
        pn.cols.push({ index: i, label: label });
      });
      return { name: p.name, count: 0, t: [], v: cols.map(() => []), panels: panels };
    });
    const plots = document.getElementById("sot-plots");
    plots.innerHTML = "";
    const links = document.getElementById("sot-links");
    links.innerHTML = "";
    for (const p of state.plots) {
      const a = document.createElement("a");
      a.href = "/sot/" + encodeURIComponent(p.name) + ".csv";
      a.textContent = p.name + ".csv";
      a.download = p.name + ".csv";
      links.appendChild(a);
      for (const pn of p.panels) {
        pn.canvas = document.createElement("canvas");
        pn.canvas.title = pn.name;
        plots.appendChild(pn.canvas);
      }
    }
    document.getElementById("sot-hint").style.display = state.plots.length ? "none" : "";
  }

  function append(data) {
    data.plots.forEach((entry, k) => {
      const p = state.plots[k];
      if (!p) return;
      for (const row of entry.rows) {
        p.t.push(row[0]);
        for (let i = 0; i < p.v.length; i++) p.v[i].push(row[i + 1]);
        state.points++;
      }
      if (p.t.length > KEEP) {
        const cut = p.t.length - KEEP;
        p.t.splice(0, cut);
        for (const col of p.v) col.splice(0, cut);
      }
      p.count = entry.count;
    });
    state.time = data.time;
    panel.dataset.points = String(state.points);
  }

  function draw() {
    document.getElementById("sot-time").textContent = "t = " + state.time.toFixed(2) + " s";
    for (const p of state.plots) {
      for (const pn of p.panels) drawPanel(p, pn);
    }
  }

  function drawPanel(p, pn) {
    const c = pn.canvas;
    const w = (c.width = Math.max(100, c.clientWidth));
    const h = (c.height = Math.max(50, c.clientHeight));
    const g = c.getContext("2d");
    g.clearRect(0, 0, w, h);
    const n = p.t.length;
    const tEnd = n ? p.t[n - 1] : 0;
    const tStart = tEnd - WINDOW;
    let i0 = 0;
    while (i0 < n && p.t[i0] < tStart) i0++;
    let lo = Infinity, hi = -Infinity;
    for (const col of pn.cols) {
      const v = p.v[col.index];
      for (let i = i0; i < n; i++) {
        const x = v[i];
        if (x === null) continue;
        if (x < lo) lo = x;
        if (x > hi) hi = x;
      }
    }
    if (!isFinite(lo)) { lo = -1; hi = 1; }
    if (hi - lo < 1e-9) { const m = 0.5 * (lo + hi); lo = m - 1e-3; hi = m + 1e-3; }
    const pad = 0.08 * (hi - lo);
    lo -= pad; hi += pad;
    const L = 58, R = 6, T = 16, B = 14;
    const X = (t) => L + ((t - tStart) / WINDOW) * (w - L - R);
    const Y = (y) => T + ((hi - y) / (hi - lo)) * (h - T - B);
    g.strokeStyle = "rgba(255,255,255,0.15)";
    g.fillStyle = "#aaa";
    g.font = "10px system-ui, sans-serif";
    g.lineWidth = 1;
    for (let k = 0; k <= 2; k++) {
      const y = lo + ((hi - lo) * k) / 2;
      g.beginPath(); g.moveTo(L, Y(y)); g.lineTo(w - R, Y(y)); g.stroke();
      g.fillText(y.toPrecision(3), 2, Y(y) + 3);
    }
    g.fillText(tStart.toFixed(1) + " s", L, h - 2);
    g.fillText(tEnd.toFixed(1) + " s", w - R - 40, h - 2);
    let lx = L;
    pn.cols.forEach((col, k) => {
      const color = COLORS[k % COLORS.length];
      const v = p.v[col.index];
      g.strokeStyle = color;
      g.lineWidth = 1.4;
      g.beginPath();
      let pen = false;
      for (let i = i0; i < n; i++) {
        const x = v[i];
        if (x === null) { pen = false; continue; }
        if (pen) g.lineTo(X(p.t[i]), Y(x)); else { g.moveTo(X(p.t[i]), Y(x)); pen = true; }
      }
      g.stroke();
      g.fillStyle = color;
      g.fillText(col.label, lx, 11);
      lx += g.measureText(col.label).width + 10;
    });
  }

  async function poll() {
    try {
      const since = state.plots.map((p) => p.count).join(",");
      const r = await fetch("/sot/data?layout=" + state.layout + "&since=" + since, { cache: "no-store" });
      if (r.ok) {
        const data = await r.json();
        if (data.layout !== state.layout) reset(data);
        append(data);
        draw();
      }
    } catch (e) {
      state.errors++; // the session ended, or a hiccup: try again
    }
    setTimeout(poll, 250);
  }
  poll();
})();
