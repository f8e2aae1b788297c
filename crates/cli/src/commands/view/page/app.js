// mosum view: draws the clips that `mosum view` serves (/motions.json) as stick figures side by
// side and in sync on a 2-D canvas, with an orbit camera, a floor grid, play / pause / scrub /
// speed controls and a timeline of the source's unique and common segments and of the source
// frame every result frame came from.
//
// Coordinates arrive in body heights, y up, floor at y = 0, each clip centred on its mean root
// position. Query parameters: `paused=1` starts paused, `t=SECONDS` starts there, `speed=X`.
"use strict";

(function () {
  const errorsBox = document.getElementById("errors");
  const statusBox = document.getElementById("status");

  function reportError(message) {
    errorsBox.dataset.count = String(Number(errorsBox.dataset.count || 0) + 1);
    errorsBox.textContent += message + "\n";
  }
  window.addEventListener("error", (event) => {
    const where = event.filename ? " (" + event.filename + ":" + event.lineno + ")" : "";
    reportError("error: " + (event.message || event.type) + where);
  });
  window.addEventListener("unhandledrejection", (event) => {
    const reason = event.reason;
    reportError("unhandled rejection: " + ((reason && reason.message) || String(reason)));
  });

  const KIND_COLORS = { unique: "#e8833a", common: "#4a90d9", neutral: "#c9c9c4" };
  const CLIP_COLORS = ["#34495e", "#1f77b4", "#d95f02", "#1b9e77", "#7570b3", "#e7298a", "#66a61e"];
  const FOV = (50 * Math.PI) / 180;
  const NEAR = 0.05;
  const LANE_GAP = 0.6;
  const LABEL_WIDTH = 150;

  const params = new URLSearchParams(window.location.search);
  const scene = document.getElementById("scene");
  const sceneCtx = scene.getContext("2d");
  const timeline = document.getElementById("timeline");
  const timelineCtx = timeline.getContext("2d");
  const playButton = document.getElementById("play");
  const scrub = document.getElementById("scrub");
  const clock = document.getElementById("clock");
  const speedSelect = document.getElementById("speed");

  const state = {
    clips: [],
    timeline: null,
    duration: 0,
    time: 0,
    playing: params.get("paused") !== "1",
    speed: 1,
    camera: { yaw: 0.5, pitch: 0.3, distance: 3, target: [0, 0.45, 0] },
    homeDistance: 3,
    draws: 0,
    timelineBackground: null,
  };

  // ---- colours ----
  function mix(hex, other, amount) {
    const a = parseInt(hex.slice(1), 16);
    const b = parseInt(other.slice(1), 16);
    const channel = (shift) => {
      const x = (a >> shift) & 255;
      const y = (b >> shift) & 255;
      return Math.round(x + (y - x) * amount);
    };
    return "rgb(" + channel(16) + "," + channel(8) + "," + channel(0) + ")";
  }

  // ---- data ----
  function prepare(data) {
    const clips = data.clips.map((raw, index) => {
      const points = raw.parents.length;
      const positions = new Float32Array(raw.positions.length);
      for (let i = 0; i < raw.positions.length; i++) {
        positions[i] = raw.positions[i] * raw.position_step;
      }
      let minX = Infinity;
      let maxX = -Infinity;
      let maxZ = 0;
      const stride = Math.max(1, Math.floor(raw.num_frames / 2000));
      for (let f = 0; f < raw.num_frames; f += stride) {
        for (let p = 0; p < points; p++) {
          const o = (f * points + p) * 3;
          minX = Math.min(minX, positions[o]);
          maxX = Math.max(maxX, positions[o]);
          maxZ = Math.max(maxZ, Math.abs(positions[o + 2]));
        }
      }
      if (!isFinite(minX)) {
        minX = -0.3;
        maxX = 0.3;
      }
      const base = CLIP_COLORS[index % CLIP_COLORS.length];
      return {
        name: raw.name,
        role: raw.role,
        frameTime: raw.frame_time_secs,
        numFrames: raw.num_frames,
        points,
        parents: raw.parents,
        sides: raw.sides,
        positions,
        minX,
        maxX,
        maxZ,
        laneX: 0,
        color: base,
        colors: { c: base, l: mix(base, "#ffffff", 0.45), r: mix(base, "#000000", 0.3) },
        sourceTimes: raw.source_times,
        mappingNote: raw.mapping_note,
      };
    });
    // Lanes left to right along x, the whole row centred on x = 0.
    let cursor = 0;
    for (const clip of clips) {
      const width = Math.max(clip.maxX - clip.minX, 0.4);
      clip.laneX = cursor - clip.minX + (width - (clip.maxX - clip.minX)) / 2;
      cursor += width + LANE_GAP;
    }
    const total = cursor - LANE_GAP;
    for (const clip of clips) {
      clip.laneX -= total / 2;
    }
    state.clips = clips;
    state.rowWidth = total;
    state.depth = Math.max(0.5, ...clips.map((c) => c.maxZ));
    state.duration = Math.max(...clips.map((c) => c.numFrames * c.frameTime), 1e-6);
    state.timeline = data.timeline;
    state.timelineNote = data.timeline_note;
  }

  function frameOf(clip, time) {
    if (clip.numFrames === 0) {
      return -1;
    }
    return Math.min(clip.numFrames - 1, Math.max(0, Math.floor(time / clip.frameTime + 1e-6)));
  }

  function kindAt(frame) {
    const t = state.timeline;
    if (!t) {
      return null;
    }
    // Segments are contiguous and sorted: binary search.
    let lo = 0;
    let hi = t.segments.length - 1;
    while (lo <= hi) {
      const mid = (lo + hi) >> 1;
      const s = t.segments[mid];
      if (frame < s.start) {
        hi = mid - 1;
      } else if (frame >= s.end) {
        lo = mid + 1;
      } else {
        return s.kind;
      }
    }
    return null;
  }

  // ---- camera ----
  function fitCamera() {
    const aspect = Math.max(scene.clientWidth / Math.max(scene.clientHeight, 1), 0.3);
    const tan = Math.tan(FOV / 2);
    const fitWidth = (state.rowWidth + 0.6) / (2 * tan * aspect);
    const fitHeight = 1.4 / (2 * tan);
    state.homeDistance = 1.2 * Math.max(fitWidth, fitHeight) + state.depth;
    const cam = state.camera;
    cam.distance = state.homeDistance;
    cam.yaw = 0.3;
    cam.pitch = 0.22;
  }

  function cameraBasis() {
    const cam = state.camera;
    const cp = Math.cos(cam.pitch);
    const eye = [
      cam.target[0] + cam.distance * cp * Math.sin(cam.yaw),
      cam.target[1] + cam.distance * Math.sin(cam.pitch),
      cam.target[2] + cam.distance * cp * Math.cos(cam.yaw),
    ];
    const f = normalize(sub(cam.target, eye));
    const r = normalize(cross(f, [0, 1, 0]));
    const u = cross(r, f);
    const width = scene.width;
    const height = scene.height;
    const focal = height / (2 * Math.tan(FOV / 2));
    return { eye, f, r, u, focal, cx: width / 2, cy: height / 2 };
  }

  function sub(a, b) {
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  }
  function cross(a, b) {
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  }
  function dot(a, b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  }
  function normalize(a) {
    const n = Math.hypot(a[0], a[1], a[2]) || 1;
    return [a[0] / n, a[1] / n, a[2] / n];
  }

  // World point -> camera space [x, y, z] (z = depth along the view direction).
  function toView(basis, p) {
    const d = sub(p, basis.eye);
    return [dot(d, basis.r), dot(d, basis.u), dot(d, basis.f)];
  }
  function toScreen(basis, v) {
    return [basis.cx + (basis.focal * v[0]) / v[2], basis.cy - (basis.focal * v[1]) / v[2]];
  }

  // Draws the segment a-b (camera space), clipped at the near plane; false when all behind.
  function segment(ctx, basis, a, b) {
    if (a[2] < NEAR && b[2] < NEAR) {
      return false;
    }
    if (a[2] < NEAR || b[2] < NEAR) {
      const t = (NEAR - a[2]) / (b[2] - a[2]);
      const c = [a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t, NEAR];
      if (a[2] < NEAR) {
        a = c;
      } else {
        b = c;
      }
    }
    const p = toScreen(basis, a);
    const q = toScreen(basis, b);
    ctx.moveTo(p[0], p[1]);
    ctx.lineTo(q[0], q[1]);
    return true;
  }

  // ---- drawing ----
  function drawGrid(ctx, basis) {
    const step = 0.5;
    const halfX = Math.ceil((state.rowWidth / 2 + 1.5) / step) * step;
    const halfZ = Math.ceil((state.depth + 1.5) / step) * step;
    ctx.lineWidth = 1;
    for (let pass = 0; pass < 2; pass++) {
      ctx.beginPath();
      ctx.strokeStyle = pass === 0 ? "#e3e3de" : "#c8c8c2";
      for (let x = -halfX; x <= halfX + 1e-9; x += step) {
        const major = Math.abs(Math.round(x) - x) < 1e-9;
        if (major === (pass === 1)) {
          segment(ctx, basis, toView(basis, [x, 0, -halfZ]), toView(basis, [x, 0, halfZ]));
        }
      }
      for (let z = -halfZ; z <= halfZ + 1e-9; z += step) {
        const major = Math.abs(Math.round(z) - z) < 1e-9;
        if (major === (pass === 1)) {
          segment(ctx, basis, toView(basis, [-halfX, 0, z]), toView(basis, [halfX, 0, z]));
        }
      }
      ctx.stroke();
    }
  }

  function drawFigure(ctx, basis, clip, frame) {
    if (frame < 0) {
      return 0;
    }
    const base = frame * clip.points * 3;
    const world = new Array(clip.points);
    const view = new Array(clip.points);
    const shadow = new Array(clip.points);
    for (let p = 0; p < clip.points; p++) {
      const o = base + p * 3;
      world[p] = [clip.positions[o] + clip.laneX, clip.positions[o + 1], clip.positions[o + 2]];
      view[p] = toView(basis, world[p]);
      shadow[p] = toView(basis, [world[p][0], 0, world[p][2]]);
    }
    // Shadow on the floor.
    ctx.beginPath();
    ctx.strokeStyle = "rgba(0,0,0,0.10)";
    ctx.lineWidth = Math.max(2, 0.02 * basis.focal / Math.max(toView(basis, [clip.laneX, 0, 0])[2], NEAR));
    for (let p = 0; p < clip.points; p++) {
      const parent = clip.parents[p];
      if (parent >= 0) {
        segment(ctx, basis, shadow[parent], shadow[p]);
      }
    }
    ctx.stroke();
    // Bones, far first.
    const bones = [];
    for (let p = 0; p < clip.points; p++) {
      const parent = clip.parents[p];
      if (parent >= 0) {
        bones.push([parent, p, (view[parent][2] + view[p][2]) / 2]);
      }
    }
    bones.sort((a, b) => b[2] - a[2]);
    ctx.lineCap = "round";
    let drawn = 0;
    for (const [parent, p, depth] of bones) {
      if (depth < NEAR) {
        continue;
      }
      ctx.beginPath();
      ctx.strokeStyle = clip.colors[clip.sides[p]] || clip.color;
      ctx.lineWidth = Math.min(8, Math.max(1.5, (0.022 * basis.focal) / depth));
      if (segment(ctx, basis, view[parent], view[p])) {
        drawn++;
      }
      ctx.stroke();
    }
    // Head-ish marker on the highest centre point, and the label above the lane.
    const label = toView(basis, [clip.laneX + (clip.minX + clip.maxX) / 2, 1.35, 0]);
    if (label[2] > NEAR) {
      const s = toScreen(basis, label);
      ctx.fillStyle = clip.color;
      ctx.font = Math.round(12 * (window.devicePixelRatio || 1)) + "px system-ui, sans-serif";
      ctx.textAlign = "center";
      ctx.fillText(clip.role + ": " + clip.name, s[0], s[1]);
      ctx.fillText("frame " + frame + " / " + clip.numFrames, s[0], s[1] + 15 * (window.devicePixelRatio || 1));
    }
    return drawn;
  }

  function drawScene() {
    const ctx = sceneCtx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, scene.width, scene.height);
    const basis = cameraBasis();
    drawGrid(ctx, basis);
    // Far lanes first.
    const order = state.clips
      .map((clip) => [clip, toView(basis, [clip.laneX, 0.5, 0])[2]])
      .sort((a, b) => b[1] - a[1]);
    let bones = 0;
    for (const [clip] of order) {
      bones += drawFigure(ctx, basis, clip, frameOf(clip, state.time));
    }
    return bones;
  }

  // ---- timeline ----
  function timelineLayout() {
    const dpr = window.devicePixelRatio || 1;
    const rowHeight = 30 * dpr;
    const top = 18 * dpr;
    const left = LABEL_WIDTH * dpr;
    const width = Math.max(10, timeline.width - left - 10 * dpr);
    const x = (seconds) => left + (seconds / state.duration) * width;
    return { dpr, rowHeight, top, left, width, x };
  }

  // The parts that do not move: axis, segments, score, where result frames came from.
  function paintTimelineBackground() {
    const canvas = document.createElement("canvas");
    canvas.width = timeline.width;
    canvas.height = timeline.height;
    const ctx = canvas.getContext("2d");
    const L = timelineLayout();
    ctx.font = Math.round(11 * L.dpr) + "px system-ui, sans-serif";
    ctx.textBaseline = "middle";
    // Seconds axis.
    ctx.fillStyle = "#666";
    ctx.strokeStyle = "#ddd";
    const tick = niceStep(state.duration / 10);
    for (let s = 0; s <= state.duration + 1e-9; s += tick) {
      const x = L.x(s);
      ctx.beginPath();
      ctx.moveTo(x, L.top - 4 * L.dpr);
      ctx.lineTo(x, timeline.height);
      ctx.stroke();
      ctx.textAlign = "center";
      ctx.fillText(formatSeconds(s, tick), x, 8 * L.dpr);
    }
    const source = state.clips[0];
    state.clips.forEach((clip, row) => {
      const y = L.top + row * L.rowHeight + 3 * L.dpr;
      const h = L.rowHeight - 6 * L.dpr;
      const x0 = L.x(0);
      const x1 = L.x(clip.numFrames * clip.frameTime);
      ctx.fillStyle = clip.color;
      ctx.textAlign = "left";
      ctx.fillText(truncate(ctx, clip.name, L.left - 12 * L.dpr), 4 * L.dpr, y + h / 2);
      if (row === 0) {
        if (!state.timeline) {
          ctx.fillStyle = "#eee";
          ctx.fillRect(x0, y, x1 - x0, h);
          ctx.fillStyle = "#777";
          ctx.fillText(state.timelineNote || "no analysis", x0 + 6, y + h / 2);
          return;
        }
        for (const s of state.timeline.segments) {
          ctx.fillStyle = KIND_COLORS[s.kind] || "#ccc";
          const a = L.x(s.start * clip.frameTime);
          const b = L.x(s.end * clip.frameTime);
          ctx.fillRect(a, y, Math.max(1, b - a), h);
        }
        const scores = state.timeline.scores;
        ctx.beginPath();
        ctx.strokeStyle = "rgba(0,0,0,0.55)";
        ctx.lineWidth = L.dpr;
        for (let f = 0; f < scores.length; f++) {
          const px = L.x((f + 0.5) * clip.frameTime);
          const py = y + h - scores[f] * h;
          if (f === 0) {
            ctx.moveTo(px, py);
          } else {
            ctx.lineTo(px, py);
          }
        }
        ctx.stroke();
        return;
      }
      if (!clip.sourceTimes) {
        ctx.fillStyle = "#eee";
        ctx.fillRect(x0, y, x1 - x0, h);
        ctx.fillStyle = "#888";
        ctx.fillText("source frames unknown (give --report)", x0 + 6, y + h / 2);
        return;
      }
      // Each pixel column: the kind of the source frame shown there.
      const times = clip.sourceTimes;
      for (let px = Math.floor(x0); px < x1; px++) {
        const seconds = ((px - L.left) / L.width) * state.duration;
        const frame = Math.min(times.length - 1, Math.max(0, Math.floor(seconds / clip.frameTime)));
        const kind = kindAt(Math.round(times[frame]));
        ctx.fillStyle = kind ? KIND_COLORS[kind] : "#ddd";
        ctx.fillRect(px, y, 1, h);
      }
      // Source frame (0 at the bottom, the last at the top) against output time, and cuts.
      const sourceFrames = Math.max(1, source.numFrames - 1);
      ctx.beginPath();
      ctx.strokeStyle = "rgba(0,0,0,0.7)";
      ctx.lineWidth = L.dpr;
      for (let f = 0; f < times.length; f++) {
        const px = L.x((f + 0.5) * clip.frameTime);
        const py = y + h - (Math.min(times[f], sourceFrames) / sourceFrames) * h;
        if (f === 0 || Math.abs(times[f] - times[f - 1]) > 3) {
          ctx.moveTo(px, py);
        } else {
          ctx.lineTo(px, py);
        }
      }
      ctx.stroke();
      ctx.fillStyle = "#000";
      for (let f = 1; f < times.length; f++) {
        if (Math.abs(times[f] - times[f - 1]) > 3) {
          ctx.fillRect(L.x(f * clip.frameTime) - L.dpr / 2, y - 2 * L.dpr, L.dpr, h + 4 * L.dpr);
        }
      }
    });
    state.timelineBackground = canvas;
  }

  function niceStep(raw) {
    const power = Math.pow(10, Math.floor(Math.log10(Math.max(raw, 1e-6))));
    for (const m of [1, 2, 5, 10]) {
      if (m * power >= raw) {
        return m * power;
      }
    }
    return 10 * power;
  }
  function formatSeconds(s, step) {
    return (step < 1 ? s.toFixed(1) : s.toFixed(0)) + " s";
  }
  function truncate(ctx, text, width) {
    if (ctx.measureText(text).width <= width) {
      return text;
    }
    let cut = text;
    while (cut.length > 1 && ctx.measureText(cut + "…").width > width) {
      cut = cut.slice(0, -1);
    }
    return cut + "…";
  }

  function drawTimeline() {
    const ctx = timelineCtx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, timeline.width, timeline.height);
    if (state.timelineBackground) {
      ctx.drawImage(state.timelineBackground, 0, 0);
    }
    const L = timelineLayout();
    // Where each result's current frame came from, on the source row.
    const source = state.clips[0];
    state.clips.forEach((clip, row) => {
      if (row === 0 || !clip.sourceTimes) {
        return;
      }
      const frame = frameOf(clip, state.time);
      if (frame < 0) {
        return;
      }
      const x = L.x(clip.sourceTimes[frame] * source.frameTime);
      const y = L.top + 3 * L.dpr;
      ctx.fillStyle = clip.color;
      ctx.beginPath();
      ctx.moveTo(x - 5 * L.dpr, y - 6 * L.dpr);
      ctx.lineTo(x + 5 * L.dpr, y - 6 * L.dpr);
      ctx.lineTo(x, y + 2 * L.dpr);
      ctx.closePath();
      ctx.fill();
    });
    const x = L.x(state.time);
    ctx.strokeStyle = "#c00";
    ctx.lineWidth = 2 * L.dpr;
    ctx.beginPath();
    ctx.moveTo(x, L.top - 2 * L.dpr);
    ctx.lineTo(x, L.top + state.clips.length * L.rowHeight);
    ctx.stroke();
  }

  // ---- the loop ----
  function resize() {
    const dpr = window.devicePixelRatio || 1;
    scene.width = Math.max(1, Math.round(scene.clientWidth * dpr));
    scene.height = Math.max(1, Math.round(scene.clientHeight * dpr));
    timeline.style.height = 22 + state.clips.length * 30 + 4 + "px";
    timeline.width = Math.max(1, Math.round(timeline.clientWidth * dpr));
    timeline.height = Math.max(1, Math.round(timeline.clientHeight * dpr));
    paintTimelineBackground();
  }

  function draw() {
    const bones = drawScene();
    drawTimeline();
    const source = state.clips[0];
    const frame = frameOf(source, state.time);
    scrub.value = String(Math.round((state.time / state.duration) * 1000));
    clock.textContent =
      state.time.toFixed(2) + " s / " + state.duration.toFixed(2) + " s, frame " + frame;
    playButton.textContent = state.playing ? "pause" : "play";
    state.draws++;
    statusBox.dataset.frame = String(frame);
    statusBox.dataset.time = state.time.toFixed(3);
    statusBox.dataset.draws = String(state.draws);
    statusBox.dataset.bones = String(bones);
    statusBox.textContent =
      "source frame " + frame + " of " + source.numFrames + ", " + bones + " bones drawn";
  }

  // One step of the loop, on the next animation frame, or after 50 ms where animation frames
  // stall (a headless browser without a display), whichever comes first.
  let last = null;
  let frameRequest = 0;
  let timer = 0;
  function schedule() {
    frameRequest = window.requestAnimationFrame(tick);
    timer = window.setTimeout(tick, 50);
  }
  function tick() {
    window.cancelAnimationFrame(frameRequest);
    window.clearTimeout(timer);
    const now = performance.now();
    if (last !== null && state.playing) {
      const dt = Math.min(0.1, Math.max(0, (now - last) / 1000));
      state.time += dt * state.speed;
      if (state.time >= state.duration) {
        state.time %= state.duration;
      }
    }
    last = now;
    draw();
    schedule();
  }

  function setTime(seconds) {
    state.time = Math.min(Math.max(seconds, 0), state.duration * 0.999999);
  }

  function step(frames) {
    state.playing = false;
    const source = state.clips[0];
    setTime((frameOf(source, state.time) + frames + 0.5) * source.frameTime);
  }

  function wire() {
    playButton.addEventListener("click", () => {
      state.playing = !state.playing;
    });
    scrub.addEventListener("input", () => setTime((Number(scrub.value) / 1000) * state.duration));
    speedSelect.addEventListener("change", () => {
      state.speed = Number(speedSelect.value) || 1;
    });
    document.getElementById("reset").addEventListener("click", fitCamera);
    let drag = null;
    scene.addEventListener("pointerdown", (event) => {
      drag = { x: event.clientX, y: event.clientY };
      scene.setPointerCapture(event.pointerId);
      scene.classList.add("dragging");
    });
    scene.addEventListener("pointermove", (event) => {
      if (!drag) {
        return;
      }
      const cam = state.camera;
      cam.yaw -= (event.clientX - drag.x) * 0.008;
      cam.pitch = Math.min(1.45, Math.max(-0.05, cam.pitch + (event.clientY - drag.y) * 0.008));
      drag = { x: event.clientX, y: event.clientY };
    });
    const endDrag = () => {
      drag = null;
      scene.classList.remove("dragging");
    };
    scene.addEventListener("pointerup", endDrag);
    scene.addEventListener("pointercancel", endDrag);
    scene.addEventListener(
      "wheel",
      (event) => {
        event.preventDefault();
        const cam = state.camera;
        cam.distance = Math.min(
          state.homeDistance * 6,
          Math.max(0.4, cam.distance * Math.exp(event.deltaY * 0.0015)),
        );
      },
      { passive: false },
    );
    timeline.addEventListener("click", (event) => {
      const rect = timeline.getBoundingClientRect();
      const L = timelineLayout();
      const x = (event.clientX - rect.left) * L.dpr;
      setTime(((x - L.left) / L.width) * state.duration);
    });
    window.addEventListener("keydown", (event) => {
      // Leave keys to the focused control (space on a focused button already clicks it).
      const target = event.target;
      if (
        target instanceof HTMLSelectElement ||
        target instanceof HTMLInputElement ||
        target instanceof HTMLButtonElement
      ) {
        return;
      }
      if (event.key === " ") {
        event.preventDefault();
        state.playing = !state.playing;
      } else if (event.key === "ArrowRight") {
        step(1);
      } else if (event.key === "ArrowLeft") {
        step(-1);
      }
    });
    window.addEventListener("resize", resize);
  }

  function legend(data) {
    const box = document.getElementById("legend");
    box.textContent = "source timeline:";
    for (const [kind, color] of Object.entries(KIND_COLORS)) {
      const swatch = document.createElement("span");
      swatch.className = "swatch";
      swatch.style.background = color;
      box.append(swatch, kind);
    }
    box.append(
      ". Black line: uniqueness score (source row) and source frame shown (result rows); black ticks: cuts; triangles: the source frame each result shows now.",
    );
    const source = data.clips[0];
    const fps = source.frame_time_secs > 0 ? 1 / source.frame_time_secs : 0;
    document.getElementById("summary").textContent =
      source.name +
      ": " +
      source.num_frames +
      " frames at " +
      fps.toFixed(3) +
      " fps, " +
      (data.clips.length - 1) +
      " result(s), mosum " +
      data.mosum_version;
  }

  async function start() {
    const response = await fetch("/motions.json");
    if (!response.ok) {
      throw new Error("/motions.json: HTTP " + response.status);
    }
    const data = await response.json();
    if (!data.clips || data.clips.length === 0) {
      throw new Error("/motions.json: no clips");
    }
    prepare(data);
    legend(data);
    const speed = Number(params.get("speed"));
    if (speed > 0) {
      state.speed = speed;
      speedSelect.value = String(speed);
    }
    const t = Number(params.get("t"));
    if (t > 0) {
      setTime(t);
    }
    wire();
    resize();
    fitCamera();
    statusBox.dataset.motions = String(state.clips.length);
    statusBox.dataset.ready = "1";
    schedule();
  }

  start().catch((error) => reportError("cannot start: " + ((error && error.message) || error)));
})();
