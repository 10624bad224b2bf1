// The viewer in a real browser (chromium + SwiftShader WebGL) against the real
// `meshrig serve`: upload, progress, joint tree, posing with GPU skinning, heat
// map, X-ray, skeleton edits and re-skin, options, downloads, recent jobs, shared
// links. (errors.test.mjs: the API's errors and the API key.)
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import {
  ARTIFACTS, assertNoProblems, dropFile, getJson, launchBrowser, meshPath, openPage, pixelDifference,
  shot, startServer, state, waitLoaded,
} from './harness.mjs';

const T = { timeout: 300000 };
let server, browser, page;
const first = {};  // the elephant job: {id, doc, joints, children, diag, vertices}

before(async () => {
  server = await startServer({ name: 'serve' });
  browser = await launchBrowser();
  page = await openPage(browser, `${server.url}/`, { glCounters: true });
});

after(async () => {
  if (browser) await browser.close();
  if (server) await server.stop();
});

function childrenOf(joints) {
  const kids = joints.map(() => []);
  joints.forEach((j, i) => { if (j.parent !== null && j.parent >= 0) kids[j.parent].push(i); });
  return kids;
}

function subtreeSize(kids, i) { return 1 + kids[i].reduce((s, c) => s + subtreeSize(kids, c), 0); }

// Joints lie in the surface's bounding box (so both are in the same coordinates).
function assertJointsInside(joints, info) {
  const m = 0.01 * info.diagonal;
  for (const j of joints) {
    for (let k = 0; k < 3; ++k) {
      assert.ok(j.position[k] >= info.min[k] - m && j.position[k] <= info.max[k] + m,
        `joint ${j.name} at ${j.position} outside the mesh box ${info.min} .. ${info.max}`);
    }
  }
}

const maxDistance = (a, b) => Math.max(...a.map((p, i) => Math.hypot(p[0] - b[i][0], p[1] - b[i][1], p[2] - b[i][2])));

// Non-root joints that have children, the biggest branch first.
function branchJoints() {
  return first.joints
    .map((j, i) => i)
    .filter((i) => first.joints[i].parent !== null && first.children[i].length > 0)
    .sort((a, b) => subtreeSize(first.children, b) - subtreeSize(first.children, a) || a - b);
}

test('a mesh dropped on the page is rigged with progress; the tree lists every joint', T, async () => {
  // Record what the progress box shows while the job runs.
  await page.evaluate(() => {
    window.__seen = [];
    const label = document.getElementById('progress-label');
    new MutationObserver(() => window.__seen.push(label.textContent)).observe(label, { childList: true, characterData: true, subtree: true });
  });
  await dropFile(page, meshPath('elephant.off'));
  const s = await waitLoaded(page);
  assert.equal(s.jobState, 'succeeded');
  assert.match(await page.evaluate(() => location.hash), new RegExp(`^#/jobs/${s.jobId}$`));
  const seen = await page.evaluate(() => window.__seen);
  assert.ok(seen.some((t) => /Uploading elephant\.off/.test(t)), `progress shown: ${JSON.stringify(seen)}`);

  const { status, body: doc } = await getJson(`${server.url}/api/v1/jobs/${s.jobId}/skeleton.json`);
  assert.equal(status, 200);
  assert.ok(doc.joints.length >= 2, 'the skeleton has joints');
  assert.equal(s.joints, doc.joints.length);
  assert.equal(s.treeJoints, doc.joints.length);
  const names = await page.locator('#tree button.joint').allTextContents();
  assert.deepEqual([...names].sort(), doc.joints.map((j) => j.name).sort());
  // The surface shown is the rig's: one vertex per weights row, the faces of the JSON.
  const info = await page.evaluate(() => window.__meshrig.meshInfo());
  assert.equal(info.vertices, doc.weights.joints.length);
  if (typeof doc.mesh.faces === 'number') assert.equal(info.triangles, doc.mesh.faces);
  assertJointsInside(doc.joints, info);
  Object.assign(first, {
    id: s.jobId, doc, joints: doc.joints, children: childrenOf(doc.joints), diag: info.diagonal, vertices: info.vertices,
  });
  await shot(page, 'rig');
  assertNoProblems(page);
});

test('a joint picked in the view and rotated deforms the mesh on the GPU', T, async () => {
  const candidates = branchJoints();
  assert.ok(candidates.length > 0, 'the skeleton has a non-root joint with children');
  // Pick in the view a joint that stands clear of the others on screen (branch
  // joints first, the biggest branch first), by clicking its sphere.
  const screen = await page.evaluate((n) => Array.from({ length: n }, (_, i) => window.__meshrig.jointScreen(i)), first.joints.length);
  const order = [...candidates, ...first.joints.map((_, i) => i).filter((i) => !candidates.includes(i))];
  let picked = -1;
  for (const c of order) {
    const p = screen[c];
    const clear = screen.every((o, i) => i === c || Math.hypot(o.x - p.x, o.y - p.y) > 16);
    const onCanvas = await page.evaluate(({ x, y }) => document.elementFromPoint(x, y)?.tagName === 'CANVAS', p);
    if (clear && onCanvas) { picked = c; break; }
  }
  assert.ok(picked >= 0, 'a joint stands clear on screen');
  await page.mouse.click(screen[picked].x, screen[picked].y);
  assert.equal((await state(page)).selected, picked);
  assert.equal(await page.locator(`#tree button.joint[data-joint="${picked}"]`).getAttribute('class'), 'joint selected');
  assert.equal(await page.locator('#joint-name').textContent(), first.joints[picked].name);
  // Rotate a branch joint (picked in the tree if the view pick was a leaf).
  const j = candidates.includes(picked) ? picked : candidates[0];
  if (j !== picked) await page.locator(`#tree button.joint[data-joint="${j}"]`).click();
  assert.equal((await state(page)).selected, j);

  const verts = await page.evaluate((i) => window.__meshrig.mostInfluenced(i, 300), j);
  assert.ok(verts.length > 0, 'the joint has weighted vertices');
  const rest = await page.evaluate((v) => window.__meshrig.skinned(v), verts);
  const before = await page.evaluate(() => window.__meshrig.snapshot());
  await page.locator('#rot-x').fill('70');
  await page.locator('#rot-z').fill('-35');
  await page.waitForFunction(() => window.__meshrig.state().posed);
  const posed = await page.evaluate((v) => window.__meshrig.skinned(v), verts);
  const moved = maxDistance(rest, posed);
  assert.ok(moved > 0.01 * first.diag, `vertices moved ${moved} (diagonal ${first.diag})`);
  const after = await page.evaluate(() => window.__meshrig.snapshot());
  const diff = pixelDifference(before, after);
  assert.ok(diff > 0.002, `the picture changed: ${diff}`);
  await shot(page, 'posed');
  await shot(page, 'posed-view', '#stage');

  // Posing uploads bone data only: per frame no more than the bone texture and the
  // bone lines, never a buffer the size of the mesh (skinning runs on the GPU).
  await page.evaluate(() => Object.assign(window.__gl, { calls: 0, bytes: 0, largest: 0 }));
  const frames0 = (await state(page)).frames;
  for (let deg = 0; deg < 40; deg += 4) {
    const f = (await state(page)).frames;
    await page.locator('#rot-y').fill(String(deg));
    await page.waitForFunction((n) => window.__meshrig.state().frames > n, f);
  }
  const frames = (await state(page)).frames - frames0;
  const gl = await page.evaluate(() => window.__gl);
  const nb = first.joints.length, nv = first.vertices;
  const side = 2 ** Math.ceil(Math.log2(Math.max(4, Math.ceil(Math.sqrt(nb * 4)))));
  const perFrame = side * side * 16 + 24 * nb + 256;
  assert.ok(gl.calls >= frames, `bone matrices uploaded each frame: ${gl.calls} calls, ${frames} frames`);
  assert.ok(gl.bytes <= frames * perFrame, `uploaded ${gl.bytes} bytes in ${frames} frames`);
  assert.ok(gl.largest < nv * 12, `largest upload ${gl.largest} bytes; the positions are ${nv * 12}`);
  await page.locator('#rot-y').fill('0');
  first.posedJoint = j;

  // Heat map of the selected joint: its most weighted vertex red, an unweighted one blue.
  const w = first.doc.weights;
  const weightOn = (v) => w.joints[v].reduce((s, jj, n) => s + (jj === j ? w.values[v][n] : 0), 0);
  const cold = w.joints.findIndex((_, v) => weightOn(v) === 0);
  await page.locator('#chk-heat').check();
  const [hot, coldColor] = await page.evaluate((v) => window.__meshrig.heatColors(v), [verts[0], cold]);
  assert.ok(hot[0] > hot[2], `hot vertex is red: ${hot}`);
  assert.ok(coldColor[2] > coldColor[0], `cold vertex is blue: ${coldColor}`);
  await shot(page, 'heatmap');
  await page.locator('#chk-heat').uncheck();

  // X-ray changes the picture; fit keeps the rig in view.
  const opaque = await page.evaluate(() => window.__meshrig.snapshot());
  await page.locator('#chk-xray').check();
  const xray = await page.evaluate(() => window.__meshrig.snapshot());
  assert.ok(pixelDifference(opaque, xray) > 0.002, 'x-ray changes the picture');
  await shot(page, 'xray');
  await page.locator('#chk-xray').uncheck();
  await page.locator('#btn-fit').click();

  // Reset pose: back to the rest positions.
  await page.locator('#btn-reset').click();
  const back = await page.evaluate((v) => window.__meshrig.skinned(v), verts);
  assert.ok(maxDistance(rest, back) < 1e-4 * first.diag, 'reset pose restores the rest shape');
  assert.equal((await state(page)).posed, false);
  assert.equal(await page.locator('#rot-x').inputValue(), '0');
  assertNoProblems(page);
});

test('split a bone, delete a joint, move a joint, discard', T, async () => {
  const n = first.joints.length;
  const j = branchJoints()[0];
  await page.locator(`#tree button.joint[data-joint="${j}"]`).click();
  await page.locator('#tab-edit').click();
  assert.equal((await state(page)).editing, true);

  await page.locator('#btn-split').click();
  let s = await state(page);
  assert.equal(s.joints, n + 1);
  assert.equal(s.treeJoints, n + 1);
  assert.equal(await page.locator('#joint-name').textContent(), `${first.joints[j].name}_split`);

  await page.locator('#btn-del-joint').click();  // the new joint: its child goes back to the old parent
  s = await state(page);
  assert.equal(s.joints, n);
  assert.equal(await page.locator(`#tree button.joint:text-is("${first.joints[j].name}_split")`).count(), 0);

  await page.locator(`#tree button.joint[data-joint="${j}"]`).click();
  const x0 = Number(await page.locator('#pos-x').inputValue());
  const screenBefore = await page.evaluate((i) => window.__meshrig.jointScreen(i), j);
  await page.locator('#pos-x').fill(String(x0 + 0.1 * first.diag));
  await page.locator('#pos-x').press('Tab');
  s = await state(page);
  assert.equal(s.dirty, true);
  const screenAfter = await page.evaluate((i) => window.__meshrig.jointScreen(i), j);
  assert.ok(Math.hypot(screenAfter.x - screenBefore.x, screenAfter.y - screenBefore.y) > 3, 'the joint moved on screen');
  assert.equal(await page.locator('#btn-reskin').isEnabled(), true);
  await shot(page, 'edited');

  await page.locator('#btn-discard').click();
  s = await state(page);
  assert.equal(s.editing, false);
  assert.equal(s.joints, n);
  assertNoProblems(page);
});

test('delete a branch and re-skin: a new job with fewer joints is shown', T, async () => {
  const n = first.joints.length;
  const j = branchJoints()[0];
  const gone = subtreeSize(first.children, j);
  await page.locator(`#tree button.joint[data-joint="${j}"]`).click();
  await page.locator('#tab-edit').click();
  await page.locator('#btn-del-branch').click();
  assert.equal((await state(page)).joints, n - gone);
  await page.locator('#btn-reskin').click();
  const s = await waitLoaded(page, { notId: first.id });
  assert.notEqual(s.jobId, first.id);
  assert.equal(s.jobState, 'succeeded');
  assert.equal(s.joints, n - gone);
  assert.equal(s.treeJoints, n - gone);
  assert.equal(await page.evaluate(() => location.hash), `#/jobs/${s.jobId}`);
  const { body: doc } = await getJson(`${server.url}/api/v1/jobs/${s.jobId}/skeleton.json`);
  assert.equal(doc.joints.length, n - gone);
  assert.ok(!doc.joints.some((x) => x.name === first.joints[j].name), 'the deleted joint is gone');
  assert.equal(doc.weights.joints.length, first.doc.weights.joints.length, 'weights for every vertex');
  await shot(page, 'reskinned');
  assertNoProblems(page);
});

test('the options reach the job; 8 influences per vertex skin on the GPU; Z up; QEM extraction', T, async () => {
  await page.locator('#opt-detail').fill('0.3');
  await page.locator('#opt-qem').check();
  await page.locator('#opt-influences').fill('8');
  await page.locator('#opt-up').selectOption('z');
  // The job shown before the upload, read first: a small mesh can be rigged and shown
  // before a read after setInputFiles, which then waited for a job other than the new one.
  const shown = (await state(page)).jobId;
  await page.locator('#file').setInputFiles(meshPath('cow.off'));
  const s = await waitLoaded(page, { notId: shown });
  const { body: job } = await getJson(`${server.url}/api/v1/jobs/${s.jobId}`);
  assert.equal(job.options.max_influences, 8);
  assert.equal(job.options.detail, 0.3);
  assert.equal(job.options.up_axis, 'z');
  assert.equal(job.options.extraction, 'qem');
  const { body: doc } = await getJson(`${server.url}/api/v1/jobs/${s.jobId}/skeleton.json`);
  assert.equal(doc.weights.influences, 8);
  // Pose every joint a little: the shader (8 influences) and the CPU reference agree
  // that the mesh moved, and the picture changes.
  const info = await page.evaluate(() => window.__meshrig.meshInfo());
  assert.equal(info.vertices, doc.weights.joints.length);
  assertJointsInside(doc.joints, info);  // the .glb's +Y up turned back to Z up
  const all = Array.from({ length: info.vertices }, (_, i) => i).filter((i) => i % 7 === 0);
  const rest = await page.evaluate((v) => window.__meshrig.skinned(v), all);
  const before = await page.evaluate(() => window.__meshrig.snapshot());
  for (let j = 1; j < doc.joints.length; ++j) {
    await page.locator(`#tree button.joint[data-joint="${j}"]`).click();
    await page.locator('#rot-z').fill('25');
  }
  const posed = await page.evaluate((v) => window.__meshrig.skinned(v), all);
  assert.ok(maxDistance(rest, posed) > 0.01 * info.diagonal);
  assert.ok(pixelDifference(before, await page.evaluate(() => window.__meshrig.snapshot())) > 0.002);
  await shot(page, 'eight-influences-z-up');
  await page.locator('#btn-reset').click();
  await page.locator('#opt-detail').fill('0.5');
  await page.locator('#opt-influences').fill('4');
  await page.locator('#opt-up').selectOption('y');
  await page.locator('#opt-qem').uncheck();
  assertNoProblems(page);
});

test('recent jobs reopen a job; each download returns its file', T, async () => {
  await page.locator('#btn-refresh').click();
  const item = page.locator(`#recent button[data-id="${first.id}"]`);
  await item.waitFor();
  await item.click();
  const s = await waitLoaded(page, { id: first.id });
  assert.equal(s.jobId, first.id);
  assert.equal(s.joints, first.joints.length);

  const get = async (button) => {
    const [dl] = await Promise.all([page.waitForEvent('download'), page.locator(button).click()]);
    const file = path.join(ARTIFACTS, dl.suggestedFilename());
    await dl.saveAs(file);
    return { name: dl.suggestedFilename(), bytes: fs.readFileSync(file) };
  };
  const dae = await get('#dl-dae');
  assert.match(dae.name, /\.dae$/);
  const xml = dae.bytes.toString('utf8');
  assert.match(xml, /<COLLADA[^>]*version="1\.5\.0"/);
  assert.match(xml, /<skin\b/);

  const glb = await get('#dl-glb');
  assert.match(glb.name, /\.glb$/);
  assert.equal(glb.bytes.subarray(0, 4).toString('latin1'), 'glTF');
  assert.equal(glb.bytes.readUInt32LE(8), glb.bytes.length, 'glb length field');
  // What three.js's own GLTFLoader makes of it.
  const info = await page.evaluate((id) => window.__meshrig.inspectGlb(`/api/v1/jobs/${id}/rig.glb`), first.id);
  assert.ok(info.skinnedMeshes >= 1, `a SkinnedMesh: ${JSON.stringify(info)}`);
  assert.equal(info.bones, first.joints.length);
  assert.equal(info.vertices, first.vertices);
  assert.ok(info.hasJoints && info.hasWeights);

  const js = await get('#dl-json');
  assert.match(js.name, /\.json$/);
  const doc = JSON.parse(js.bytes.toString('utf8'));
  assert.equal(doc.version, 1);
  assert.deepEqual(doc.joints, first.joints);
  assertNoProblems(page);
});

test('a shared link opens the job (#/jobs/<id> and ?job=<id>)', T, async () => {
  for (const link of [`${server.url}/#/jobs/${first.id}`, `${server.url}/?job=${first.id}`]) {
    const other = await openPage(browser, link);
    const s = await waitLoaded(other, { id: first.id });
    assert.equal(s.jobId, first.id);
    assert.equal(s.treeJoints, first.joints.length);
    assert.equal(await other.locator('#share-url').inputValue(), `${server.url}/#/jobs/${first.id}`);
    assertNoProblems(other);
    await other.context().close();
  }
});

