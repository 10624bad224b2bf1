// The viewer in a real browser (chromium + SwiftShader WebGL) against the real
// `meshrig serve`, for what needs no rig (but one): WebGL, the API's errors shown in words,
// hole filling turning an open mesh into a rig, the API key dialog.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { assertNoProblems, getJson, launchBrowser, meshPath, openPage, shot, startServer, state, waitLoaded } from './harness.mjs';

const T = { timeout: 300000 };
let server, browser, page;

before(async () => {
  server = await startServer({ name: 'serve-errors' });
  browser = await launchBrowser();
  page = await openPage(browser, `${server.url}/`);
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

test('the page renders with WebGL 2 (SwiftShader) and no console errors', T, async () => {
  const gl = await page.evaluate(() => window.__meshrig.webgl());
  assert.match(gl.version, /WebGL 2/);
  assert.equal(await page.locator('#empty').isVisible(), true);
  assertNoProblems(page);
});

test('an open mesh shows the API error message', T, async () => {
  const file = meshPath('hard/mesh_with_border.off');
  // What the API says about this mesh, asked directly.
  const form = new FormData();
  form.append('mesh', new Blob([fs.readFileSync(file)]), 'mesh_with_border.off');
  const res = await fetch(`${server.url}/api/v1/jobs`, { method: 'POST', body: form });
  let expected;
  if (res.status === 202) {
    const job = await res.json();
    for (let t = 0; t < 600; ++t) {
      const { body } = await getJson(`${server.url}/api/v1/jobs/${job.id}`);
      if (['failed', 'canceled', 'succeeded'].includes(body.state)) { expected = body.error; break; }
      await new Promise((r) => setTimeout(r, 100));
    }
  } else {
    expected = (await res.json()).error;
  }
  assert.ok(expected && expected.message, 'the API rejects the open mesh');
  assert.equal(expected.code, 'open_mesh');

  await page.locator('#file').setInputFiles(file);
  await page.locator('#error').waitFor({ state: 'visible', timeout: 120000 });
  assert.equal(await page.locator('#error-message').textContent(), expected.message);
  assert.match(await page.locator('#error-code').textContent(), /open_mesh/);
  await shot(page, 'open-mesh-error');
  assertNoProblems(page, [/Failed to load resource: the server responded with a status of 422/]);
  await page.locator('#btn-error-close').click();
});

test('with Fill holes ticked an open mesh is rigged, and skeleton.json tells what was filled', T, async () => {
  await page.locator('#opt-fill').check();
  // The job shown before the upload, read first: a small mesh can be rigged and shown
  // before a read after setInputFiles, which then waited for a job other than the new one.
  const shown = (await state(page)).jobId;
  await page.locator('#file').setInputFiles(meshPath('hard/pig.off'));
  const s = await waitLoaded(page, { notId: shown });
  assert.equal(s.jobState, 'succeeded');
  const { body: job } = await getJson(`${server.url}/api/v1/jobs/${s.jobId}`);
  assert.equal(job.options.fill_holes, 200);
  const { body: doc } = await getJson(`${server.url}/api/v1/jobs/${s.jobId}/skeleton.json`);
  assert.equal(doc.mesh.vertices, 468);
  assert.equal(doc.mesh.holes_filled, 7);
  assert.equal(doc.mesh.hole_edges_filled, 55);
  await page.locator('#opt-fill').uncheck();
  assertNoProblems(page, [/Failed to load resource: the server responded with a status of 422/]);
});

test('a link to an unknown job and a file of unknown type are explained', T, async () => {
  await page.goto(`${server.url}/#/jobs/0123456789abcdef0123456789abcdef`);
  await page.locator('#error').waitFor({ state: 'visible' });
  assert.match(await page.locator('#error-code').textContent(), /not_found \(HTTP 404\)/);
  assert.match(await page.locator('#error-message').textContent(), /0123456789abcdef0123456789abcdef/);
  await page.locator('#btn-error-close').click();
  await page.locator('#file').setInputFiles({ name: 'notes.txt', mimeType: 'text/plain', buffer: Buffer.from('hello') });
  await page.locator('#error').waitFor({ state: 'visible' });
  assert.match(await page.locator('#error-message').textContent(), /notes\.txt: not an OBJ, OFF, PLY or STL file/);
  await page.locator('#btn-error-close').click();
  assertNoProblems(page, [/Failed to load resource: the server responded with a status of 404/]);
});

test('with an API key the viewer asks once and keeps the key for the session', T, async () => {
  const keyed = await startServer({ apiKey: 'sesame-0123456789', name: 'serve-key' });
  const p = await openPage(browser);
  try {
    await p.goto(`${keyed.url}/`);
    const dialog = p.locator('#key-dialog');
    await dialog.waitFor({ state: 'visible' });
    await p.locator('#key-input').fill('wrong');
    await p.locator('#key-ok').click();
    await p.waitForFunction(() => /did not accept/.test(document.getElementById('key-msg').textContent));
    await shot(p, 'api-key');
    await p.locator('#key-input').fill('sesame-0123456789');
    await p.locator('#key-ok').click();
    await p.locator('#recent li').first().waitFor();
    assert.equal(await dialog.isVisible(), false);
    assert.equal(await p.evaluate(() => sessionStorage.getItem('meshrig.apiKey')), 'sesame-0123456789');
    // Reload: the key is kept, no question.
    await p.reload();
    await p.waitForFunction(() => Boolean(window.__meshrig));
    await p.locator('#recent li').first().waitFor();
    assert.equal(await dialog.isVisible(), false);
    // An upload carries the key too: the job runs (and fails on this open mesh).
    await p.locator('#file').setInputFiles(meshPath('hard/mesh_with_border.off'));
    await p.locator('#error').waitFor({ state: 'visible', timeout: 120000 });
    assert.match(await p.locator('#error-code').textContent(), /open_mesh/);
    assert.equal(await dialog.isVisible(), false);
    assertNoProblems(p, [/Failed to load resource: the server responded with a status of 401/]);
  } finally {
    await p.context().close();
    await keyed.stop();
  }
});
