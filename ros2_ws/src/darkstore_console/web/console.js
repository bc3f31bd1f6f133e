// darkstore console: the live store, the queue, the charts and bag replay.
// Everything comes from the console server (WebSocket /ws and /api/*); no external asset.
'use strict';

(function () {
  const ABC = { A: [220, 38, 38], B: [245, 158, 11], C: [59, 130, 246] };
  const ROBOT_COLORS = ['#0f766e', '#be185d', '#4d7c0f', '#7c2d12', '#1e3a8a', '#a21caf',
    '#b45309', '#155e75', '#3f6212', '#831843'];
  const MODE_COLORS = { IDLE: '#9ca3af', MOVING: '#10b981', PICKING: '#f59e0b',
    BLOCKED: '#ef4444', DROPPING: '#8b5cf6', PAUSED: '#111827', E_STOP: '#dc2626' };

  const TABLE_PERIOD_MS = 250;
  const $ = (id) => document.getElementById(id);
  const view = {
    mode: 'live', token: '', role: '', who: '', layout: null, state: null,
    layouts: {}, robotIndex: {}, cell: 0, ox: 0, oy: 0,
    lag: [], lagServer: [], received: 0, lastStamp: {}, replay: null,
    background: { key: '', canvas: null }, drawn: {}, tablesAt: 0, tablesTimer: null,
    busyMs: 0,
  };
  window.darkstore = view;

  // ------------------------------------------------------------- token
  function readToken() {
    const m = /(?:^#|&)token=([^&]+)/.exec(location.hash);
    if (m) {
      sessionStorage.setItem('darkstore-token', decodeURIComponent(m[1]));
      history.replaceState(null, '', location.pathname + location.search);
    }
    return sessionStorage.getItem('darkstore-token') || '';
  }

  function api(path, options) {
    const opts = Object.assign({ headers: {} }, options || {});
    opts.headers = Object.assign({ Authorization: 'Bearer ' + view.token }, opts.headers);
    return fetch(path, opts).then(async (res) => {
      let body = null;
      try { body = await res.json(); } catch (e) { body = null; }
      return { status: res.status, ok: res.ok, body: body };
    });
  }
  view.api = api;

  // --------------------------------------------------------- drawing
  function robotColor(id) {
    if (!(id in view.robotIndex)) view.robotIndex[id] = Object.keys(view.robotIndex).length;
    return ROBOT_COLORS[view.robotIndex[id] % ROBOT_COLORS.length];
  }
  view.robotColor = robotColor;

  function cellCenter(r, c) {
    return [view.ox + (c + 0.5) * view.cell, view.oy + (r + 0.5) * view.cell];
  }
  view.cellCenter = cellCenter;

  function drawStore(layout, state) {
    const canvas = $('store');
    const ctx = canvas.getContext('2d');
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    if (!layout) {
      ctx.fillStyle = '#6b7280';
      ctx.fillText('waiting for the latched layout…', 20, 30);
      return;
    }
    const cell = Math.floor(Math.min(canvas.width / layout.cols, canvas.height / layout.rows));
    view.cell = cell;
    view.ox = Math.floor((canvas.width - cell * layout.cols) / 2);
    view.oy = Math.floor((canvas.height - cell * layout.rows) / 2);
    const key = `${layout.hash}|${canvas.width}x${canvas.height}`;
    if (view.background.key !== key) {
      // The shelves change only with the layout: drawn once, then copied at each update.
      const bg = document.createElement('canvas');
      bg.width = canvas.width;
      bg.height = canvas.height;
      drawShelves(bg.getContext('2d'), layout, cell);
      view.background = { key: key, canvas: bg };
    }
    ctx.drawImage(view.background.canvas, 0, 0);
    drawRobots(ctx, state, cell);
    canvas.dataset.layout = layout.hash;
  }

  function drawShelves(ctx, layout, cell) {
    const maxF = Math.max(1e-9, ...layout.slots.map((s) => s.f));
    const slotAt = {};
    for (const s of layout.slots) slotAt[s.r + ',' + s.c] = s;
    for (let r = 0; r < layout.rows; r++) {
      for (let c = 0; c < layout.cols; c++) {
        const ch = layout.cells[r][c];
        const x = view.ox + c * cell, y = view.oy + r * cell;
        if (ch === '#') {
          const s = slotAt[r + ',' + c];
          if (s && s.sku !== null) {
            const rgb = ABC[s.abc] || [156, 163, 175];
            const a = 0.25 + 0.75 * Math.sqrt(s.f / maxF);
            ctx.fillStyle = `rgba(${rgb[0]},${rgb[1]},${rgb[2]},${a.toFixed(3)})`;
          } else {
            ctx.fillStyle = '#d1d5db';
          }
        } else if (ch === 'D' || ch === 'S') {
          ctx.fillStyle = '#7c3aed';
        } else {
          ctx.fillStyle = '#ffffff';
        }
        ctx.fillRect(x, y, cell, cell);
        ctx.strokeStyle = '#e5e7eb';
        ctx.strokeRect(x + 0.5, y + 0.5, cell - 1, cell - 1);
      }
    }
  }

  function drawRobots(ctx, state, cell) {
    if (!state) return;
    for (const rb of state.robots) {
      const color = robotColor(rb.id);
      if (rb.trail.length > 1) {
        ctx.strokeStyle = color;
        ctx.globalAlpha = 0.45;
        ctx.lineWidth = Math.max(2, cell * 0.12);
        ctx.beginPath();
        rb.trail.forEach((p, i) => {
          const [x, y] = cellCenter(p[0], p[1]);
          const q = rb.trail[i - 1];
          // A gap (samples the console skipped at full speed) is left open, not drawn across.
          if (i === 0 || Math.abs(p[0] - q[0]) + Math.abs(p[1] - q[1]) > 1) ctx.moveTo(x, y);
          else ctx.lineTo(x, y);
        });
        ctx.stroke();
        ctx.globalAlpha = 1;
        ctx.lineWidth = 1;
      }
    }
    for (const rb of state.robots) {
      const [x, y] = cellCenter(rb.row, rb.col);
      ctx.beginPath();
      ctx.arc(x, y, cell * 0.42, 0, 2 * Math.PI);
      ctx.fillStyle = MODE_COLORS[rb.mode] || '#9ca3af';
      ctx.fill();
      ctx.beginPath();
      ctx.arc(x, y, cell * 0.3, 0, 2 * Math.PI);
      ctx.fillStyle = robotColor(rb.id);
      ctx.fill();
      ctx.fillStyle = '#111827';
      ctx.font = `${Math.max(9, Math.floor(cell * 0.3))}px sans-serif`;
      ctx.fillText(rb.id, x + cell * 0.32, y - cell * 0.3);
    }
    ctx.canvas.dataset.robots = JSON.stringify(state.robots.map((r) => [r.id, r.row, r.col]));
  }

  function drawChart(id, points, color, fmt, tEnd) {
    const canvas = $(id);
    const ctx = canvas.getContext('2d');
    const w = canvas.width, h = canvas.height, padL = 44, padB = 14;
    ctx.clearRect(0, 0, w, h);
    const pts = (points || []).filter((p) => p[1] !== null && (tEnd === undefined || p[0] <= tEnd));
    ctx.strokeStyle = '#e5e7eb';
    ctx.strokeRect(padL + 0.5, 0.5, w - padL - 1, h - padB - 1);
    if (!points || !points.length) return;
    const t0 = points[0][0];
    const t1 = tEnd === undefined ? points[points.length - 1][0] : Math.max(t0 + 1, tEnd);
    const vmax = Math.max(1e-9, ...pts.map((p) => p[1])) * 1.1;
    ctx.fillStyle = '#6b7280';
    ctx.font = '10px sans-serif';
    ctx.fillText(fmt(vmax), 2, 10);
    ctx.fillText(fmt(0), 2, h - padB);
    ctx.fillText(`${Math.round(t1 - t0)} s`, w - 30, h - 2);
    if (!pts.length) return;
    ctx.strokeStyle = color;
    ctx.lineWidth = 1.5;
    ctx.beginPath();
    pts.forEach((p, i) => {
      const x = padL + (w - padL) * (p[0] - t0) / Math.max(1, t1 - t0);
      const y = (h - padB) * (1 - p[1] / vmax);
      if (i === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
    });
    ctx.stroke();
    const last = pts[pts.length - 1][1];
    ctx.fillStyle = color;
    ctx.fillText(fmt(last), w - 70, 12);
  }

  function drawCharts(charts, tEnd) {
    if (!charts) return;
    drawChart('chart-throughput', charts.throughput, '#047857', (v) => v.toFixed(1), tEnd);
    drawChart('chart-latency', charts.latency, '#1d4ed8', (v) => v.toFixed(1), tEnd);
    drawChart('chart-blocked', charts.blocked, '#b91c1c', (v) => (100 * v).toFixed(1) + ' %', tEnd);
  }

  // ----------------------------------------------------------- tables
  function cell(tr, text, cls) {
    const td = document.createElement('td');
    td.textContent = text;
    if (cls) td.className = cls;
    tr.appendChild(td);
    return td;
  }

  function renderRobots(state) {
    const body = $('robots').querySelector('tbody');
    body.textContent = '';
    const select = $('pick-robot');
    const known = new Set([...select.options].map((o) => o.value));
    for (const rb of state.robots) {
      const tr = document.createElement('tr');
      tr.dataset.id = rb.id;
      const name = cell(tr, rb.id);
      name.style.color = robotColor(rb.id);
      cell(tr, `(${rb.row}, ${rb.col})`, 'cell mono');
      cell(tr, rb.mode, 'mode');
      cell(tr, rb.active || '–');
      cell(tr, `${rb.picked.length}/${rb.picked.length + rb.remaining.length}`);
      const td = cell(tr, '');
      if (view.role !== 'viewer' && view.mode === 'live') {
        const key = rb.id === 'robot' ? '' : rb.id;
        const paused = rb.mode === 'PAUSED' || Boolean(state.paused && state.paused[key]);
        if (paused && rb.mode !== 'PAUSED') tr.querySelector('td.mode').textContent = 'PAUSED';
        const b = document.createElement('button');
        b.className = 'pause';
        b.textContent = paused ? 'resume' : 'pause';
        b.onclick = () => act('/api/robots/pause', { robot_id: key, paused: !paused }, $('pick-result'));
        td.appendChild(b);
      }
      body.appendChild(tr);
      if (!known.has(rb.id) && rb.id !== 'robot') {
        const o = document.createElement('option');
        o.value = o.textContent = rb.id;
        select.appendChild(o);
      }
    }
  }

  function goalText(goal) {
    // A pick-list this console sent as an execute_pick_list goal: its feedback, then its result.
    // The last feedback stays beside the result (a short pick-list is over in a blink).
    if (!goal) return '–';
    const f = goal.feedback;
    const fb = f ? `${f.picks_done}/${f.picks_total} picks · ${f.steps} steps · (${f.row}, ${f.col})` : '';
    if (goal.result) {
      const r = goal.result;
      return `result ${r.state}${r.error ? ' ' + r.error : ''}${r.reason ? ': ' + r.reason : ''}` +
        (f ? ` · last feedback ${fb}` : '');
    }
    return f ? `feedback ${fb}` : 'goal accepted';
  }

  function renderQueue(state) {
    const body = $('queue').querySelector('tbody');
    body.textContent = '';
    for (const pl of state.lists) {
      const tr = document.createElement('tr');
      tr.dataset.id = pl.id;
      cell(tr, pl.id, 'mono');
      cell(tr, pl.state, 'state state-' + pl.state);
      cell(tr, pl.robot || '–');
      cell(tr, pl.optimal ? `${pl.steps} (opt ${pl.optimal})` : String(pl.steps), 'steps');
      cell(tr, `${pl.picks_done}/${pl.picks_total}`);
      cell(tr, pl.error ? `${pl.error}: ${pl.reason}` : pl.reason, 'reason small');
      cell(tr, goalText(pl.goal), 'goal small');
      const td = cell(tr, '');
      if (view.role !== 'viewer' && view.mode === 'live' &&
          (pl.state === 'ACCEPTED' || pl.state === 'IN_PROGRESS')) {
        const b = document.createElement('button');
        b.textContent = 'cancel';
        b.onclick = () => act('/api/pick_lists/' + encodeURIComponent(pl.id) + '/cancel', {}, $('pick-result'));
        td.appendChild(b);
      }
      body.appendChild(tr);
    }
    $('counts').textContent = Object.entries(state.counts).filter((e) => e[1])
      .map((e) => `${e[0].toLowerCase()} ${e[1]}`).join(' · ');
  }

  function renderAudit(state) {
    const ul = $('audit');
    ul.textContent = '';
    for (const a of state.audit || []) {
      const li = document.createElement('li');
      li.textContent = `${a.when} ${a.who} (${a.role}) ${a.action} ${JSON.stringify(a.detail)} → ${a.outcome}`;
      ul.appendChild(li);
    }
    const jobs = $('jobs');
    jobs.textContent = '';
    for (const j of state.jobs || []) {
      const li = document.createElement('li');
      li.dataset.job = j.id;
      li.dataset.stage = j.stage;
      let text = `#${j.id} ${j.files.join(', ')} (${j.format}) by ${j.who}: ${j.stage}`;
      if (j.stage === 'slotting' && j.progress) text += ` (${j.progress.stage} ${(100 * j.progress.share).toFixed(0)} %${j.progress.best ? ', best ' + j.progress.best.toFixed(2) : ''})`;
      if (j.report) text += j.report.ok ? ` — ${j.report.lines} order lines, ${j.report.orders} orders, ${j.report.validation.rows_read - j.report.validation.rows_kept} rows skipped` : ` — ${j.report.error}`;
      if (j.result) text += ` — ${j.result.success ? 'layout ' + j.result.layout_hash.slice(0, 12) : j.result.message}`;
      li.textContent = text;
      jobs.appendChild(li);
    }
    const diag = $('diagnostics');
    diag.textContent = '';
    for (const d of state.diagnostics || []) {
      const li = document.createElement('li');
      li.textContent = `${d.name}: ${d.message}`;
      if (d.level >= 2) li.className = 'error';
      diag.appendChild(li);
    }
  }

  function fresh(part, value) {
    // Whether ``part`` must be redrawn: what it shows differs from what it showed last.
    const text = `${view.mode}|${view.role}|${JSON.stringify(value)}`;
    if (view.drawn[part] === text) return false;
    view.drawn[part] = text;
    return true;
  }

  function render(state, layout, tEnd) {
    // At full graph speed most updates move robots only: the store is drawn at every
    // update (the shelves only with the layout); tables and charts only when what they
    // show changed and, live, at most every TABLE_PERIOD_MS (a table changing 20 times
    // a second cannot be read, and laying it out costs the browser more than the canvas).
    drawStore(layout, state);
    if (!state) return;
    if (view.mode !== 'live') {
      renderTables(state, layout, tEnd);
      return;
    }
    const wait = view.tablesAt + TABLE_PERIOD_MS - performance.now();
    if (wait <= 0) {
      view.tablesAt = performance.now();
      renderTables(state, layout, tEnd);
    } else if (!view.tablesTimer) {
      view.tablesTimer = setTimeout(() => {
        view.tablesTimer = null;
        view.tablesAt = performance.now();
        if (view.mode === 'live') renderTables(view.state, view.layout);
      }, wait);
    }
  }

  function renderTables(state, layout, tEnd) {
    const robots = state.robots.map((r) => [r.id, r.row, r.col, r.mode, r.active,
      r.picked.length, r.remaining.length]);
    if (fresh('robots', [robots, state.paused])) renderRobots(state);
    if (fresh('queue', [state.lists, state.counts])) renderQueue(state);
    if (view.mode === 'live' && fresh('audit', [state.audit, state.jobs, state.diagnostics])) {
      renderAudit(state);
    }
    const charts = view.mode === 'live' ? state.charts : view.replay && view.replay.data.charts;
    if (fresh('charts', view.mode === 'live' ? charts : [view.replay && view.replay.data.bag, tEnd])) {
      drawCharts(charts, tEnd);
    }
    $('layout-info').textContent = layout ? `layout ${layout.hash.slice(0, 12)} · ${layout.method} · ${layout.rows}×${layout.cols}` : '';
  }

  // ---------------------------------------------------------- actions
  function act(path, body, out) {
    return api(path, { method: 'POST', headers: { 'Content-Type': 'application/json' }, body: JSON.stringify(body) })
      .then((r) => {
        out.textContent = `${r.status}: ${r.body ? (r.body.error || r.body.message || JSON.stringify(r.body)) : ''}`;
        out.className = r.ok ? 'muted' : 'error';
        return r;
      });
  }

  $('pick-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    const skus = $('pick-skus').value.split(/[\s,]+/).filter(Boolean).map(Number);
    if (skus.some((s) => !Number.isInteger(s))) {
      $('pick-result').textContent = 'SKUs must be integers';
      $('pick-result').className = 'error';
      return;
    }
    const body = { skus: skus, priority: Number($('pick-priority').value), robot_id: $('pick-robot').value };
    if ($('pick-id').value.trim()) body.id = $('pick-id').value.trim();
    act('/api/pick_lists', body, $('pick-result'));
  });

  $('upload-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    const form = new FormData();
    form.append('format', $('upload-format').value);
    if ($('upload-skus').value) form.append('n_skus', $('upload-skus').value);
    for (const f of $('upload-files').files) form.append('files', f, f.name);
    $('upload-result').textContent = 'uploading…';
    api('/api/upload', { method: 'POST', body: form }).then((r) => {
      const b = r.body || {};
      $('upload-result').textContent = `${r.status}: ${b.error || (b.job ? 'valid, re-slotting (job #' + b.job.id + ')' : '')}`;
      $('upload-result').className = r.ok ? 'muted' : 'error';
    });
  });

  // -------------------------------------------------------------- live
  let ws = null;
  function connect() {
    const proto = location.protocol === 'https:' ? 'wss:' : 'ws:';
    ws = new WebSocket(`${proto}//${location.host}/ws?token=${encodeURIComponent(view.token)}`);
    ws.onopen = () => { $('conn').textContent = 'live'; $('conn').className = 'badge on'; };
    ws.onclose = () => {
      $('conn').textContent = 'offline';
      $('conn').className = 'badge off';
      setTimeout(check, 1500);
    };
    ws.onmessage = (ev) => {
      const msg = JSON.parse(ev.data);
      if (msg.type === 'hello') {
        view.role = msg.role;
        view.who = msg.who;
        document.body.className = msg.role;
        $('who').textContent = `${msg.who} · ${msg.role}`;
      } else if (msg.type === 'layout') {
        view.layout = msg.layout;
        view.layouts[msg.layout.hash] = msg.layout;
        if (view.mode === 'live') render(view.state, view.layout);
      } else if (msg.type === 'state') {
        const now = Date.now() / 1000;
        const t0 = performance.now();
        for (const rb of msg.robots) {
          if (rb.stamp && view.lastStamp[rb.id] !== rb.stamp) {
            // Update lag: robot_state stamp -> this page (and -> the server's rendering).
            view.lastStamp[rb.id] = rb.stamp;
            if (view.lag.length >= 20000) { view.lag.shift(); view.lagServer.shift(); }
            view.lag.push(now - rb.stamp);
            view.lagServer.push(msg.rendered - rb.stamp);
          }
        }
        view.received++;
        view.state = msg;
        if (view.mode === 'live') render(view.state, view.layout);
        view.busyMs += performance.now() - t0;  // parse excluded: the script's own cost
        ws.send('ack');  // drawn: the server may send the next (the newest) state
      }
    };
  }

  function check() {
    // A refused WebSocket gives no reason: ask the API, show it, then connect.
    api('/api/state').then((r) => {
      if (r.status === 401 || r.status === 403) {
        $('login').hidden = false;
        $('login-error').textContent = r.body ? r.body.error : 'refused';
        return;
      }
      $('login').hidden = true;
      connect();
    }).catch(() => setTimeout(check, 2000));
  }

  $('login-form').addEventListener('submit', (ev) => {
    ev.preventDefault();
    view.token = $('token-input').value.trim();
    sessionStorage.setItem('darkstore-token', view.token);
    check();
  });

  // ------------------------------------------------------------ replay
  function setMode(mode) {
    view.mode = mode;
    $('tab-live').classList.toggle('active', mode === 'live');
    $('tab-replay').classList.toggle('active', mode === 'replay');
    $('replay-panel').hidden = mode !== 'replay';
    if (mode === 'live') render(view.state, view.layout);
    else { loadBags(); if (view.replay) showFrame(view.replay.index); }
  }
  $('tab-live').onclick = () => setMode('live');
  $('tab-replay').onclick = () => setMode('replay');

  function loadBags() {
    return api('/api/bags').then((r) => {
      const sel = $('bag-select');
      const keep = sel.value;
      sel.textContent = '';
      for (const b of (r.body && r.body.bags) || []) {
        const o = document.createElement('option');
        o.value = b.name;
        o.textContent = `${b.name} (${(b.bytes / 1024).toFixed(0)} kB${b.closed ? '' : ', open'})`;
        sel.appendChild(o);
      }
      if (keep) sel.value = keep;
    });
  }
  view.loadBags = loadBags;
  $('bag-refresh').onclick = loadBags;

  function openBag(name) {
    $('replay-status').textContent = 'reading the bag…';
    return api('/api/replay?bag=' + encodeURIComponent(name)).then((r) => {
      if (!r.ok) {
        $('replay-status').textContent = `${r.status}: ${r.body && r.body.error}`;
        return r;
      }
      const data = r.body;
      view.replay = { name: name, data: data, index: 0, playing: false, t: 0, ended: false };
      $('timeline').max = String(data.frames.length - 1);
      $('timeline').disabled = false;
      $('play').disabled = false;
      $('replay-status').textContent = `${data.frames.length} frames, ${data.duration.toFixed(1)} s`;
      showFrame(0);
      return r;
    });
  }
  view.openBag = openBag;
  $('bag-open').onclick = () => openBag($('bag-select').value);

  function frameAt(t) {
    const frames = view.replay.data.frames;
    let lo = 0, hi = frames.length - 1;
    while (lo < hi) {
      const mid = (lo + hi + 1) >> 1;
      if (frames[mid].t <= t) lo = mid; else hi = mid - 1;
    }
    return lo;
  }

  function showFrame(i) {
    const rp = view.replay;
    const frames = rp.data.frames;
    rp.index = Math.max(0, Math.min(frames.length - 1, i));
    const f = frames[rp.index];
    rp.t = f.t;
    rp.ended = rp.index === frames.length - 1;
    $('timeline').value = String(rp.index);
    $('frame-label').textContent = `${f.t.toFixed(2)} / ${rp.data.duration.toFixed(2)} s · frame ${rp.index + 1}/${frames.length}`;
    if (view.mode === 'replay') render(f.state, rp.data.layouts[f.state.layout_hash] || null, rp.data.start + f.t);
  }
  view.showFrame = showFrame;

  $('timeline').addEventListener('input', () => showFrame(Number($('timeline').value)));

  let last = 0;
  function tick(now) {
    const rp = view.replay;
    if (!rp || !rp.playing) return;
    const speed = Math.max(0.01, Number($('speed').value) || 1);
    const dt = last ? (now - last) / 1000 : 0;
    last = now;
    const t = rp.t + dt * speed;
    if (t >= rp.data.duration) {
      showFrame(rp.data.frames.length - 1);
      rp.playing = false;
      $('play').textContent = '▶';
      return;
    }
    const idx = frameAt(t);
    if (idx !== rp.index) showFrame(idx);
    rp.t = t;
    requestAnimationFrame(tick);
  }

  function play() {
    const rp = view.replay;
    if (!rp) return;
    if (rp.playing) { rp.playing = false; $('play').textContent = '▶'; return; }
    if (rp.ended) showFrame(0);
    rp.playing = true;
    $('play').textContent = '⏸';
    last = 0;
    requestAnimationFrame(tick);
  }
  view.play = play;
  $('play').onclick = play;

  // ------------------------------------------------------------ hover
  $('store').addEventListener('mousemove', (ev) => {
    const layout = view.mode === 'live' ? view.layout : view.replay && view.replay.data.layouts[view.replay.data.frames[view.replay.index].state.layout_hash];
    const tip = $('tooltip');
    if (!layout || !view.cell) { tip.hidden = true; return; }
    const rect = ev.target.getBoundingClientRect();
    const c = Math.floor((ev.clientX - rect.left - view.ox) / view.cell);
    const r = Math.floor((ev.clientY - rect.top - view.oy) / view.cell);
    const s = layout.slots.find((x) => x.r === r && x.c === c);
    if (!s) { tip.hidden = true; return; }
    tip.textContent = s.sku === null ? `(${r}, ${c}) empty shelf` : `${s.name} · SKU ${s.sku} · class ${s.abc} · in ${(100 * s.f).toFixed(1)} % of orders · (${r}, ${c})`;
    tip.style.left = (ev.offsetX + 14) + 'px';
    tip.style.top = (ev.offsetY + 40) + 'px';
    tip.hidden = false;
  });
  $('store').addEventListener('mouseleave', () => { $('tooltip').hidden = true; });

  view.token = readToken();
  drawStore(null, null);
  check();
})();
