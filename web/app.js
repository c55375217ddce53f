// plm-serve client (docs/plm-serve.md): the study's screens in the browser.
// The study logic is on the server (the lab's TrialScheduler); this page
// shows what GET .../screen says, times frames and clicks on the page clock
// (requestAnimationFrame and event.timeStamp share performance.now()'s
// timeline) and posts each attempt at once, retrying until it is
// acknowledged. A reload starts the session again from the URL parameters:
// the server resumes it at the next trial. Focus loss, a hidden tab and
// leaving full screen are reported as session events.
'use strict';

(() => {
  const $ = (id) => document.getElementById(id);
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const state = { study: null, ids: null, token: null, display: null, renderer: null };

  // ---- screens ----
  function show(which) {
    for (const id of ['message', 'fixation', 'stage']) $(id).hidden = id !== which;
  }

  // Screen-text markup as DOM nodes (never as HTML): "# " headings, **bold**.
  function renderText(el, text) {
    el.replaceChildren();
    for (const line of String(text || '').split('\n')) {
      const heading = line.startsWith('# ');
      const node = document.createElement(heading ? 'h1' : 'p');
      const parts = (heading ? line.slice(2) : line).split('**');
      parts.forEach((part, i) => {
        if (i % 2) {
          const b = document.createElement('strong');
          b.textContent = part;
          node.append(b);
        } else {
          node.append(document.createTextNode(part));
        }
      });
      if (!line) node.append(document.createElement('br'));
      el.append(node);
    }
  }

  // A message screen; resolves when the button is clicked (or a key pressed, with `anyKey`).
  function message(text, button, anyKey) {
    show('message');
    renderText($('message-text'), text);
    $('message-extra').replaceChildren();
    const b = $('message-button');
    b.hidden = !button;
    if (!button) return new Promise(() => {});
    b.textContent = button;
    b.focus();
    return new Promise((resolve) => {
      const done = () => {
        b.removeEventListener('click', done);
        window.removeEventListener('keydown', key);
        resolve();
      };
      const key = (ev) => { if (anyKey && !ev.repeat) done(); };
      b.addEventListener('click', done);
      window.addEventListener('keydown', key);
    });
  }

  const fatal = (text) => message(text, null);

  // ---- the API ----
  async function request(method, path, body) {
    const init = { method, headers: {}, cache: 'no-store' };
    if (body !== undefined) {
      init.headers['Content-Type'] = 'application/json';
      init.body = JSON.stringify(body);
    }
    const r = await fetch('/api/v1' + path, init);
    let json = null;
    try { json = await r.json(); } catch (e) { json = null; }
    const after = Number(r.headers.get('Retry-After'));
    return { status: r.status, body: json, retryAfterS: Number.isFinite(after) && after > 0 ? after : null };
  }

  // Retries network failures and 5xx with back-off (the server may be
  // restarting), and 429 (too many sessions started from one address, as a
  // class behind one router does) after its Retry-After, capped at a minute,
  // with up to half a second of jitter so that the waiting pages do not all
  // come back at once.
  async function withRetry(fn) {
    for (let delay = 250; ; delay = Math.min(delay * 2, 4000)) {
      let wait = delay;
      try {
        const r = await fn();
        if (r.status < 500 && r.status !== 429) return r;
        if (r.status === 429) {
          message('Many participants are starting the study at this moment. It begins for you in a few seconds…', null);
          if (r.retryAfterS) wait = Math.min(r.retryAfterS, 60) * 1000 + Math.random() * 500;
        }
      } catch (e) { /* offline or the server is down: try again */ }
      await sleep(wait);
    }
  }

  // Creates or resumes the session; the screen to show, or null when refused (shown).
  async function startSession() {
    const r = await withRetry(() => request('POST', '/sessions', { ...state.ids, display: state.display }));
    if (r.status === 200 || r.status === 201) {
      state.token = r.body.token;
      return r.body.screen;
    }
    if (r.status === 409 && r.body && r.body.error === 'completed') {
      showEnd({ status: 'completed', text: 'You have completed this study already. Thank you!', completion: r.body.completion });
      return null;
    }
    fatal((r.body && r.body.message) || 'This study cannot be started now.');
    return null;
  }

  // A call on the session; a restarted server has forgotten the token: start again, then retry.
  async function call(method, what, body) {
    for (;;) {
      const r = await withRetry(() => request(method, '/sessions/' + state.token + '/' + what, body));
      if (r.status === 404 && r.body && r.body.error === 'unknown_session') {
        if (!(await startSession())) return null;
        continue;
      }
      return r;
    }
  }

  // ---- pauses: focus, visibility, full screen (serve/page_events.h) ----
  // Each reported with the event's own time stamp (the page clock of the
  // attempts), so a lab can leave out trials the participant was away from.
  // Best effort: one try, kept alive through an unload; none before the
  // session exists (so full screen entered at the consent is not recorded).
  function reportEvent(kind, t_ms) {
    if (!state.token) return;
    fetch('/api/v1/sessions/' + state.token + '/events', {
      method: 'POST', headers: { 'Content-Type': 'application/json' }, cache: 'no-store', keepalive: true,
      body: JSON.stringify({ kind, t_ms: Math.max(0, t_ms) }),
    }).catch(() => { /* offline: the pause goes unrecorded */ });
  }
  function watchPauses() {
    window.addEventListener('blur', (ev) => reportEvent('focus_lost', ev.timeStamp));
    window.addEventListener('focus', (ev) => reportEvent('focus_gained', ev.timeStamp));
    document.addEventListener('visibilitychange', (ev) =>
      reportEvent(document.visibilityState === 'hidden' ? 'page_hidden' : 'page_visible', ev.timeStamp));
    document.addEventListener('fullscreenchange', (ev) =>
      reportEvent(document.fullscreenElement ? 'fullscreen_enter' : 'fullscreen_exit', ev.timeStamp));
  }

  // ---- the attempt not yet acknowledged survives a reload ----
  const pendingKey = () => 'plm-serve-pending-' + state.ids.participant;
  const savePending = (report) => { try { localStorage.setItem(pendingKey(), JSON.stringify(report)); } catch (e) { /* private mode */ } };
  const clearPending = () => { try { localStorage.removeItem(pendingKey()); } catch (e) { /* private mode */ } };
  function loadPending() {
    try { return JSON.parse(localStorage.getItem(pendingKey()) || 'null'); } catch (e) { return null; }
  }

  // Posts an attempt until the server answers it; the screen to show next.
  async function postAttempt(report) {
    savePending(report);
    const r = await call('POST', 'attempts', report);
    clearPending();
    if (!r) return null;
    if (r.status === 200) {
      const s = await call('GET', 'screen');
      return s && s.body;
    }
    if (r.status === 409) return r.body.screen;  // not the attempt shown any more: go on from the screen now
    fatal('Something went wrong (' + r.status + '). Please contact the researcher.');
    return null;
  }

  // ---- a trial ----
  function nextFrame() { return new Promise((r) => requestAnimationFrame(r)); }

  async function fixation(f) {
    show('fixation');
    $('fixation-text').textContent = f.text;
    const start = await nextFrame();
    for (let t = start; t - start < f.seconds * 1000; t = await nextFrame()) { /* wait on frames */ }
  }

  // Shows the four walkers until two are selected or the limit runs out.
  function runTrial(trial) {
    const canvas = $('stage');
    show('stage');
    return new Promise((resolve) => {
      const selected = [false, false, false, false];
      const clicks = [], frames = [];
      let onset = null, done = false;
      const at = (ts) => Math.max(ts, clicks.length ? clicks[clicks.length - 1].t_ms : onset);
      const choose = (position, ts, input) => {
        if (onset === null || done || position < 0) return;
        clicks.push({ position, t_ms: at(ts), input });
        selected[position] = !selected[position];
        if (selected.filter(Boolean).length === 2) finish(false);
      };
      const onPointer = (ev) => {
        if (ev.button !== 0) return;
        const r = canvas.getBoundingClientRect();
        choose(state.renderer.quadrantAt(ev.clientX - r.left, ev.clientY - r.top), ev.timeStamp, 'mouse');
      };
      const onKey = (ev) => {
        if (!ev.repeat && ev.key >= '1' && ev.key <= '4') choose(Number(ev.key) - 1, ev.timeStamp, 'keyboard');
      };
      const frame = (ts) => {
        if (done) return;
        if (onset === null) onset = ts;
        else if (frames.length < 4000) frames.push(Math.max(ts, frames.length ? frames[frames.length - 1] : onset));
        if (ts - onset >= trial.time_limit_s * 1000) return finish(true);
        state.renderer.draw(trial, (ts - onset) / 1000, selected);
        requestAnimationFrame(frame);
      };
      function finish(timeout) {
        done = true;
        canvas.removeEventListener('pointerdown', onPointer);
        window.removeEventListener('keydown', onKey);
        resolve({ onset_ms: onset, frames_ms: frames, clicks: timeout ? [] : clicks, timeout });
      }
      canvas.addEventListener('pointerdown', onPointer);
      window.addEventListener('keydown', onKey);
      requestAnimationFrame(frame);
    });
  }

  let attemptCounter = 0;
  function attemptId() {
    const rnd = new Uint32Array(2);
    crypto.getRandomValues(rnd);
    return 'a' + rnd[0].toString(36) + rnd[1].toString(36) + '-' + (attemptCounter++);
  }

  async function trialScreen(screen) {
    await fixation(screen.fixation);
    const t = screen.trial;
    const result = await runTrial(t);
    return postAttempt({ attempt_id: attemptId(), practice: screen.practice, trial: t.trial, attempt: t.attempt,
                         slot: t.slot, ...result });
  }

  // ---- the end ----
  function showEnd(screen) {
    show('message');
    renderText($('message-text'), screen.text || (screen.status === 'completed' ? 'Thank you!' : 'The session has ended.'));
    $('message-button').hidden = true;
    const extra = $('message-extra');
    extra.replaceChildren();
    const c = screen.completion;
    if (!c) return;
    if (c.code) {
      const code = document.createElement('code');
      code.textContent = c.code;
      extra.append('Your completion code: ', code);
    }
    if (c.url && /^https?:\/\//.test(c.url)) {
      const a = document.createElement('a');
      a.href = c.url;
      a.textContent = 'Return to the study platform';
      extra.append(document.createElement('br'), a);
      setTimeout(() => window.location.assign(c.url), 5000);
    }
  }

  // ---- start-up ----
  // The refresh rate from the spacing of animation frames (median of 40).
  async function estimateRefresh() {
    const t = [];
    for (let i = 0; i < 41; ++i) t.push(await nextFrame());
    const d = t.slice(1).map((x, i) => x - t[i]).sort((a, b) => a - b);
    const median = d[Math.floor(d.length / 2)];
    return median > 0 ? 1000 / median : 0;
  }

  // Refused politely before the consent: no id, a small screen, touch only, no WebGL2.
  function refusal(study, ids) {
    if (!ids.participant)
      return 'Please open this study from the link on the study platform (the link names you with ' +
             study.participant_param + ').';
    if (!/^[A-Za-z0-9_-]{1,64}$/.test(ids.participant)) return 'The participant id in the link is not valid.';
    if (screen.width < study.min_screen_width_px || screen.height < study.min_screen_height_px)
      return 'Sorry, this study needs a screen of at least ' + study.min_screen_width_px + ' × ' +
             study.min_screen_height_px + ' pixels. Please use a larger screen.';
    // Touch only: a coarse pointer and no fine one (a browser without any pointer, e.g. headless, is not refused).
    if (window.matchMedia('(any-pointer: coarse)').matches && !window.matchMedia('(any-pointer: fine)').matches)
      return 'Sorry, this study needs a mouse or a trackpad; it cannot be done on a touch screen alone.';
    if (!state.renderer)
      return 'Sorry, this study needs a browser with WebGL 2 (a recent Chrome, Firefox, Edge or Safari).' +
             (state.rendererError ? ' [' + state.rendererError + ']' : '');
    return null;
  }

  async function run(screen) {
    while (screen) {
      if (screen.kind === 'end') return showEnd(screen);
      if (screen.kind === 'trial') {
        screen = await trialScreen(screen);
        continue;
      }
      await message(screen.text, 'Continue', true);
      const r = await call('POST', 'proceed', { screen_id: screen.screen_id });
      screen = r && r.status === 200 ? r.body : null;
    }
  }

  async function main() {
    state.study = (await withRetry(() => request('GET', '/study'))).body;
    const p = new URLSearchParams(window.location.search), s = state.study;
    state.ids = { participant: p.get(s.participant_param) || '', study: p.get(s.study_param) || '',
                  session: p.get(s.session_param) || '' };
    try { state.renderer = PlmRender.create($('stage')); } catch (e) { state.renderer = null; state.rendererError = e.message; }
    const refused = refusal(s, state.ids);
    if (refused) return fatal(refused);
    if (s.consent) {
      await message(s.consent, 'I agree');
      // Full screen needs the click that just happened; refusing it is allowed.
      if (document.documentElement.requestFullscreen) document.documentElement.requestFullscreen().catch(() => {});
    }
    message('Loading the study…', null);
    const stimuli = (await withRetry(() => request('GET', '/stimuli'))).body;
    state.renderer.load(stimuli);
    state.display = { width: screen.width, height: screen.height, refresh_hz: await estimateRefresh(),
                      renderer: String(state.renderer.renderer || '').slice(0, 200) };
    let first = await startSession();
    if (!first) return;
    watchPauses();
    // An answer a reload interrupted goes in first (or is found recorded already).
    const pending = loadPending();
    if (pending) {
      const next = await postAttempt(pending);
      if (next) first = next;
    }
    return run(first);
  }

  main().catch((e) => fatal('Something went wrong: ' + e.message + '. Please reload the page.'));
})();
