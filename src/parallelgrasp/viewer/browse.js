// The grasp browser of a parallelgrasp page: a panel with a slider over the configurations,
// previous/next buttons (and the arrow keys) and the current grasp's pose, torques and
// feasibility. It drives meshcat's animation (one keyframe per configuration) and follows it
// when meshcat's own play / scrub controls are used. Evaluated by meshcat's set_control with
// `this` bound to the viewer; the value of the expression is the slider's callback.
((viewer, data) => {
  const state = window.parallelgraspBrowser || (window.parallelgraspBrowser = { current: 0 });
  const first = state.data === undefined;
  state.data = data;
  const count = data.frames.length;
  const animator = viewer.animator;

  if (!document.getElementById("pg-panel")) {
    const style = document.createElement("style");
    style.textContent = `
      #pg-panel { position: absolute; right: 12px; bottom: 12px; max-width: 600px;
        background: rgba(24, 28, 36, 0.86); color: #eef0f4; border-radius: 8px;
        padding: 10px 14px; font: 13px/1.35 system-ui, sans-serif; user-select: none; }
      #pg-title { font-weight: 600; margin-bottom: 6px; }
      #pg-nav { display: flex; align-items: center; gap: 8px; margin-bottom: 6px; }
      #pg-nav button { background: #3a4252; color: #fff; border: 0; border-radius: 4px;
        padding: 2px 9px; font-size: 13px; cursor: pointer; }
      #pg-slider { flex: 1; min-width: 220px; }
      #pg-count { font-variant-numeric: tabular-nums; min-width: 90px; text-align: right; }
      #pg-info table { border-collapse: collapse; font-variant-numeric: tabular-nums; }
      #pg-info td, #pg-info th { padding: 1px 8px 1px 0; text-align: right; }
      #pg-info th { font-weight: 500; color: #aeb6c6; }
      #pg-info td:first-child, #pg-info th:first-child { text-align: left; }
      .pg-ok { color: #7ee08a; font-weight: 600; }
      .pg-bad { color: #ff7b72; font-weight: 600; }
      .pg-dim { color: #aeb6c6; }
      #pg-legend { margin-top: 6px; color: #c8cedb; font-size: 12px; }
      .pg-bar { display: inline-block; width: 140px; height: 10px; vertical-align: middle;
        border-radius: 2px; margin: 0 4px; }
      .pg-swatch { display: inline-block; width: 10px; height: 10px; vertical-align: middle;
        border-radius: 2px; margin: 0 3px 0 8px; }`;
    document.head.appendChild(style);
    const panel = document.createElement("div");
    panel.id = "pg-panel";
    panel.innerHTML = `<div id="pg-title"></div>
      <div id="pg-nav"><button id="pg-prev" title="previous configuration (left arrow)">&#9664;</button>
      <input id="pg-slider" type="range" min="0" step="1" value="0">
      <button id="pg-next" title="next configuration (right arrow)">&#9654;</button>
      <span id="pg-count"></span></div>
      <div id="pg-info"></div><div id="pg-legend"></div>`;
    document.body.appendChild(panel);
    document.getElementById("pg-prev").onclick = () => state.goTo(state.current - 1);
    document.getElementById("pg-next").onclick = () => state.goTo(state.current + 1);
    document.getElementById("pg-slider").oninput = (e) => state.goTo(Number(e.target.value));
    document.addEventListener("keydown", (e) => {
      if (e.target.tagName === "INPUT" && e.target.type !== "range") return;
      if (e.key === "ArrowLeft") state.goTo(state.current - 1);
      if (e.key === "ArrowRight") state.goTo(state.current + 1);
    });
    window.addEventListener("hashchange", () => {
      const match = /frame=(\d+)/.exec(location.hash);
      if (match) state.goTo(Number(match[1]));
    });
  }

  // The orbit centre: on the palm's x axis, where meshcat's camera frame and the palm frame
  // agree (set it again only when it changes, not to undo the user's own orbiting).
  if (viewer.controls && state.target !== data.target) {
    viewer.controls.target.set(data.target, 0, 0);
    viewer.controls.update();
    state.target = data.target;
  }

  state.frameAt = (time) => Math.max(0, Math.min(count - 1, Math.round(time * data.fps)));

  state.render = (i) => {
    const frame = state.data.frames[i];
    state.current = i;
    document.getElementById("pg-title").innerHTML = state.data.title;
    document.getElementById("pg-info").innerHTML = frame.html;
    document.getElementById("pg-legend").innerHTML = state.data.legend;
    document.getElementById("pg-nav").style.display = count > 1 ? "flex" : "none";
    const slider = document.getElementById("pg-slider");
    slider.max = String(count - 1);
    slider.value = String(i);
    document.getElementById("pg-count").textContent = `${i + 1} / ${count}`;
    const controller = viewer.gui_controllers[state.data.control];
    if (controller && controller.getValue() !== i) {
      controller.object[controller.property] = i;
      controller.updateDisplay();
    }
  };

  // meshcat applies a clip only once its action was started: start them all (paused in
  // time) so that seeking works before "play" was ever pressed.
  const activate = () => {
    for (const action of animator.actions) {
      action.enabled = true;
      action.play();
    }
  };
  if (!animator.parallelgraspHooked) {
    const seek = animator.seek.bind(animator);
    const progress = animator.display_progress.bind(animator);
    animator.parallelgraspSeek = seek;
    animator.seek = (time) => {
      activate();
      seek(time);
      if (state.data.frames.length) state.render(state.frameAt(time));
    };
    animator.display_progress = (time) => {
      progress(time);
      if (animator.playing) state.render(state.frameAt(time));
    };
    animator.parallelgraspHooked = true;
  }

  state.goTo = (value) => {
    const i = Math.max(0, Math.min(count - 1, Math.round(Number(value) || 0)));
    if (animator.actions.length > 0) {
      if (animator.playing) animator.pause();
      activate();
      animator.parallelgraspSeek(i / state.data.fps);
      animator.time = i / state.data.fps;
      if (animator.time_scrubber) animator.time_scrubber.updateDisplay();
    }
    state.render(i);
    viewer.set_dirty();
  };

  let start = data.start;
  const match = /frame=(\d+)/.exec(location.hash);
  if (first && match) start = Number(match[1]);
  state.goTo(start);
  return (value) => state.goTo(value);
})(this, __DATA__)
