// The McGurk test runner: practice, the McGurk trials in an order seeded by
// the participant code, the three closing questions, the optional Turing
// block, then the results as JSON (read by lib/eval mcgurk.hpp
// parseResults) and CSV. File formats: docs/file-formats.md.
//
// The closing questions come before the Turing block on purpose: question 2
// ("could you tell some were computer generated?") must be asked before the
// participant is told that some clips were.
(function () {
  'use strict';

  const RESULTS_FORMAT = 'hierface-mcgurk-results';

  // ---- presentation order: the same steps as orderSeed / seededOrder in
  // lib/eval/src/mcgurk_manifest.cpp, so an analysis can check the order.

  function orderSeed(participant, block) {
    let h = 2166136261;
    for (const byte of new TextEncoder().encode(participant + '/' + block)) {
      h = Math.imul(h ^ byte, 16777619) >>> 0;
    }
    return h === 0 ? 0x9e3779b9 : h;
  }

  function seededOrder(seed, n) {
    const order = Array.from({ length: n }, (_, i) => i);
    let x = seed === 0 ? 0x9e3779b9 : seed >>> 0;
    for (let i = n - 1; i > 0; i--) {
      x = (x ^ (x << 13)) >>> 0;
      x = (x ^ (x >>> 17)) >>> 0;
      x = (x ^ (x << 5)) >>> 0;
      // x · (i + 1) < 2^53, and the division by 2^32 is exact: the same
      // integer as the C++ (x · (i + 1)) >> 32.
      const j = Math.floor((x * (i + 1)) / 4294967296);
      [order[i], order[j]] = [order[j], order[i]];
    }
    return order;
  }

  // ---- page helpers

  const $ = (selector) => document.querySelector(selector);
  const screenOf = (name) => $(`[data-screen="${name}"]`);
  const textOf = (name) => $(`[data-text="${name}"]`);
  const buttonOf = (name) => $(`[data-button="${name}"]`);
  const formOf = (name) => $(`[data-form="${name}"]`);

  function show(name) {
    for (const s of document.querySelectorAll('[data-screen]')) s.hidden = s.dataset.screen !== name;
    document.body.dataset.current = name;
    const first = screenOf(name).querySelector('input:not([type=radio]), input[type=radio], textarea, button:not(:disabled)');
    if (first) first.focus();
  }

  function onSubmit(name, handler) {
    formOf(name).addEventListener('submit', (event) => {
      event.preventDefault();
      handler();
    });
  }

  function sizeOf(stimulus) {
    const [w, h] = stimulus.size.split('x').map(Number);
    return { w, h };
  }

  // ---- state

  const manifest = window.HIERFACE_MCGURK_MANIFEST;
  const state = {
    participant: '',
    started: null,
    practice: [],       // stimuli
    trials: [],         // stimuli in presentation order
    turing: [],         // stimuli in presentation order
    answers: { practice: [], trials: [], turing: [] },
    questions: {},
  };

  // ---- clip playback shared by the McGurk and Turing screens

  // Plays `stimulus` in `video`; returns a record the screen fills in.
  function present(video, stimulus) {
    const { w, h } = sizeOf(stimulus);
    const record = { shownAt: performance.now(), ended: false, replays: 0 };
    video.width = w;
    video.height = h;
    video.onended = () => { record.ended = true; };
    video.src = stimulus.file;
    video.currentTime = 0;
    video.play().catch(() => { /* blocked autoplay: Replay plays it */ });
    return record;
  }

  function replay(video, record) {
    record.replays += 1;
    video.currentTime = 0;
    video.play().catch(() => {});
  }

  function shownSize(video) {
    return `${Math.round(video.clientWidth)}x${Math.round(video.clientHeight)}`;
  }

  // ---- start screen: check every clip is there before anyone begins

  function checkClips(stimuli) {
    const status = textOf('check');
    let done = 0;
    const missing = [];
    return new Promise((resolve) => {
      if (stimuli.length === 0) resolve(missing);
      for (const s of stimuli) {
        const probe = document.createElement('video');
        probe.preload = 'metadata';
        probe.muted = true;
        const settle = (ok) => {
          if (!ok) missing.push(s);
          done += 1;
          status.textContent = `Checking the clips… ${done} of ${stimuli.length}`;
          probe.removeAttribute('src');
          if (done === stimuli.length) resolve(missing);
        };
        probe.addEventListener('loadedmetadata', () => settle(true), { once: true });
        probe.addEventListener('error', () => settle(false), { once: true });
        probe.src = s.file;
      }
    });
  }

  function reportMissing(missing) {
    const box = textOf('missing');
    box.hidden = false;
    box.textContent = '';
    const p = document.createElement('p');
    p.textContent = `${missing.length} clip${missing.length === 1 ? ' is' : 's are'} listed in manifest.js but missing or unplayable here; the test cannot start:`;
    const ul = document.createElement('ul');
    for (const s of missing) {
      const li = document.createElement('li');
      li.textContent = `${s.file} (stimulus ${s.id})`;
      ul.appendChild(li);
    }
    box.append(p, ul);
  }

  function startScreen() {
    if (manifest.title) {
      textOf('title').textContent = manifest.title;
      document.title = manifest.title;
    }
    show('start');
    checkClips(manifest.stimuli).then((missing) => {
      document.body.dataset.clipsChecked = missing.length === 0 ? 'ok' : 'missing';
      if (missing.length > 0) {
        textOf('check').textContent = 'Some clips are missing.';
        reportMissing(missing);
        return;
      }
      textOf('check').textContent = `All ${manifest.stimuli.length} clips are ready.`;
      buttonOf('start').disabled = false;
    });
    onSubmit('start', () => {
      const id = $('#participant').value.trim();
      if (!id || buttonOf('start').disabled) return;
      state.participant = id;
      state.started = new Date().toISOString();
      const mcgurk = manifest.stimuli.filter((s) => (s.block || 'mcgurk') === 'mcgurk');
      state.practice = mcgurk.filter((s) => s.practice);
      const trials = mcgurk.filter((s) => !s.practice);
      state.trials = seededOrder(orderSeed(id, 'trials'), trials.length).map((i) => trials[i]);
      const turing = manifest.stimuli.filter((s) => s.block === 'turing');
      state.turing = seededOrder(orderSeed(id, 'turing'), turing.length).map((i) => turing[i]);
      runClips('practice', state.practice, () => {
        textOf('trialcount').textContent = String(state.trials.length);
        show('practicedone');
      });
    });
  }

  // ---- McGurk clips (practice and trials): an open answer each

  let clipDone = null;  // what the clip form's submit does now

  function runClips(kind, list, then) {
    const video = $('[data-video="clip"]');
    const input = $('#answer');
    const hint = textOf('hint');
    let k = 0;
    let record = null;
    let warnedEmpty = false;
    const next = () => {
      if (k === list.length) return then();
      const s = list[k];
      screenOf('clip').dataset.stimulus = s.id;
      screenOf('clip').dataset.kind = kind;
      textOf('progress').textContent = kind === 'practice' ? `Practice clip ${k + 1} of ${list.length}` : `Clip ${k + 1} of ${list.length}`;
      input.value = '';
      hint.textContent = '';
      warnedEmpty = false;
      show('clip');
      record = present(video, s);
      input.focus();
    };
    clipDone = () => {
      const s = list[k];
      const answer = input.value.trim();
      if (!answer && !warnedEmpty) {
        warnedEmpty = true;
        hint.textContent = 'Nothing typed. Type the word you heard, or press Next again to skip this clip.';
        input.focus();
        return;
      }
      state.answers[kind].push({
        index: k, stimulus: s.id, tuple: s.tuple, type: s.type, size: s.size,
        answer, skipped: answer === '', replays: record.replays, ended: record.ended,
        rt_ms: Math.round(performance.now() - record.shownAt), shown: shownSize(video),
      });
      video.pause();
      k += 1;
      next();
    };
    buttonOf('replay').onclick = () => replay(video, record);
    next();
  }

  // ---- Turing clips: real or computer generated, and how sure

  let turingDone = null;

  function runTuring(then) {
    const video = $('[data-video="turing"]');
    const form = formOf('turing');
    const hint = textOf('turinghint');
    let k = 0;
    let record = null;
    let warnedEmpty = false;
    const next = () => {
      if (k === state.turing.length) return then();
      const s = state.turing[k];
      screenOf('turing').dataset.stimulus = s.id;
      textOf('turingprogress').textContent = `Clip ${k + 1} of ${state.turing.length}`;
      form.reset();
      hint.textContent = '';
      warnedEmpty = false;
      show('turing');
      record = present(video, s);
    };
    turingDone = () => {
      const s = state.turing[k];
      const judged = form.elements.judged.value || null;
      const confidence = form.elements.confidence.value ? Number(form.elements.confidence.value) : null;
      if (!judged && !warnedEmpty) {
        warnedEmpty = true;
        hint.textContent = 'Choose real or computer generated, or press Next again to skip this clip.';
        return;
      }
      state.answers.turing.push({
        index: k, stimulus: s.id, type: s.type, size: s.size, answer: judged, confidence,
        replays: record.replays, ended: record.ended, rt_ms: Math.round(performance.now() - record.shownAt),
        shown: shownSize(video),
      });
      video.pause();
      k += 1;
      next();
    };
    buttonOf('turingreplay').onclick = () => replay(video, record);
    next();
  }

  // ---- results

  function results() {
    return {
      format: RESULTS_FORMAT,
      version: 1,
      participant: state.participant,
      seed: orderSeed(state.participant, 'trials'),
      manifest_title: manifest.title || '',
      tuples: manifest.tuples || '',
      started: state.started,
      finished: new Date().toISOString(),
      user_agent: navigator.userAgent,
      viewport: `${window.innerWidth}x${window.innerHeight}`,
      device_pixel_ratio: window.devicePixelRatio,
      practice: state.answers.practice,
      trials: state.answers.trials,
      turing: state.answers.turing,
      questions: state.questions,
    };
  }

  function csvField(v) {
    const s = v === null || v === undefined ? '' : String(v);
    return /[",\r\n]/.test(s) ? `"${s.replace(/"/g, '""')}"` : s;
  }

  function resultsCsv(r) {
    const cols = ['participant', 'block', 'index', 'stimulus', 'tuple', 'type', 'size', 'answer', 'skipped', 'confidence',
      'replays', 'ended', 'rt_ms', 'shown'];
    const rows = [cols.join(',')];
    const add = (block, a) => rows.push(cols.map((c) => csvField(
      c === 'participant' ? r.participant : c === 'block' ? block : c === 'skipped' && block === 'turing' ? a.answer === null : a[c])).join(','));
    for (const a of r.practice) add('practice', a);
    for (const a of r.trials) add('mcgurk', a);
    for (const a of r.turing) add('turing', a);
    for (const [key, text] of Object.entries(r.questions)) add('question', { stimulus: key, answer: text });
    return rows.join('\r\n') + '\r\n';
  }

  function download(name, type, text) {
    const url = URL.createObjectURL(new Blob([text], { type }));
    const a = document.createElement('a');
    a.href = url;
    a.download = name;
    document.body.appendChild(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
  }

  function doneScreen() {
    const r = results();
    const json = JSON.stringify(r, null, 2) + '\n';
    const base = 'mcgurk-' + r.participant.replace(/[^A-Za-z0-9._-]+/g, '_');
    try {
      localStorage.setItem(`hierface-mcgurk/${r.participant}/${r.finished}`, json);
    } catch (e) { /* storage full or disabled: the downloads remain */ }
    buttonOf('json').onclick = () => download(base + '.json', 'application/json', json);
    buttonOf('csv').onclick = () => download(base + '.csv', 'text/csv', resultsCsv(r));
    show('done');
  }

  // ---- wiring

  function main() {
    if (!manifest || !Array.isArray(manifest.stimuli)) {
      show('nomanifest');
      return;
    }
    onSubmit('clip', () => clipDone && clipDone());
    onSubmit('turing', () => turingDone && turingDone());
    onSubmit('practicedone', () => runClips('trials', state.trials, () => show('questions')));
    onSubmit('questions', () => {
      const f = formOf('questions').elements;
      state.questions = {
        noticed: f.noticed.value.trim(),
        computer_generated: f.computer_generated.value,
        computer_generated_which: f.computer_generated_which.value.trim(),
        replay_used: f.replay_used.value,
      };
      if (state.turing.length === 0) return doneScreen();
      textOf('turingcount').textContent = String(state.turing.length);
      show('turingintro');
    });
    onSubmit('turingintro', () => runTuring(doneScreen));
    startScreen();
  }

  main();
})();
