// The dashboard in a real headless browser (Debian's chromium, driven by playwright-core), against
// the real daemon on the simulated world: camera frames update, a detection is drawn when a poster
// is in view, the map shows its nodes, a goto without the token is refused, a click on a node
// starts a goal whose feedback appears, and cancel ends it. Optionally writes a screenshot.
//
//   node dashboard_test.mjs --robotd build/release/daemon/robotd \
//        --build-map build/release/tools/build_sim_map/robotd-build-map --source-dir . [--screenshot out.png]
// Exit status 0 when every check passed; each check prints one line.
import {spawn, execFileSync} from 'node:child_process';
import fs from 'node:fs';
import net from 'node:net';
import os from 'node:os';
import path from 'node:path';
import {chromium} from 'playwright-core';

const args = {};
for (let i = 2; i < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
for (const required of ['robotd', 'build-map', 'source-dir']) {
  if (!args[required]) {
    console.error(`dashboard_test: --${required} is required`);
    process.exit(2);
  }
}
const chromiumPath = args.chromium || process.env.ROBOTD_CHROMIUM || '/usr/bin/chromium';
const sourceDir = path.resolve(args['source-dir']);
const started = Date.now();
const elapsed = () => ((Date.now() - started) / 1000).toFixed(1) + ' s';

function freePort() {
  return new Promise((resolve, reject) => {
    const server = net.createServer();
    server.unref();
    server.on('error', reject);
    server.listen(0, '127.0.0.1', () => {
      const {port} = server.address();
      server.close(() => resolve(port));
    });
  });
}

const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'robotd-browser-'));
const dataDir = path.join(dir, 'data');
fs.mkdirSync(dataDir);
let daemon = null;
let browser = null;
let failed = false;

function check(ok, what) {
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what} (${elapsed()})`);
  if (!ok) failed = true;
  return ok;
}

async function waitFor(page, predicate, timeoutMs, what, arg) {
  try {
    await page.waitForFunction(predicate, arg, {timeout: timeoutMs, polling: 100});
    return check(true, what);
  } catch (error) {
    return check(false, `${what}: not within ${timeoutMs / 1000} s`);
  }
}

async function cleanup() {
  if (browser) await browser.close().catch(() => {});
  if (daemon && daemon.exitCode === null) {
    daemon.kill('SIGTERM');
    await new Promise((resolve) => {
      const timer = setTimeout(() => { daemon.kill('SIGKILL'); resolve(); }, 5000);
      daemon.once('exit', () => { clearTimeout(timer); resolve(); });
    });
  }
  if (!failed) fs.rmSync(dir, {recursive: true, force: true});
}

try {
  // A map of two spots of the default world (the full 15-spot map takes a minute).
  const world = path.join(sourceDir, 'config/worlds/multi_room.toml');
  execFileSync(args['build-map'], ['--world', world, '--map', path.join(dataDir, 'map.rbtmap'),
                                   '--spots', 'office', 'office_door'], {stdio: ['ignore', 'ignore', 'inherit']});
  check(true, 'map of two nodes built');

  // The shipped simulated configuration, on a free port and this folder's world path.
  const port = await freePort();
  let config = fs.readFileSync(path.join(sourceDir, 'config/robotd.toml'), 'utf8');
  config = config.replace(/^listen = .*$/m, `listen = "127.0.0.1:${port}"`)
                 .replace(/^world = .*$/m, `world = ${JSON.stringify(world)}`);
  if (!/^listen = "127\.0\.0\.1:\d+"$/m.test(config)) throw new Error('config/robotd.toml has no [dashboard] listen line');
  const configPath = path.join(dir, 'robotd.toml');
  fs.writeFileSync(configPath, config);
  const log = fs.openSync(path.join(dir, 'robotd.log'), 'w');
  daemon = spawn(args.robotd, ['--config', configPath, '--socket', path.join(dir, 'robotd.sock'), '--data-dir', dataDir,
                               '--log-target', 'stderr'], {stdio: ['ignore', log, log]});
  const url = `http://127.0.0.1:${port}/`;
  let up = false;
  for (let i = 0; i < 300 && !up && daemon.exitCode === null; ++i) {
    try { up = (await fetch(url + 'api/status')).ok; } catch (error) { await new Promise((r) => setTimeout(r, 100)); }
  }
  if (!check(up, `daemon serves the dashboard on ${url}`)) throw new Error(fs.readFileSync(path.join(dir, 'robotd.log'), 'utf8'));
  const token = fs.readFileSync(path.join(dataDir, 'dashboard.token'), 'utf8').trim();

  browser = await chromium.launch({executablePath: chromiumPath, headless: true,
                                   args: ['--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage']});
  const page = await browser.newPage({viewport: {width: 1360, height: 1000}});
  const pageErrors = [];
  page.on('pageerror', (error) => pageErrors.push(error.message));
  await page.goto(url);

  await waitFor(page, () => Number(document.getElementById('camera').dataset.frames) >= 3, 15000,
                'camera frames update (3 frames drawn)');
  const first = await page.evaluate(() => Number(document.getElementById('camera').dataset.sequence));
  await waitFor(page, (seq) => Number(document.getElementById('camera').dataset.sequence) > seq, 5000,
                'a later frame replaces the first', first);
  await waitFor(page, () => document.getElementById('connection').textContent.startsWith('live'), 5000,
                'the event stream is live');
  await waitFor(page, () => document.querySelectorAll('#map g.node').length === 2, 10000, 'the map shows its 2 nodes');
  await waitFor(page, () => window.robotdDashboard.detectionsDrawn > 0 &&
                            document.querySelectorAll('#detections li.detection').length > 0, 30000,
                'a detection of a poster is drawn on the camera image');
  await waitFor(page, () => document.querySelectorAll('#devices tbody tr').length >= 4 &&
                            document.getElementById('healthy').textContent === 'healthy', 10000,
                'health shows the devices and every loop beating');
  await waitFor(page, () => document.getElementById('camera-state').textContent === 'camera streaming', 10000,
                'the camera feed\'s state is shown');

  // Without the token: the page says so and the daemon starts no goal.
  await page.evaluate(() => localStorage.removeItem('robotd.token'));
  await page.click('#map g.node[data-node="office_door"] circle');
  await waitFor(page, () => /refused/.test(document.getElementById('goal-message').textContent), 5000,
                'a goto without the token is refused on the page');
  const refused = await page.evaluate(async () => (await fetch('/api/goto', {method: 'POST', body: '{"node":"office"}'})).status);
  check(refused === 401, `POST /api/goto without the token answers 401 (got ${refused})`);
  const status = await (await fetch(url + 'api/status')).json();
  check(status.result.navigator.state === 'idle' && !status.result.navigator.last_goal, 'no goal was started');

  // With the token: a click on a node starts a goal; its feedback comes on the event stream.
  await page.fill('#token', token);
  await page.click('#token-form button');
  await page.click('#map g.node[data-node="office_door"] circle');
  await waitFor(page, () => [...document.querySelectorAll('#nav-log li')].some((li) => / goto accepted/.test(li.textContent)),
                10000, 'a click on a node starts a goto: "accepted" appears');
  await waitFor(page, () => [...document.querySelectorAll('#nav-log li')].some((li) => /active panorama shot/.test(li.textContent)),
                15000, 'its feedback appears (panorama shots)');
  if (args.screenshot) {
    // For the picture: let the goal localize and plan, so the map shows where the robot is and its path.
    await waitFor(page, () => window.robotdDashboard.localized && window.robotdDashboard.path.length > 0, 90000,
                  'the goal localized the robot and planned its path');
  }
  await page.click('#cancel-button');
  await waitFor(page, () => [...document.querySelectorAll('#nav-log li')].some((li) => / cancelled/.test(li.textContent)),
                10000, 'cancel ends the goal ("cancelled" appears)');
  if (args.screenshot) {
    // Recognition pauses while a goal holds the PTU; once it runs again, detections are drawn.
    const drawn = await page.evaluate(() => window.robotdDashboard.detectionsDrawn);
    await waitFor(page, (n) => window.robotdDashboard.detectionsDrawn > n &&
                               document.querySelectorAll('#detections li.detection').length > 0, 30000,
                  'detections are drawn again after the goal', drawn);
    await page.waitForTimeout(3000);  // more points on the plots
    await page.screenshot({path: args.screenshot, fullPage: true});
    check(fs.statSync(args.screenshot).size > 10000, `screenshot written to ${args.screenshot}`);
  }
  check(pageErrors.length === 0, `no errors in the page${pageErrors.length ? ': ' + pageErrors.join('; ') : ''}`);
} catch (error) {
  check(false, 'dashboard test: ' + (error.stack || error));
} finally {
  await cleanup();
}
if (failed) console.log(`dashboard_test: failed; the daemon's log is in ${dir}/robotd.log`);
process.exit(failed ? 1 : 0);
