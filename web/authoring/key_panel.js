// The composition panel: the keyframes in order (pose, segment length, style, placement and
// facing as numbers; reorder and delete), the root path's via points, and the trajectory control
// τ. It shows the state the app gives it and turns every edit into app.change(...).
import { keyFrames, viaTime } from './composition.js';

const MAX_SEGMENT_FRAMES = 3600;

function element(tag, attributes = {}, children = []) {
  const node = document.createElement(tag);
  for (const [name, value] of Object.entries(attributes)) {
    if (name === 'text') node.textContent = value;
    else if (value !== false && value !== undefined && value !== null) node.setAttribute(name, value);
  }
  for (const child of children) node.append(child);
  return node;
}

function numberInput(field, value, { step = 'any', min, max, disabled = false, title } = {}) {
  return element('input', {
    type: 'number', 'data-field': field, value: String(value), step, min, max, disabled, title,
    class: 'number',
  });
}

export function poseLabel(key) {
  if (key.clip === null) return 'partial key (from the file)';
  return `${key.clip}:${key.frame}${key.mirror ? ':mirror' : ''}`;
}

export class KeyPanel {
  // `app`: {change(edit, description), select(kind, id), error(message), browserPose()}.
  constructor(elements, app) {
    this.elements = elements;
    this.app = app;
    this.styles = [];
    elements.keys.addEventListener('change', (event) => this.onKeyField(event));
    elements.keys.addEventListener('click', (event) => this.onKeyAction(event));
    elements.via.addEventListener('change', (event) => this.onViaField(event));
    elements.via.addEventListener('click', (event) => this.onViaAction(event));
    elements.pathOn.addEventListener('change', () => {
      const on = elements.pathOn.checked;
      app.change((state) => { state.path = on; });
    });
    elements.tau.addEventListener('change', () => {
      const tau = Number(elements.tau.value);
      app.change((state) => { state.tau = tau; });
    });
    elements.tauDefault.addEventListener('click', () => {
      app.change((state) => { state.tau = null; });
    });
  }

  render(state, { fps, selected }) {
    this.state = state;
    this.fps = fps;
    const active = document.activeElement;
    const focus = active && active.dataset && active.dataset.field ?
        { field: active.dataset.field, row: active.closest('li')?.dataset.id } : null;

    const frames = keyFrames(state);
    const keys = this.elements.keys;
    keys.textContent = '';
    state.keys.forEach((key, i) => keys.append(this.keyItem(key, i, frames, selected)));
    if (state.keys.length === 0) {
      keys.append(element('li', {
        class: 'empty', text: 'Pick a clip frame on the left and press "Add keyframe".',
      }));
    }
    this.elements.total.textContent = state.keys.length > 1 ?
        `${frames[frames.length - 1]} frames, ${(frames[frames.length - 1] / fps).toFixed(2)} s` : '';

    this.elements.pathOn.checked = state.path;
    const via = this.elements.via;
    via.textContent = '';
    for (const point of state.via) {
      const time = viaTime(state, point, fps);
      const item = element('li', {
        'data-id': String(point.id),
        class: selected && selected.kind === 'via' && selected.id === point.id ? 'selected' : '',
      }, [
        element('span', { class: 'via-time', text: time === null ? 'unused' : `${time.toFixed(2)} s` }),
        ' x ', numberInput('x', point.x.toFixed(3), { step: 0.05 }),
        ' z ', numberInput('z', point.z.toFixed(3), { step: 0.05 }),
        element('button', { type: 'button', 'data-action': 'delete', title: 'Delete', text: '✕' }),
      ]);
      via.append(item);
    }
    this.elements.tau.value = String(state.tau === null ? 0.75 : state.tau);
    this.elements.tauValue.textContent = state.tau === null ? '0.75 (default)' : state.tau.toFixed(2);

    if (focus && focus.row) {
      const again = this.elements.root.querySelector(
          `li[data-id="${focus.row}"] [data-field="${focus.field}"]`);
      if (again) again.focus();
    }
  }

  keyItem(key, i, frames, selected) {
    const isSelected = selected && selected.kind === 'key' && selected.id === key.id;
    const head = element('div', { class: 'key-head' }, [
      element('span', { class: 'key-name', text: i === 0 ? 'Start' : `Key ${i}` }),
      element('span', { class: 'key-pose', text: poseLabel(key), title: poseLabel(key) }),
      element('button', { type: 'button', 'data-action': 'up', title: 'Earlier', text: '↑',
                          disabled: i === 0 }),
      element('button', { type: 'button', 'data-action': 'down', title: 'Later', text: '↓',
                          disabled: i === this.state.keys.length - 1 }),
      element('button', { type: 'button', 'data-action': 'delete', title: 'Delete', text: '✕' }),
    ]);
    const item = element('li', { 'data-id': String(key.id), class: isSelected ? 'key selected' : 'key' },
                         [head]);
    if (i > 0) {
      item.append(element('div', { class: 'row' }, [
        element('label', {}, ['frames ', numberInput('frames', key.frames, {
          step: 1, min: 1, max: MAX_SEGMENT_FRAMES, title: 'Frames from the previous keyframe',
        })]),
        element('span', { class: 'time', text: `at ${(frames[i] / this.fps).toFixed(2)} s` }),
      ]));
      const select = element('select', { 'data-field': 'style' });
      select.append(element('option', { value: '', text: 'carry on' }));
      for (const style of this.styles) select.append(element('option', { value: style, text: style }));
      if (key.style !== null && typeof key.style === 'object') {
        select.append(element('option', { value: '#mix', text: 'mix (from the file)' }));
        select.value = '#mix';
      } else {
        if (key.style && !this.styles.includes(key.style)) {
          select.append(element('option', { value: key.style, text: key.style }));
        }
        select.value = key.style || '';
      }
      item.append(element('div', { class: 'row' }, [element('label', {}, ['style ', select])]));
      const placed = Boolean(key.place);
      const place = key.place || { x: 0, z: 0, facing: 0 };
      item.append(element('div', { class: 'row' }, [
        element('label', { title: 'Unplaced: the pose stays where it is in its clip' }, [
          element('input', { type: 'checkbox', 'data-field': 'placed', checked: placed }), ' placed',
        ]),
        element('label', {}, [' x ', numberInput('x', place.x.toFixed(3), { step: 0.05, disabled: !placed })]),
        element('label', {}, [' z ', numberInput('z', place.z.toFixed(3), { step: 0.05, disabled: !placed })]),
        element('label', {}, [' facing ', numberInput('facing', place.facing.toFixed(1), { step: 5, disabled: !placed }), '°']),
      ]));
      if (placed && key.place.relative) {
        item.append(element('div', { class: 'note', text: 'relative to the start (as loaded)' }));
      }
    }
    item.append(element('div', { class: 'row' }, [
      element('button', {
        type: 'button', 'data-action': 'use-pose', text: 'Use the browser\'s pose',
        title: 'Replace this keyframe\'s pose by the clip frame shown on the left',
      }),
    ]));
    return item;
  }

  keyIndex(event) {
    const item = event.target.closest('li[data-id]');
    if (!item) return -1;
    const id = Number(item.dataset.id);
    return this.state.keys.findIndex((key) => key.id === id);
  }

  onKeyAction(event) {
    const button = event.target.closest('button[data-action]');
    const index = this.keyIndex(event);
    if (index < 0) return;
    const id = this.state.keys[index].id;
    if (!button) {
      if (!event.target.closest('input, select, label')) this.app.select('key', id);
      return;
    }
    const action = button.dataset.action;
    if (action === 'delete') {
      this.app.change((state) => {
        state.keys.splice(index, 1);
        if (state.keys.length > 0) state.keys[0].place = null;  // the start stays in its clip
        state.via = state.via.filter((via) => via.key !== id);
      });
    } else if (action === 'up' || action === 'down') {
      const other = action === 'up' ? index - 1 : index + 1;
      this.app.change((state) => {
        [state.keys[index], state.keys[other]] = [state.keys[other], state.keys[index]];
        state.keys[0].place = null;
      });
    } else if (action === 'use-pose') {
      const pose = this.app.browserPose();
      if (!pose) {
        this.app.error('Pick a clip and a frame in the clip browser first.');
        return;
      }
      this.app.change((state) => Object.assign(state.keys[index], pose));
    }
  }

  onKeyField(event) {
    const input = event.target;
    const field = input.dataset.field;
    const index = this.keyIndex(event);
    if (!field || index < 1) return;
    const key = this.state.keys[index];
    if (field === 'style') {
      const value = input.value;
      if (value === '#mix') return;
      this.app.change((state) => { state.keys[index].style = value === '' ? null : value; });
      return;
    }
    if (field === 'placed') {
      const on = input.checked;
      this.app.change((state, clipRoot) => {
        const root = clipRoot(state.keys[index]) || { x: 0, z: 0, yaw: 0 };
        state.keys[index].place = on ? { x: root.x, z: root.z, facing: root.yaw, relative: false } : null;
      });
      return;
    }
    const value = Number(input.value);
    if (input.value.trim() === '' || !Number.isFinite(value)) {
      this.app.error(`Key ${index}: ${field} must be a number, not "${input.value}".`);
      this.render(this.state, { fps: this.fps });
      return;
    }
    if (field === 'frames') {
      if (!Number.isInteger(value) || value < 1 || value > MAX_SEGMENT_FRAMES) {
        this.app.error(`Key ${index}: frames must be a whole number from 1 to ${MAX_SEGMENT_FRAMES}.`);
        this.render(this.state, { fps: this.fps });
        return;
      }
      this.app.change((state) => { state.keys[index].frames = value; });
    } else if (key.place && (field === 'x' || field === 'z' || field === 'facing')) {
      this.app.change((state) => { state.keys[index].place[field] = value; });
    }
  }

  viaIndex(event) {
    const item = event.target.closest('li[data-id]');
    if (!item) return -1;
    return this.state.via.findIndex((via) => via.id === Number(item.dataset.id));
  }

  onViaAction(event) {
    const index = this.viaIndex(event);
    if (index < 0) return;
    const button = event.target.closest('button[data-action]');
    if (button && button.dataset.action === 'delete') {
      this.app.change((state) => { state.via.splice(index, 1); });
    } else if (!event.target.closest('input')) {
      this.app.select('via', this.state.via[index].id);
    }
  }

  onViaField(event) {
    const input = event.target;
    const field = input.dataset.field;
    const index = this.viaIndex(event);
    if (index < 0 || (field !== 'x' && field !== 'z')) return;
    const value = Number(input.value);
    if (input.value.trim() === '' || !Number.isFinite(value)) {
      this.app.error(`Path point: ${field} must be a number, not "${input.value}".`);
      this.render(this.state, { fps: this.fps });
      return;
    }
    this.app.change((state) => { state.via[index][field] = value; });
  }
}
