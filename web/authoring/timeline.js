// Playback of the in-betweened motion: play/pause, a slider with the keyframes marked and the
// context shaded, the frame counter, loop and speed. Frames advance with the clock at the
// motion's rate times the speed; `onFrame(frame)` draws one.

export class Timeline {
  // `elements`: play, slider, ticks, shade, counter, loop, speed.
  constructor(elements, onFrame) {
    this.elements = elements;
    this.onFrame = onFrame;
    this.frames = 0;
    this.frame = 0;
    this.fps = 30;
    this.playing = true;
    this.pending = 0;
    elements.play.addEventListener('click', () => {
      // Play from the start again when stopped at the end (loop off).
      if (!this.playing && this.frame >= this.frames - 1) this.show(0);
      this.setPlaying(!this.playing);
      elements.play.blur();  // so that space does not press it again
    });
    elements.slider.addEventListener('input', () => {
      this.setPlaying(false);
      this.show(Number(elements.slider.value));
    });
    elements.slider.addEventListener('change', () => elements.slider.blur());
  }

  // A new motion: `keys` [frame], `context` leading frames. Keeps the frame where it can.
  load(frames, fps, keys, context) {
    this.frames = frames;
    this.fps = fps;
    const { slider, ticks, shade } = this.elements;
    slider.max = String(Math.max(0, frames - 1));
    slider.disabled = frames === 0;
    const last = Math.max(1, frames - 1);
    // Frame f of n sits at 7px + (100% - 14px) * f / (n - 1): the slider thumb is 14 px wide.
    const along = (f) => `calc(7px + (100% - 14px) * ${f / last})`;
    ticks.textContent = '';
    keys.forEach((frame, k) => {
      const tick = document.createElement('div');
      tick.className = 'tick';
      tick.style.left = along(frame);
      tick.title = `key ${k + 1}: frame ${frame}`;
      ticks.appendChild(tick);
    });
    shade.style.width = context > 0 && frames > 0 ? along(context - 0.5) : '0';
    this.show(Math.min(this.frame, Math.max(0, frames - 1)));
  }

  setPlaying(playing) {
    this.playing = playing;
    this.elements.play.textContent = playing ? 'Pause' : 'Play';
  }

  show(frame) {
    this.frame = frame;
    this.elements.slider.value = String(frame);
    this.elements.counter.textContent = `frame ${this.frames === 0 ? 0 : frame} / ${this.frames}`;
    if (this.frames > 0) this.onFrame(frame);
  }

  step(delta) {
    if (this.frames === 0) return;
    this.setPlaying(false);
    this.show((this.frame + delta + this.frames) % this.frames);
  }

  // Advances by `seconds` of wall time.
  tick(seconds) {
    if (!this.playing || this.frames < 2) {
      this.pending = 0;
      return;
    }
    this.pending += seconds * this.fps * Number(this.elements.speed.value);
    const steps = Math.floor(this.pending);
    if (steps === 0) return;
    this.pending -= steps;
    let next = this.frame + steps;
    if (next >= this.frames) {
      if (this.elements.loop.checked) {
        next %= this.frames;
      } else {
        next = this.frames - 1;
        this.setPlaying(false);
      }
    }
    this.show(next);
  }
}
