// plm-serve's admin page (docs/plm-serve.md, "Admin"): live progress every
// few seconds and the session list with downloads. The token lives in this
// closure only: sent as the Authorization header, never put in a URL, never
// stored; every text is set with textContent.
(function () {
  'use strict';
  const REFRESH_MS = 5000;
  const $ = (id) => document.getElementById(id);
  let token = null;
  let timer = null;

  async function adminFetch(path) {
    return fetch('/api/v1/admin/' + path, { headers: { Authorization: 'Bearer ' + token }, cache: 'no-store' });
  }

  function forget(message) {
    token = null;
    if (timer) clearInterval(timer);
    timer = null;
    $('dashboard').hidden = true;
    $('login').hidden = false;
    $('login-error').textContent = message || '';
  }

  const msOrDash = (v) => (v === null || v === undefined ? '–' : Math.round(v) + ' ms');

  function showProgress(p) {
    const s = p.sessions;
    $('p-started').textContent = s.started;
    $('p-running').textContent = s.running;
    $('p-completed').textContent = s.completed;
    $('p-aborted').textContent = s.aborted;
    $('p-in-memory').textContent = s.in_memory;
    $('p-answered').textContent = p.trials.answered;
    $('p-timeouts').textContent = p.trials.timeouts;
    $('p-median-rt').textContent = msOrDash(p.median_rt_ms);
    $('p-unreadable').textContent = p.unreadable_files;
    $('updated').textContent = 'Updated ' + new Date().toLocaleTimeString();
  }

  // Downloads through fetch (the header carries the token), saved from a blob URL.
  async function download(participant, button) {
    button.disabled = true;
    try {
      const r = await adminFetch('sessions/' + encodeURIComponent(participant));
      if (!r.ok) throw new Error('download of ' + participant + ' refused (HTTP ' + r.status + ')');
      const url = URL.createObjectURL(await r.blob());
      const a = document.createElement('a');
      a.href = url;
      a.download = participant + '.sqlite';
      document.body.appendChild(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(url), 10000);
      $('error').textContent = '';
    } catch (e) {
      $('error').textContent = e.message;
    } finally {
      button.disabled = false;
    }
  }

  function sessionRow(s) {
    const tr = document.createElement('tr');
    for (const v of [s.participant, s.status, s.answered, s.timeouts, s.in_memory ? 'yes' : 'no']) {
      const td = document.createElement('td');
      td.textContent = String(v);
      tr.appendChild(td);
    }
    const td = document.createElement('td');
    const b = document.createElement('button');
    b.type = 'button';
    b.textContent = 'Download';
    b.addEventListener('click', () => download(s.participant, b));
    td.appendChild(b);
    tr.appendChild(td);
    return tr;
  }

  function showSessions(list) {
    const rows = $('session-rows');
    rows.replaceChildren(...list.sessions.map(sessionRow));
  }

  async function refresh() {
    try {
      const [p, l] = await Promise.all([adminFetch('progress'), adminFetch('sessions')]);
      if (p.status === 401 || p.status === 403) return forget('Wrong admin token.');
      if (p.status === 404) return forget('This server has no admin token (start it with --admin-token-file).');
      if (!p.ok || !l.ok) throw new Error('the server answered HTTP ' + (p.ok ? l.status : p.status));
      showProgress(await p.json());
      showSessions(await l.json());
      $('login').hidden = true;
      $('dashboard').hidden = false;
      $('error').textContent = '';
    } catch (e) {
      // Before the first answer the dashboard is hidden: say it beside the token field.
      $($('dashboard').hidden ? 'login-error' : 'error').textContent = 'Cannot reach the server: ' + e.message;
    }
  }

  function connect() {
    const typed = $('token').value.trim();
    $('token').value = '';
    if (!typed) return forget('Type the admin token.');
    token = typed;
    refresh();
    if (timer) clearInterval(timer);
    timer = setInterval(refresh, REFRESH_MS);
  }

  $('connect').addEventListener('click', connect);
  $('token').addEventListener('keydown', (e) => { if (e.key === 'Enter') connect(); });
  $('forget').addEventListener('click', () => forget(''));
})();
