//! `plan.html`: one self-contained page — the viewer library, the GLB and the plan's states
//! inlined — with orbit, play/pause, a time slider and each state's deviation and clearance.
//! It requests nothing from any network: the GLB is handed to the viewer as a blob URL.

use base64::Engine;
use serde::Serialize;

use crate::ViewError;

/// Google's `<model-viewer>` 4.4.0 (Apache-2.0; it bundles three.js, MIT, and lit, BSD-3-Clause),
/// the UMD build from the npm registry, its source-map comment removed. Licences in `vendor/`.
pub const MODEL_VIEWER_JS: &str = include_str!("../vendor/model-viewer-umd.min.js");

/// Text put inside a `<script>` element: no `<script` or `</script` may open or end one inside
/// it (a `<!--` alone cannot then leave the script).
fn script_safe(text: &str) -> Result<&str, ViewError> {
    let lower = text.to_ascii_lowercase();
    if lower.contains("</script") || lower.contains("<script") {
        return Err(ViewError::Internal("script text holds a script tag"));
    }
    Ok(text)
}

/// JSON safe inside a `<script>` element (`<` escaped, which JSON allows only in strings).
fn json_in_script(value: &impl Serialize) -> Result<String, ViewError> {
    let text = serde_json::to_string(value).map_err(|_| ViewError::Internal("summary json"))?;
    Ok(text.replace('<', "\\u003c"))
}

/// Escapes text for HTML element content.
fn html_text(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page for a GLB and the summary shown beside it (which must hold `title`, `states`
/// with `t`, `translation_deviation_m`, `rotation_deviation_rad`, `clearance_m`, `duration_s`,
/// `camera` and `closest`, as [`crate::plan_view::PlanSummary`] does).
pub fn plan_page(glb: &[u8], summary: &crate::plan_view::PlanSummary) -> Result<String, ViewError> {
    let c = &summary.camera;
    let attributes = format!(
        "camera-target=\"{:.3}m {:.3}m {:.3}m\" camera-orbit=\"{:.1}deg {:.1}deg {:.2}m\"",
        c.target[0], c.target[1], c.target[2], c.theta_deg, c.phi_deg, c.radius_m
    );
    let glb64 = base64::engine::general_purpose::STANDARD.encode(glb);
    let title = html_text(&summary.title);
    let summary = json_in_script(summary)?;
    fill(
        TEMPLATE,
        &[
            ("TITLE", &title),
            ("CAMERA", &attributes),
            ("SUMMARY", &summary),
            ("GLB", &glb64),
            ("MODEL_VIEWER", script_safe(MODEL_VIEWER_JS)?),
        ],
    )
}

/// Replaces each `{{NAME}}` of `template` in one pass (what is put in is never searched again).
fn fill(template: &str, values: &[(&str, &str)]) -> Result<String, ViewError> {
    let mut out =
        String::with_capacity(template.len() + values.iter().map(|v| v.1.len()).sum::<usize>());
    let mut rest = template;
    while let Some(start) = rest.find("{{") {
        out.push_str(&rest[..start]);
        let after = &rest[start + 2..];
        let end = after
            .find("}}")
            .ok_or(ViewError::Internal("unclosed template marker"))?;
        let name = &after[..end];
        let value = values
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or(ViewError::Internal("unknown template marker"))?;
        out.push_str(value.1);
        rest = &after[end + 2..];
    }
    out.push_str(rest);
    Ok(out)
}

const TEMPLATE: &str = r#"<!doctype html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{{TITLE}}</title>
<style>
  html, body { margin: 0; height: 100%; font: 14px/1.4 system-ui, sans-serif; background: #eef0f3; }
  model-viewer { width: 100%; height: calc(100% - 96px); background: #dfe3e8; }
  #panel { height: 96px; box-sizing: border-box; padding: 8px 14px; display: grid; gap: 4px; }
  #controls { display: flex; gap: 10px; align-items: center; }
  #time { flex: 1; }
  #readout { font-variant-numeric: tabular-nums; }
  .bad { color: #b00; }
</style>
<script>{{MODEL_VIEWER}}</script>
</head>
<body>
<model-viewer id="viewer" camera-controls interaction-prompt="none" disable-tap field-of-view="40deg"
  min-camera-orbit="auto auto 0.2m" max-camera-orbit="auto auto 40m" shadow-intensity="0"
  animation-name="plan" {{CAMERA}}></model-viewer>
<div id="panel">
  <div><b>{{TITLE}}</b> <span id="verdict"></span></div>
  <div id="controls">
    <button id="play" disabled>Play</button>
    <input id="time" type="range" min="0" value="0" step="1" disabled>
  </div>
  <div id="readout">loading…</div>
</div>
<script id="plan-summary" type="application/json">{{SUMMARY}}</script>
<script id="plan-glb" type="application/octet-stream">{{GLB}}</script>
<script>
(() => {
  const summary = JSON.parse(document.getElementById('plan-summary').textContent);
  const text = atob(document.getElementById('plan-glb').textContent.trim());
  const bytes = new Uint8Array(text.length);
  for (let i = 0; i < text.length; i++) bytes[i] = text.charCodeAt(i);
  const viewer = document.getElementById('viewer');
  const play = document.getElementById('play');
  const slider = document.getElementById('time');
  const readout = document.getElementById('readout');
  const states = summary.states;
  const dt = summary.seconds_per_state;
  const last = states.length - 1;
  slider.max = String(last);
  const verdict = document.getElementById('verdict');
  if (summary.feasible === true) verdict.textContent = '— passes the full check';
  if (summary.feasible === false) { verdict.textContent = '— fails the full check'; verdict.className = 'bad'; }
  const mm = v => Number.isFinite(v) ? (v * 1000).toFixed(1) + ' mm' : '—';
  const closest = summary.closest;
  // Text only (names come from the world's files): nothing here is parsed as HTML.
  const line = document.createElement('div');
  const clearance = document.createElement('span');
  const approach = document.createElement('div');
  readout.replaceChildren(line, approach);
  if (closest) approach.textContent = `closest approach ${mm(closest.clearance_m)} at state ${closest.state}` +
    ` (${closest.link} to ${closest.element}), marked red`;
  function show(k) {
    const s = states[k];
    slider.value = String(k);
    clearance.textContent = mm(s.clearance_m);
    clearance.className = s.clearance_m < 0 ? 'bad' : '';
    line.replaceChildren(
      `state ${k} / ${last} · t ${s.t.toFixed(2)} s · articulation ${s.articulation.toFixed(3)}` +
      ` · deviation ${mm(s.translation_deviation_m)}, ${(s.rotation_deviation_rad * 1000).toFixed(1)} mrad` +
      ' · clearance ', clearance);
    document.body.dataset.state = String(k);
  }
  function seek(k) { viewer.pause(); viewer.currentTime = k * dt; show(k); }
  let previous = 0;
  function finish() {
    seek(last);
    play.textContent = 'Play';
    document.body.dataset.ended = 'true';
  }
  function tick() {
    if (!viewer.paused) {
      const t = viewer.currentTime;
      // A slow frame may step past the end and wrap: that is the end too.
      if (t >= summary.duration_s - dt / 2 || t < previous - dt) finish();
      else show(Math.min(last, Math.round(t / dt)));
      previous = t;
    }
    requestAnimationFrame(tick);
  }
  viewer.addEventListener('finished', finish);
  play.addEventListener('click', () => {
    if (viewer.paused) {
      if (Number(slider.value) >= last) viewer.currentTime = 0;
      document.body.dataset.ended = 'false';
      previous = viewer.currentTime;
      viewer.play({ repetitions: 1 });
      play.textContent = 'Pause';
    } else {
      viewer.pause();
      play.textContent = 'Play';
    }
  });
  slider.addEventListener('input', () => { play.textContent = 'Play'; seek(Number(slider.value)); });
  viewer.addEventListener('load', () => {
    seek(0);
    play.disabled = false;
    slider.disabled = false;
    document.body.dataset.ready = 'true';
    requestAnimationFrame(tick);
  });
  viewer.addEventListener('error', e => { readout.textContent = 'the model did not load: ' + (e.detail && e.detail.type); });
  viewer.src = URL.createObjectURL(new Blob([bytes], { type: 'model/gltf-binary' }));
})();
</script>
</body>
</html>
"#;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan_view::{CameraHint, ClosestApproach, PlanSummary, StateInfo};

    #[test]
    fn names_from_files_cannot_become_markup() {
        let hostile = "</script><img src=x onerror=alert(1)>";
        let summary = PlanSummary {
            title: hostile.into(),
            object: "o".into(),
            feasible: Some(true),
            seconds_per_state: 0.02,
            duration_s: 0.0,
            states: vec![StateInfo {
                t: 0.0,
                articulation: 0.0,
                translation_deviation_m: 0.0,
                rotation_deviation_rad: 0.0,
                clearance_m: 0.1,
            }],
            closest: Some(ClosestApproach {
                state: 0,
                clearance_m: 0.1,
                link: hostile.into(),
                element: hostile.into(),
                robot_point: [0.0; 3],
                scene_point: [0.0; 3],
            }),
            camera: CameraHint {
                target: [0.0; 3],
                theta_deg: 0.0,
                phi_deg: 60.0,
                radius_m: 3.0,
            },
        };
        let html = plan_page(b"glTF", &summary).unwrap();
        assert!(!html.contains("<img"), "a name became markup");
        assert_eq!(
            html.matches("</script>").count(),
            html.matches("<script").count()
        );
        assert!(
            !TEMPLATE.contains("innerHTML"),
            "the page writes text, never HTML"
        );
    }
}
