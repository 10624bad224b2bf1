// The viewer page: upload, job progress, the rig in 3D, posing, skeleton edits,
// re-skin, downloads, recent jobs. Routes: #/jobs/<id> (also ?job=<id>).
import { Api, ApiError } from './api.js';
import { Viewer, inspectGlb, surfaceFromGlb } from './viewer.js';
import * as rig from './rig.js';

const $ = (id) => document.getElementById(id);
const TERMINAL = new Set(['succeeded', 'failed', 'canceled']);
const FORMATS = ['obj', 'off', 'ply', 'stl'];

const api = new Api({ askKey });
const viewer = new Viewer($('view'));

const state = {
  job: null,        // the job record shown
  doc: null,        // its skeleton JSON
  joints: null,     // rig.js joints of doc (what the GPU skins with)
  edit: null,       // edited joints, or null when not editing
  dirty: false,     // edit differs from joints
  selected: -1,
  loaded: false,    // the rig of state.job is on screen
  follow: null,     // AbortController of the event stream followed
  progress: null,
  error: null,
};

// ---------- errors and progress ----------

function showError(err, title = 'Error') {
  const message = err instanceof Error ? err.message : (err && err.message) || String(err);
  const code = err instanceof ApiError ? `${err.code}${err.status ? ` (HTTP ${err.status})` : ''}` : (err && err.code) || '';
  state.error = { message, code };
  $('error-title').textContent = title;
  $('error-message').textContent = message;
  $('error-code').textContent = code;
  $('error').hidden = false;
}

function clearError() { state.error = null; $('error').hidden = true; }

function showProgress(label, fraction) {
  state.progress = { label, fraction };
  $('progress').hidden = false;
  $('empty').hidden = true;
  $('progress-label').textContent = label;
  $('progress-bar').firstElementChild.style.width = `${Math.round(Math.max(0, Math.min(1, fraction || 0)) * 100)}%`;
}

function hideProgress() { state.progress = null; $('progress').hidden = true; }

function errorOfJob(job) {
  const e = job.error;
  if (!e) return { code: job.state, message: `the job ${job.state}` };
  return typeof e === 'string' ? { code: job.state, message: e } : { code: e.code || job.state, message: e.message || String(e.code) };
}

// ---------- API key ----------

function askKey(rejected) {
  const dialog = $('key-dialog');
  $('key-msg').textContent = rejected ? 'The server did not accept that key. Try again:' : 'This server needs an API key.';
  $('key-input').value = '';
  return new Promise((resolve) => {
    dialog.addEventListener('close', () => {
      resolve(dialog.returnValue === 'ok' ? $('key-input').value.trim() || null : null);
    }, { once: true });
    dialog.showModal();
    $('key-input').focus();
  });
}

// ---------- upload ----------

function options() {
  const o = {
    detail: Number($('opt-detail').value),
    max_influences: Number($('opt-influences').value),
    up_axis: $('opt-up').value,
  };
  if ($('opt-fill').checked) o.fill_holes = true;  // the server's default limit
  if ($('opt-qem').checked) o.extraction = 'qem';
  return o;
}

async function upload(file) {
  clearError();
  const ext = (file.name.split('.').pop() || '').toLowerCase();
  if (!FORMATS.includes(ext)) {
    showError({ code: 'unsupported_format', message: `${file.name}: not an OBJ, OFF, PLY or STL file` }, 'Cannot upload');
    return;
  }
  const opts = options();
  if (!(opts.max_influences >= 1 && opts.max_influences <= 8)) {
    showError({ code: 'invalid_options', message: 'max influences is 1 to 8' }, 'Cannot upload');
    return;
  }
  showProgress(`Uploading ${file.name}…`, 0);
  try {
    const job = await api.createJob(file, opts, (f) => showProgress(`Uploading ${file.name}… ${Math.round(f * 100)}%`, f));
    go(job.id);
  } catch (e) {
    hideProgress();
    showError(e, 'Upload refused');
  }
  refreshRecent();
}

function installUpload() {
  const drop = $('drop');
  $('file').addEventListener('change', (e) => {
    const f = e.target.files[0];
    e.target.value = '';
    if (f) upload(f);
  });
  for (const target of [drop, $('stage')]) {
    target.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
    target.addEventListener('dragleave', () => drop.classList.remove('over'));
    target.addEventListener('drop', (e) => {
      e.preventDefault();
      drop.classList.remove('over');
      const f = e.dataTransfer && e.dataTransfer.files[0];
      if (f) upload(f);
    });
  }
  $('opt-detail').addEventListener('input', () => { $('opt-detail-out').textContent = Number($('opt-detail').value).toFixed(2); });
}

// ---------- routing and jobs ----------

function go(id) { location.hash = `#/jobs/${encodeURIComponent(id)}`; }

function route() {
  const q = new URLSearchParams(location.search).get('job');
  if (q && !location.hash) { history.replaceState(null, '', `${location.pathname}#/jobs/${encodeURIComponent(q)}`); }
  const m = /^#\/jobs\/([^/?#]+)/.exec(location.hash);
  if (m) openJob(decodeURIComponent(m[1]));
  else showHome();
}

function showHome() {
  stopFollowing();
  state.job = null; state.loaded = false;
  viewer.clear();
  setJointsUi(null);
  $('job-title').textContent = '';
  $('job-state').hidden = true;
  $('share').hidden = $('btn-copy').hidden = true;
  $('downloads').hidden = true;
  $('toolbar').hidden = true;
  $('empty').hidden = false;
  hideProgress();
}

function stopFollowing() {
  if (state.follow) state.follow.abort();
  state.follow = null;
}

function showJobHeader(job) {
  $('job-title').textContent = job.name || job.id;
  const badge = $('job-state');
  badge.hidden = false;
  badge.textContent = job.state;
  badge.className = `badge ${job.state}`;
  $('share-url').value = `${location.origin}${location.pathname}#/jobs/${encodeURIComponent(job.id)}`;
  $('share').hidden = $('btn-copy').hidden = false;
  document.title = `meshrig · ${job.name || job.id}`;
  for (const b of document.querySelectorAll('#recent button')) b.classList.toggle('current', b.dataset.id === job.id);
}

async function openJob(id) {
  stopFollowing();
  clearError();
  state.loaded = false;
  state.job = { id, state: 'loading' };
  viewer.clear();
  setJointsUi(null);
  $('downloads').hidden = true;
  $('toolbar').hidden = true;
  $('empty').hidden = true;
  let job;
  try {
    job = await api.job(id);
  } catch (e) {
    if (state.job.id !== id) return;
    hideProgress();
    showError(e, 'Cannot open the job');
    return;
  }
  if (state.job.id !== id) return;
  state.job = job;
  showJobHeader(job);
  if (!TERMINAL.has(job.state)) job = await follow(job);
  if (!job || state.job.id !== id) return;
  state.job = job;
  showJobHeader(job);
  hideProgress();
  refreshRecent();
  if (job.state === 'succeeded') await loadRig(job);
  else showError(errorOfJob(job), job.state === 'canceled' ? 'Job canceled' : 'Rigging failed');
}

function progressLabel(job) {
  if (job.state === 'queued') return 'Queued…';
  const stage = job.stage ? `${job.stage.replace(/_/g, ' ')}` : 'Working';
  return `${stage[0].toUpperCase()}${stage.slice(1)} · ${Math.round((job.progress || 0) * 100)}%`;
}

// Follows the job's event stream (and polls when the stream is not available)
// until it is finished; returns the final job record.
async function follow(job) {
  const id = job.id;
  const ctl = new AbortController();
  state.follow = ctl;
  showProgress(progressLabel(job), job.progress);
  let current = job;
  const onEvent = (type, data) => {
    if (!data || typeof data !== 'object') return true;
    const j = data.job && typeof data.job === 'object' ? data.job : data;
    current = { ...current, ...j, id };
    if (current.state) {
      $('job-state').textContent = current.state;
      $('job-state').className = `badge ${current.state}`;
    }
    showProgress(progressLabel(current), current.progress);
    return !TERMINAL.has(current.state);
  };
  try {
    await api.events(id, onEvent, ctl.signal);
  } catch (e) {
    if (ctl.signal.aborted) return null;
    console.warn('event stream unavailable, polling', e.message);
  }
  // The stream ended (or failed): the record is the truth; poll until finished.
  for (;;) {
    if (ctl.signal.aborted) return null;
    try {
      current = await api.job(id);
    } catch (e) {
      if (ctl.signal.aborted) return null;
      showError(e, 'Lost the job');
      return null;
    }
    if (TERMINAL.has(current.state)) break;
    showProgress(progressLabel(current), current.progress);
    await new Promise((r) => setTimeout(r, 500));
  }
  if (state.follow === ctl) state.follow = null;
  return ctl.signal.aborted ? null : current;
}

async function loadRig(job) {
  showProgress('Loading the rig…', 1);
  try {
    const upAxis = (job.options && job.options.up_axis) || 'y';
    const doc = await api.skeleton(job.id);
    if (state.job.id !== job.id) return;
    // The surface comes from the .glb (skeleton JSON v1 gives counts only).
    let surface = null;
    if (!(doc.mesh && Array.isArray(doc.mesh.vertices))) {
      const res = await api.request(`/api/v1/jobs/${encodeURIComponent(job.id)}/rig.glb`);
      surface = await surfaceFromGlb(await res.arrayBuffer(), upAxis);
      if (state.job.id !== job.id) return;
    }
    const joints = rig.fromJson(doc);
    viewer.setRig(doc, joints, { upAxis, surface });
    state.doc = doc;
    state.joints = joints;
    state.edit = null;
    state.dirty = false;
    viewer.setXray($('chk-xray').checked);
    setJointsVisible($('chk-joints').checked);
    viewer.setGizmo($('chk-gizmo').checked);
    setJointsUi(joints);
    $('downloads').hidden = false;
    $('toolbar').hidden = false;
    state.loaded = true;
  } catch (e) {
    showError(e, 'Cannot show the rig');
  } finally {
    hideProgress();
  }
}

// ---------- recent jobs ----------

async function refreshRecent() {
  let jobs;
  try {
    jobs = await api.jobs(20);
  } catch (e) {
    if (!(e instanceof ApiError && e.status === 401)) console.warn('recent jobs:', e.message);
    return;
  }
  const ul = $('recent');
  ul.replaceChildren(...jobs.map((j) => {
    const li = document.createElement('li');
    const b = document.createElement('button');
    b.className = 'job';
    b.dataset.id = j.id;
    const name = document.createElement('span');
    name.textContent = j.name || j.id.slice(0, 8);
    const when = document.createElement('span');
    when.className = 'when';
    const t = j.created_at || j.created || j.submitted_at;
    // The API gives Unix seconds; accept milliseconds and ISO strings too.
    const date = typeof t === 'number' ? new Date(t < 1e12 ? t * 1000 : t) : t ? new Date(t) : null;
    when.textContent = `${j.state}${date && !isNaN(date) ? ` · ${date.toLocaleTimeString()}` : ''}`;
    b.append(name, when);
    b.classList.toggle('current', Boolean(state.job && state.job.id === j.id));
    b.addEventListener('click', () => go(j.id));
    li.append(b);
    return li;
  }));
  if (jobs.length === 0) ul.innerHTML = '<li class="when">none yet</li>';
}

// ---------- joint tree and selection ----------

function shownJoints() { return state.edit || state.joints; }

function setJointsUi(joints) {
  const tree = $('tree');
  state.selected = -1;
  $('joint').hidden = true;
  if (!joints) {
    tree.replaceChildren();
    $('joint-count').textContent = '';
    $('edits').hidden = true;
    return;
  }
  const kids = rig.children(joints);
  const build = (i) => {
    const li = document.createElement('li');
    const b = document.createElement('button');
    b.className = 'joint';
    b.dataset.joint = String(i);
    b.textContent = joints[i].name;
    b.addEventListener('click', () => select(i));
    li.append(b);
    if (kids[i].length) {
      const ul = document.createElement('ul');
      ul.append(...kids[i].map(build));
      li.append(ul);
    }
    return li;
  };
  const ul = document.createElement('ul');
  ul.append(build(0));
  tree.replaceChildren(ul);
  $('joint-count').textContent = `(${joints.length})`;
  $('edits').hidden = !state.edit;
  if (state.edit) {
    $('edit-status').textContent = state.dirty
      ? `Skeleton edited: ${state.edit.length} joints (the rig has ${state.joints.length}). Re-skin to compute weights for it.`
      : 'Editing: move, split or delete joints, then re-skin.';
  }
  $('btn-reskin').disabled = !state.dirty;
}

function select(i) {
  const joints = shownJoints();
  if (!joints || i < 0 || i >= joints.length) i = -1;
  state.selected = i;
  viewer.select(i);
  for (const b of document.querySelectorAll('#tree button.joint')) {
    const on = Number(b.dataset.joint) === i;
    b.classList.toggle('selected', on);
    if (on) b.scrollIntoView({ block: 'nearest' });
  }
  $('joint').hidden = i < 0;
  if (i < 0) return;
  const j = joints[i];
  const parent = j.parent >= 0 ? joints[j.parent].name : 'none (root)';
  $('joint-name').textContent = j.name;
  $('joint-name').title = `parent: ${parent}`;
  syncPoseSliders();
  syncPositionInputs();
  const root = j.parent < 0;
  $('btn-split').disabled = root;
  $('btn-del-branch').disabled = root;
  $('btn-del-joint').disabled = root && rig.children(joints)[i].length !== 1;
  setTab(state.edit ? 'edit' : 'pose');
}

function syncPoseSliders() {
  const r = viewer.rotation(state.selected);
  ['x', 'y', 'z'].forEach((a, k) => {
    const v = Math.round(r[k]);
    $(`rot-${a}`).value = String(v);
    $(`rot-${a}-out`).textContent = `${v}°`;
  });
}

function syncPositionInputs() {
  const joints = shownJoints();
  if (state.selected < 0 || !joints) return;
  const p = joints[state.selected].position;
  ['x', 'y', 'z'].forEach((a, k) => { $(`pos-${a}`).value = String(+p[k].toFixed(5)); });
}

function setTab(tab) {
  $('tab-pose').classList.toggle('active', tab === 'pose');
  $('tab-edit').classList.toggle('active', tab === 'edit');
  $('pose-tools').hidden = tab !== 'pose';
  $('edit-tools').hidden = tab !== 'edit';
}

function setJointsVisible(on) {
  for (const s of viewer.spheres) s.visible = on;
  if (viewer.lines) viewer.lines.visible = on;
  viewer.requestRender();
}

// ---------- posing ----------

function installPose() {
  for (const a of ['x', 'y', 'z']) {
    $(`rot-${a}`).addEventListener('input', () => {
      if (state.selected < 0 || state.edit) return;
      const deg = ['x', 'y', 'z'].map((b) => Number($(`rot-${b}`).value));
      viewer.setRotation(state.selected, deg);
      $(`rot-${a}-out`).textContent = `${deg[['x', 'y', 'z'].indexOf(a)]}°`;
    });
  }
  $('btn-reset').addEventListener('click', () => { viewer.resetPose(); syncPoseSliders(); });
  $('btn-fit').addEventListener('click', () => viewer.fit());
  $('chk-xray').addEventListener('change', (e) => viewer.setXray(e.target.checked));
  $('chk-joints').addEventListener('change', (e) => setJointsVisible(e.target.checked));
  $('chk-heat').addEventListener('change', (e) => viewer.setHeat(e.target.checked));
  $('chk-gizmo').addEventListener('change', (e) => viewer.setGizmo(e.target.checked));
  viewer.addEventListener('pick', (e) => select(e.joint));
  viewer.addEventListener('gizmo', () => {
    if (state.selected < 0) return;
    if (viewer.mode === 'pose') syncPoseSliders();
    else moveSelected(viewer.anchorPosition(state.selected), false);
  });
  $('tab-pose').addEventListener('click', () => {
    if (state.edit && state.dirty) {
      $('edit-status').textContent = 'Re-skin or discard the edits to pose again: the weights belong to the old skeleton.';
      return;
    }
    if (state.edit) discardEdits();
    setTab('pose');
  });
  $('tab-edit').addEventListener('click', () => { beginEdit(); setTab('edit'); });
}

// ---------- editing ----------

function beginEdit() {
  if (state.edit || !state.joints) return;
  state.edit = state.joints.map((j) => ({ ...j, position: j.position.slice() }));
  state.dirty = false;
  const sel = state.selected;
  viewer.showEditedSkeleton(state.edit);
  setJointsVisible($('chk-joints').checked);
  setJointsUi(state.edit);
  syncPoseSliders();
  select(sel);
}

function applyEdit(edit, selectAfter) {
  beginEdit();
  let result;
  try {
    result = edit(state.edit);
  } catch (e) {
    showError(e, 'Cannot edit');
    return;
  }
  clearError();
  state.edit = result;
  state.dirty = true;
  viewer.showEditedSkeleton(state.edit);
  setJointsVisible($('chk-joints').checked);
  setJointsUi(state.edit);
  select(selectAfter);
}

function moveSelected(position, updateView = true) {
  const i = state.selected;
  if (i < 0 || !position.every(Number.isFinite)) return;
  beginEdit();
  state.edit = rig.moveJoint(state.edit, i, position);
  state.dirty = true;
  if (updateView) viewer.moveAnchor(i, position);
  $('edits').hidden = false;
  $('btn-reskin').disabled = false;
  $('edit-status').textContent = `Skeleton edited: ${state.edit.length} joints. Re-skin to compute weights for it.`;
  syncPositionInputs();
}

function discardEdits() {
  state.edit = null;
  state.dirty = false;
  const sel = state.selected < (state.joints ? state.joints.length : 0) ? state.selected : -1;
  viewer.showRigSkeleton();
  setJointsVisible($('chk-joints').checked);
  setJointsUi(state.joints);
  select(sel);
  setTab('pose');
}

async function reskin() {
  if (!state.edit || !state.job) return;
  try {
    rig.validate(state.edit);
  } catch (e) {
    showError(e, 'Cannot re-skin');
    return;
  }
  $('btn-reskin').disabled = true;
  clearError();
  try {
    const job = await api.reskin(state.job.id, rig.toJson(state.edit));
    go(job.id);
    refreshRecent();
  } catch (e) {
    showError(e, 'Re-skin refused');
    $('btn-reskin').disabled = false;
  }
}

function installEdit() {
  $('btn-del-joint').addEventListener('click', () => {
    const i = state.selected, p = shownJoints()[i].parent;
    applyEdit((js) => rig.deleteJoint(js, i), p >= 0 ? p : 0);
  });
  $('btn-del-branch').addEventListener('click', () => {
    const i = state.selected, p = shownJoints()[i].parent;
    applyEdit((js) => rig.deleteBranch(js, i), p);
  });
  $('btn-split').addEventListener('click', () => {
    const i = state.selected;
    applyEdit((js) => rig.splitBone(js, i).joints, i);
  });
  for (const a of ['x', 'y', 'z']) {
    $(`pos-${a}`).addEventListener('change', () => {
      moveSelected(['x', 'y', 'z'].map((b) => Number($(`pos-${b}`).value)));
    });
  }
  $('btn-reskin').addEventListener('click', reskin);
  $('btn-discard').addEventListener('click', discardEdits);
}

// ---------- downloads ----------

async function download(file, ext) {
  const job = state.job;
  if (!job) return;
  try {
    const { blob, name } = await api.download(job.id, file, `${job.name || job.id}${ext}`);
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = name;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  } catch (e) {
    showError(e, 'Download failed');
  }
}

function installDownloads() {
  $('dl-dae').addEventListener('click', () => download('rig.dae', '.dae'));
  $('dl-glb').addEventListener('click', () => download('rig.glb', '.glb'));
  $('dl-json').addEventListener('click', () => download('skeleton.json', '.skeleton.json'));
}

// ---------- start ----------

installUpload();
installPose();
installEdit();
installDownloads();
$('btn-error-close').addEventListener('click', clearError);
$('btn-refresh').addEventListener('click', refreshRecent);
$('btn-copy').addEventListener('click', () => {
  const url = $('share-url').value;
  if (navigator.clipboard) navigator.clipboard.writeText(url).catch(() => $('share-url').select());
  else $('share-url').select();
});
window.addEventListener('hashchange', route);
route();
refreshRecent();

// A small read-only hook for the browser tests (web/tests/viewer.test.mjs).
window.__meshrig = {
  state: () => ({
    jobId: state.job && state.job.id,
    jobState: state.job && state.job.state,
    loaded: state.loaded,
    joints: shownJoints() ? shownJoints().length : 0,
    treeJoints: document.querySelectorAll('#tree button.joint').length,
    selected: state.selected,
    editing: Boolean(state.edit),
    dirty: state.dirty,
    posed: viewer.isPosed(),
    error: state.error,
    progress: state.progress,
    frames: viewer.frames,
  }),
  meshInfo: () => viewer.meshInfo(),
  skinned: (indices) => viewer.skinnedPositions(indices),
  rest: (indices) => viewer.restPositions(indices),
  mostInfluenced: (joint, count) => viewer.mostInfluenced(joint, count),
  jointScreen: (i) => viewer.jointScreen(i),
  snapshot: () => viewer.snapshot(),
  webgl: () => viewer.webglInfo(),
  heatColors: (indices) => {
    const c = viewer.mesh && viewer.mesh.geometry.attributes.color;
    return c ? indices.map((i) => [c.getX(i), c.getY(i), c.getZ(i)]) : [];
  },
  inspectGlb: async (url) => inspectGlb(await (await api.request(url)).arrayBuffer()),
};
