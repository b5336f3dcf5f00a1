//! The run's contact sheet, `episodes.html`: a static page (no server, no external script or
//! style) with one row per episode — its picture as a thumbnail linking to the full picture, its
//! video when one was written, key, category, success, SPL, steps and distance to goal — sortable
//! by clicking a column header (a few lines of inline script).

use super::file_stem;
use crate::results::EpisodeResult;
use crate::EvalError;
use std::fmt::Write;
use std::path::Path;

/// The contact sheet's file name in a run folder.
pub const SHEET: &str = "episodes.html";

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Writes `out/episodes.html` for `results` (their media files in `out/episodes/` as the run wrote
/// them; links only to files that exist). Returns whether any episode has a picture or a video.
pub fn write_sheet(out: &Path, results: &[EpisodeResult]) -> Result<bool, EvalError> {
    let mut rows = String::new();
    let mut any = false;
    for r in results {
        let stem = file_stem(&r.key);
        let (png, gif) = (format!("episodes/{stem}.png"), format!("episodes/{stem}.gif"));
        let (has_png, has_gif) = (out.join(&png).is_file(), out.join(&gif).is_file());
        any |= has_png || has_gif;
        let thumb = if has_png {
            format!("<a href=\"{png}\"><img src=\"{png}\" width=\"240\" loading=\"lazy\" alt=\"{}\"></a>", esc(&r.key))
        } else {
            "-".into()
        };
        let video = if has_gif { format!("<a href=\"{gif}\">video</a>") } else { "-".into() };
        let success = match (r.success, &r.error) {
            (_, Some(_)) => "error",
            (Some(true), _) => "yes",
            _ => "no",
        };
        let num = |v: Option<f64>| v.map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
        let _ = writeln!(
            rows,
            "<tr><td>{thumb}</td><td>{video}</td><td>{}</td><td>{}</td><td>{success}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&r.key),
            esc(&r.category),
            num(r.spl),
            r.steps,
            num(r.distance_to_goal),
        );
    }
    let policy = results.first().map(|r| r.policy.as_str()).unwrap_or("");
    let page = format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>modnav episodes: {policy}</title>
<style>body{{font-family:sans-serif}} table{{border-collapse:collapse}} td,th{{border:1px solid #ccc;padding:4px}} th{{cursor:pointer;background:#eee}}</style>
</head><body>
<h1>Episodes ({n}, policy {policy})</h1>
<p>Click a column header to sort. Pictures: top-down in the world frame (north up) with a legend; videos: one frame per observation.</p>
<table id="t"><thead><tr><th>picture</th><th>video</th><th>episode</th><th>category</th><th>success</th><th>SPL</th><th>steps</th><th>DTG (m)</th></tr></thead>
<tbody>
{rows}</tbody></table>
<script>
document.querySelectorAll('#t th').forEach(function (th, i) {{
  th.addEventListener('click', function () {{
    var body = document.querySelector('#t tbody');
    var rows = Array.prototype.slice.call(body.rows);
    var asc = th.dataset.asc !== '1'; th.dataset.asc = asc ? '1' : '0';
    rows.sort(function (a, b) {{
      var x = a.cells[i].textContent, y = b.cells[i].textContent;
      var nx = parseFloat(x), ny = parseFloat(y);
      var c = (!isNaN(nx) && !isNaN(ny)) ? nx - ny : x.localeCompare(y);
      return asc ? c : -c;
    }});
    rows.forEach(function (r) {{ body.appendChild(r); }});
  }});
}});
</script>
</body></html>
"#,
        policy = esc(policy),
        n = results.len(),
    );
    modnav_core::write_atomic(&out.join(SHEET), page.as_bytes())?;
    Ok(any)
}
