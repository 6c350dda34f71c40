// Browser test of the McGurk runner (web/mcgurk): builds a tiny stimuli
// folder (manifest.js + 1 s test-pattern clips made with gst-launch-1.0 or
// ffmpeg), runs practice, every trial, the closing questions and the Turing
// block in headless Chromium with the keyboard only, replays one clip, skips
// one, downloads the JSON and CSV results and checks them; then the C++
// reader (mcgurk_check_results) must parse the JSON, find the seeded order
// and count the skip and the replay. A second folder with a clip missing
// must name it on the start screen. Screenshots of every screen are kept in
// OUT/screens.
//
//   node mcgurk_runner.mjs PAGE_DIR OUT_DIR CHECKER TUPLES.tsv
import { chromium } from 'playwright-core';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

const [pageDir, outDir, checker, tuplesFile] = process.argv.slice(2);
if (!tuplesFile) {
  console.error('usage: node mcgurk_runner.mjs PAGE_DIR OUT_DIR CHECKER TUPLES.tsv');
  process.exit(2);
}

// ---- stimuli ---------------------------------------------------------------

function have(program) {
  return spawnSync('sh', ['-c', `command -v ${program}`]).status === 0;
}

// A 1 s H.264 clip of a moving test pattern at w × h.
function makeClip(file, w, h, pattern) {
  if (have('gst-launch-1.0')) {
    execFileSync('gst-launch-1.0', ['-q', 'videotestsrc', 'num-buffers=25', `pattern=${pattern}`, '!',
      `video/x-raw,width=${w},height=${h},framerate=25/1`, '!', 'videoconvert', '!', 'x264enc', '!', 'mp4mux', '!',
      'filesink', `location=${file}`]);
  } else if (have('ffmpeg')) {
    execFileSync('ffmpeg', ['-loglevel', 'error', '-y', '-f', 'lavfi', '-i', `testsrc=size=${w}x${h}:rate=25:duration=1`,
      '-pix_fmt', 'yuv420p', '-c:v', 'libx264', file]);
  } else {
    console.error('browser test skipped: neither gst-launch-1.0 nor ffmpeg to make clips');
    process.exit(process.env.CI === 'true' ? 1 : 77);
  }
}

const sizes = ['72x75', '361x289'];
const trialTuples = ['bee-gee-dee', 'pee-kay-tee'];

function buildManifest() {
  const stimuli = [
    { id: 'prac-1', block: 'mcgurk', tuple: 'bee-tee-dee', type: 'real', size: '361x289', file: 'clips/prac-1.mp4', practice: true },
    { id: 'prac-2', block: 'mcgurk', tuple: 'em-gee-en', type: 'real', size: '361x289', file: 'clips/prac-2.mp4', practice: true },
  ];
  for (const tuple of trialTuples) {
    for (const type of ['real', 'synthetic']) {
      for (const size of sizes) {
        const id = `${tuple}_${type}_${size}`;
        stimuli.push({ id, block: 'mcgurk', tuple, type, size, file: `clips/${id}.mp4`, practice: false });
      }
    }
  }
  for (const type of ['real', 'synthetic']) {
    stimuli.push({ id: `turing_${type}`, block: 'turing', type, size: '361x289', file: `clips/turing_${type}.mp4`,
      practice: false, sentence: 'bin blue at f two now' });
  }
  return { format: 'hierface-mcgurk-manifest', version: 1, title: 'Listening test (browser test)', tuples: 'grid-letters.tsv', stimuli };
}

function writeStimuliFolder(dir, manifest, skipFiles = []) {
  fs.rmSync(dir, { recursive: true, force: true });
  fs.mkdirSync(path.join(dir, 'clips'), { recursive: true });
  for (const f of ['index.html', 'mcgurk.js', 'mcgurk.css']) fs.copyFileSync(path.join(pageDir, f), path.join(dir, f));
  const json = JSON.stringify(manifest, null, 2) + '\n';
  fs.writeFileSync(path.join(dir, 'manifest.json'), json);
  fs.writeFileSync(path.join(dir, 'manifest.js'), `window.HIERFACE_MCGURK_MANIFEST = ${json.trimEnd()};\n`);
  // One encode per size; every stimulus of that size is a copy.
  const base = {};
  for (const s of manifest.stimuli) {
    if (skipFiles.includes(s.file)) continue;
    if (!base[s.size]) {
      base[s.size] = path.join(outDir, `base-${s.size}.mp4`);
      if (!fs.existsSync(base[s.size])) {
        const [w, h] = s.size.split('x').map(Number);
        makeClip(base[s.size], w, h, 'ball');
      }
    }
    fs.copyFileSync(base[s.size], path.join(dir, s.file));
  }
}

// ---- browser ----------------------------------------------------------------

fs.mkdirSync(outDir, { recursive: true });
const screens = path.join(outDir, 'screens');
fs.rmSync(screens, { recursive: true, force: true });
fs.mkdirSync(screens, { recursive: true });
const userData = fs.mkdtempSync(path.join(outDir, 'chromium-profile-'));
const downloads = path.join(outDir, 'downloads');
fs.rmSync(downloads, { recursive: true, force: true });
fs.mkdirSync(downloads, { recursive: true });

const context = await chromium.launchPersistentContext(userData, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  acceptDownloads: true,
  viewport: { width: 900, height: 900 },
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking', '--disable-component-update',
    '--disable-sync', '--no-first-run', '--autoplay-policy=no-user-gesture-required'],
});
const page = context.pages()[0] || await context.newPage();
const pageErrors = [];
page.on('pageerror', (e) => pageErrors.push(String(e)));
page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });

let shot = 0;
async function screenshot(name) {
  shot += 1;
  await page.screenshot({ path: path.join(screens, `${String(shot).padStart(2, '0')}-${name}.png`), fullPage: true });
}

async function current() {
  return page.evaluate(() => document.body.dataset.current);
}

async function waitScreen(name, stimulus) {
  await page.waitForFunction(([n, s]) => document.body.dataset.current === n &&
    (!s || document.querySelector(`[data-screen="${n}"]`).dataset.stimulus === s), [name, stimulus]);
}

async function focusedName() {
  return page.evaluate(() => {
    const e = document.activeElement;
    return e ? (e.dataset.button || e.id || e.name || e.tagName) : '';
  });
}

// Tab until the focused element is `name` (button data name, id or field name).
async function tabTo(name, max = 12) {
  for (let i = 0; i < max; i++) {
    if (await focusedName() === name) return;
    await page.keyboard.press('Tab');
  }
  assert.fail(`keyboard focus never reached ${name} (at ${await focusedName()})`);
}

try {
  // -- 1. A folder with one clip missing: the start screen names it.
  const manifest = buildManifest();
  const missingDir = path.join(outDir, 'stimuli-missing');
  const lost = manifest.stimuli[4].file;
  writeStimuliFolder(missingDir, manifest, [lost]);
  await page.goto('file://' + path.join(missingDir, 'index.html'));
  await page.waitForFunction(() => document.body.dataset.clipsChecked);
  assert.equal(await page.evaluate(() => document.body.dataset.clipsChecked), 'missing');
  const alert = await page.textContent('[data-text="missing"]');
  assert.ok(alert.includes(lost), `the page names the missing clip ${lost}: ${alert}`);
  assert.ok(await page.isDisabled('[data-button="start"]'), 'start is refused with a clip missing');
  await screenshot('start-missing-clip');
  pageErrors.length = 0;  // the missing clip's own load error

  // -- 2. The full run.
  const dir = path.join(outDir, 'stimuli');
  writeStimuliFolder(dir, manifest);
  await page.goto('file://' + path.join(dir, 'index.html'));
  await page.waitForFunction(() => document.body.dataset.clipsChecked);
  assert.equal(await page.evaluate(() => document.body.dataset.clipsChecked), 'ok', 'every clip loads (H.264 in mp4)');
  await screenshot('start');
  assert.equal(await focusedName(), 'participant');
  const participant = 'p-browser-01';
  await page.keyboard.type(participant);
  await page.keyboard.press('Enter');

  const seen = [];
  const answerFor = (stimulusId) => (stimulusId.startsWith('pee') ? 'Tee' : 'D.');
  const replayed = manifest.stimuli.find((s) => s.id === 'pee-kay-tee_synthetic_361x289').id;
  const skippedId = manifest.stimuli.find((s) => s.id === 'bee-gee-dee_real_72x75').id;

  for (let k = 0; k < 2; k++) {
    await page.waitForFunction((i) => document.body.dataset.current === 'clip' &&
      document.querySelector('[data-text="progress"]').textContent.startsWith(`Practice clip ${i + 1}`), k);
    if (k === 0) await screenshot('practice');
    assert.equal(await focusedName(), 'answer');
    await page.keyboard.type('dee');
    await page.keyboard.press('Enter');
  }
  await waitScreen('practicedone');
  await screenshot('practice-done');
  await page.keyboard.press('Enter');  // focus is on "Start the test"

  const trialCount = manifest.stimuli.filter((s) => s.block === 'mcgurk' && !s.practice).length;
  for (let k = 0; k < trialCount; k++) {
    await page.waitForFunction((i) => document.body.dataset.current === 'clip' &&
      document.querySelector('[data-screen="clip"]').dataset.kind === 'trials' &&
      document.querySelector('[data-text="progress"]').textContent.startsWith(`Clip ${i + 1} of`), k);
    const id = await page.evaluate(() => document.querySelector('[data-screen="clip"]').dataset.stimulus);
    seen.push(id);
    if (k === 0) await screenshot('trial');
    if (id === replayed) {
      // Replay with the keyboard: Tab to the button, Space, back to the field.
      await tabTo('replay');
      await page.keyboard.press('Space');
      await page.keyboard.press('Shift+Tab');
      assert.equal(await focusedName(), 'answer');
    }
    if (id === skippedId) {
      await page.keyboard.press('Enter');  // empty: warned
      assert.match(await page.textContent('[data-text="hint"]'), /skip/);
      await screenshot('trial-empty-warning');
      await page.keyboard.press('Enter');  // empty again: skipped
      continue;
    }
    await page.keyboard.type(answerFor(id));
    await page.keyboard.press('Enter');
  }

  await waitScreen('questions');
  await screenshot('questions');
  // Readable on a phone: nothing wider than a 390 px screen.
  await page.setViewportSize({ width: 390, height: 844 });
  await screenshot('questions-phone');
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth <= window.innerWidth), 'no sideways scrolling at 390 px');
  await page.setViewportSize({ width: 900, height: 900 });
  assert.equal(await focusedName(), 'q-noticed');
  await page.keyboard.type('Sound and mouth did not always match, test pattern.');
  await page.keyboard.press('Tab');  // into question 2's radios
  await page.keyboard.press('ArrowDown');  // yes -> no (arrow keys check as they move)
  assert.equal(await page.evaluate(() => document.querySelector('[name=computer_generated]:checked')?.value), 'no');
  await page.keyboard.press('Tab');
  assert.equal(await focusedName(), 'q-which');
  await page.keyboard.press('Tab');  // question 3
  await page.keyboard.press('Space');  // yes
  await tabTo('questions');
  await page.keyboard.press('Enter');

  await waitScreen('turingintro');
  await screenshot('turing-intro');
  await page.keyboard.press('Enter');
  const turingCount = manifest.stimuli.filter((s) => s.block === 'turing').length;
  const turingSeen = [];
  for (let k = 0; k < turingCount; k++) {
    await page.waitForFunction((i) => document.body.dataset.current === 'turing' &&
      document.querySelector('[data-text="turingprogress"]').textContent.startsWith(`Clip ${i + 1} of`), k);
    turingSeen.push(await page.evaluate(() => document.querySelector('[data-screen="turing"]').dataset.stimulus));
    // Focus starts on "Real": Space = real; ArrowDown = computer generated.
    assert.equal(await focusedName(), 'judged');
    await page.keyboard.press(k === 0 ? 'Space' : 'ArrowDown');
    await page.keyboard.press('Tab');  // confidence scale
    await page.keyboard.press('ArrowRight');  // 1 -> 2
    await page.keyboard.press('ArrowRight');  // 3
    if (k === 0) await screenshot('turing');
    await tabTo('turingnext');
    await page.keyboard.press('Enter');
  }

  await waitScreen('done');
  await screenshot('done');
  const save = async (button, name) => {
    await tabTo(button);
    const [dl] = await Promise.all([page.waitForEvent('download'), page.keyboard.press('Enter')]);
    assert.equal(dl.suggestedFilename(), name);
    const file = path.join(downloads, name);
    await dl.saveAs(file);
    return fs.readFileSync(file, 'utf8');
  };
  const jsonText = await save('json', `mcgurk-${participant}.json`);
  const csvText = await save('csv', `mcgurk-${participant}.csv`);

  // ---- the exported results ---------------------------------------------------
  const r = JSON.parse(jsonText);
  assert.equal(r.format, 'hierface-mcgurk-results');
  assert.equal(r.participant, participant);
  assert.equal(r.practice.length, 2);
  assert.ok(r.practice.every((t) => t.answer === 'dee'));
  assert.deepEqual(r.trials.map((t) => t.stimulus), seen, 'the results list the trials in the order shown');
  assert.equal(new Set(seen).size, trialCount, 'every trial shown once');
  assert.ok(r.trials.every((t, i) => t.index === i));
  for (const t of r.trials) {
    const s = manifest.stimuli.find((m) => m.id === t.stimulus);
    assert.equal(t.tuple, s.tuple);
    assert.equal(t.type, s.type);
    assert.equal(t.size, s.size);
    assert.equal(t.replays, t.stimulus === replayed ? 1 : 0, `replays of ${t.stimulus}`);
    assert.equal(t.skipped, t.stimulus === skippedId);
    assert.equal(t.answer, t.stimulus === skippedId ? '' : answerFor(t.stimulus));
  }
  assert.deepEqual(r.questions, { noticed: 'Sound and mouth did not always match, test pattern.', computer_generated: 'no',
    computer_generated_which: '', replay_used: 'yes' });
  assert.deepEqual(r.turing.map((t) => t.stimulus), turingSeen);
  assert.deepEqual(r.turing.map((t) => t.answer), ['real', 'computer']);
  assert.deepEqual(r.turing.map((t) => t.confidence), [3, 3]);

  const csvRows = csvText.trimEnd().split('\r\n');
  assert.equal(csvRows[0], 'participant,block,index,stimulus,tuple,type,size,answer,skipped,confidence,replays,ended,rt_ms,shown');
  assert.equal(csvRows.length, 1 + 2 + trialCount + turingCount + 4);
  assert.equal(csvRows.filter((row) => row.split(',')[1] === 'mcgurk').map((row) => row.split(',')[3]).join(' '), seen.join(' '));
  assert.ok(csvRows.some((row) => row.startsWith(`${participant},question,,noticed,,,,"Sound and mouth did not always match, test pattern."`)));

  // ---- the C++ reader: parses, finds the seeded order, counts skip and replay
  const out = execFileSync(checker, [tuplesFile, path.join(dir, 'manifest.json'), path.join(downloads, `mcgurk-${participant}.json`)]);
  const check = JSON.parse(out.toString());
  const p = check.participants[0];
  assert.equal(p.participant, participant);
  assert.equal(p.order_matches, true, 'the page order is orderSeed/seededOrder of the library');
  assert.equal(p.missing, 0);
  assert.equal(p.skipped, 1);
  assert.equal(check.skipped, 1);
  assert.equal(p.replays, 1);
  assert.equal(p.answered, trialCount - 1);
  assert.equal(p.mcgurk_any, trialCount - 1, '"D." and "Tee" are the fused letters');
  assert.equal(p.turing_answered, turingCount);
  assert.equal(check.cells.length, 4);
  assert.deepEqual(pageErrors, [], 'no script errors on the page');
  console.log(`mcgurk runner: ${trialCount} trials in the seeded order, 1 replay, 1 skip, ${turingCount} Turing clips; ` +
    `screenshots in ${screens}`);
} catch (e) {
  await screenshot(`failed-on-${await current()}`).catch(() => {});
  throw e;
} finally {
  await context.close();
  fs.rmSync(userData, { recursive: true, force: true });
}
