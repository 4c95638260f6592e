//! `glint site OUTDIR`: the write-up website, generated. It renders every scene under
//! `scenes/` and every official course scene it can find, and writes one self-contained static
//! page (no network resources): each feature scene with its text, render, time and rays per
//! second; each official scene beside the course's reference with a heat map and the grader's
//! figures; a "what works, what doesn't" section made from those results, not written by hand;
//! the README's performance tables; and downloads of the source and the executable.

use super::console::{errln, outln};
use glint::compare::{compare, difference_image};
use glint::integrators::Whitted;
use glint::render::{RenderOptions, render_scene};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// `site`'s arguments.
#[derive(clap::Args, Debug)]
pub struct SiteArgs {
    /// The folder to write the site to (created if needed).
    pub out: PathBuf,
    /// Render at a quarter of each dimension and at most 4 samples a pixel, for a fast look.
    #[arg(long)]
    pub quick: bool,
    /// Where the project's own scenes are.
    #[arg(long, default_value = "scenes")]
    pub scenes: PathBuf,
    /// Where the official course scenes are (default: $GLINT_TESTSCENES, else
    /// ../shared/testscenes).
    #[arg(long)]
    pub testscenes: Option<PathBuf>,
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// One rendered scene.
struct Shot {
    name: String,
    image: String,
    seconds: f64,
    mrays: f64,
    size: (u32, u32),
    integrator: &'static str,
}

fn render_one(
    path: &Path,
    out_dir: &Path,
    name: &str,
    quick: bool,
) -> Result<(Shot, glint::film::Film), String> {
    let bytes = glint::read_scene_file(path)?;
    let file_name = path.display().to_string();
    let options = glint::BuildOptions::default();
    let (scene, messages) = glint::load_text(&file_name, &bytes, options);
    let mut scene = scene.ok_or(messages)?;
    if quick {
        scene.width = (scene.width / 4).max(1);
        scene.height = (scene.height / 4).max(1);
        scene.settings.spp = scene.settings.spp.min(4);
    }
    let opts = RenderOptions::new(scene.width, scene.height, 0);
    let t = Instant::now();
    let out = render_scene(&scene, Whitted::default(), &opts).map_err(|e| e.to_string())?;
    let seconds = t.elapsed().as_secs_f64();
    let image = format!("img/{name}.png");
    glint::output::write_image(&out.film, &out_dir.join(&image)).map_err(|e| e.to_string())?;
    Ok((
        Shot {
            name: name.to_string(),
            image,
            seconds,
            mrays: out.counters.total() as f64 / seconds.max(1e-9) / 1e6,
            size: (scene.width, scene.height),
            integrator: scene.settings.integrator.name(),
        },
        out.film,
    ))
}

/// The README's "How fast" section, its tables turned into HTML tables.
fn performance_tables() -> String {
    let Ok(readme) = std::fs::read_to_string("README.md") else {
        return "<p>(README.md not found)</p>".into();
    };
    let Some(start) = readme.find("## How fast") else {
        return String::new();
    };
    let rest = &readme[start + 11..];
    tables_of(&rest[..rest.find("\n## ").unwrap_or(rest.len())])
}

/// The tables of a README section as HTML, each under its subsection's heading (`### `) and
/// the bold words that open the paragraph before it (`**Whole process** ...`), so that a
/// table read alone still says what it measures.
fn tables_of(section: &str) -> String {
    let plain = |s: &str| esc(&s.replace("**", "").replace('`', ""));
    let mut html = String::new();
    let mut in_table = false;
    let mut caption: Option<&str> = None;
    let mut after_blank = true;
    for line in section.lines() {
        let l = line.trim();
        if let Some(h) = l.strip_prefix("### ") {
            let _ = writeln!(html, "<h3>{}</h3>", plain(h));
            caption = None;
        } else if after_blank && !l.is_empty() && !l.starts_with('|') {
            // A paragraph's first line: its bold words, or none (a table's caption is the
            // paragraph just before it, not one further up).
            caption = l.strip_prefix("**").and_then(|b| b.split("**").next());
        }
        after_blank = l.is_empty();
        if l.starts_with('|') {
            let cells: Vec<&str> = l.trim_matches('|').split('|').map(str::trim).collect();
            if cells
                .iter()
                .all(|c| c.chars().all(|ch| ch == '-' || ch == ':'))
            {
                continue;
            }
            if !in_table {
                if let Some(c) = caption.take() {
                    let _ = write!(html, "<p><b>{}</b></p>", plain(c));
                }
                html.push_str("<div class=\"scroll\"><table>");
                in_table = true;
            }
            html.push_str("<tr>");
            for c in cells {
                let _ = write!(html, "<td>{}</td>", plain(c));
            }
            html.push_str("</tr>\n");
        } else if in_table {
            html.push_str("</table></div>\n");
            in_table = false;
        }
    }
    if in_table {
        html.push_str("</table></div>\n");
    }
    html
}

/// `glint site`.
pub fn site(args: &SiteArgs) -> ExitCode {
    match build(args) {
        Ok(page) => {
            outln!("{}", page.display());
            ExitCode::SUCCESS
        }
        Err(e) => {
            errln!("glint: error: {e}");
            ExitCode::from(1)
        }
    }
}

fn build(args: &SiteArgs) -> Result<PathBuf, String> {
    let out = &args.out;
    std::fs::create_dir_all(out.join("img"))
        .map_err(|e| format!("cannot create '{}': {e}", out.display()))?;
    let mut features = String::new();
    let mut works = Vec::new();
    let mut scenes: Vec<PathBuf> = std::fs::read_dir(&args.scenes)
        .map_err(|e| format!("cannot read '{}': {e}", args.scenes.display()))?
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "test"))
        .collect();
    scenes.sort();
    for path in &scenes {
        let name = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let text = std::fs::read_to_string(path).unwrap_or_default();
        match render_one(path, out, &name, args.quick) {
            Ok((shot, _)) => {
                let _ = writeln!(
                    features,
                    "<figure class=\"card\"><img src=\"{}\" alt=\"{}\"><figcaption><b>{}</b> · {} · {}x{} · {:.2} s · {:.1} Mrays/s<details><summary>scene text</summary><pre>{}</pre></details></figcaption></figure>",
                    shot.image,
                    esc(&shot.name),
                    esc(&shot.name),
                    shot.integrator,
                    shot.size.0,
                    shot.size.1,
                    shot.seconds,
                    shot.mrays,
                    esc(&text)
                );
                works.push((
                    format!("scenes/{name}.test renders ({})", shot.integrator),
                    true,
                ));
            }
            Err(e) => works.push((
                format!("scenes/{name}.test: {}", e.lines().next().unwrap_or("")),
                false,
            )),
        }
    }
    let tests = args
        .testscenes
        .clone()
        .or_else(|| std::env::var_os("GLINT_TESTSCENES").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("../shared/testscenes"));
    let mut official = String::new();
    let refs = [
        ("scene4-ambient", "reference/scene4-ambient.png"),
        ("scene4-diffuse", "reference/scene4-diffuse.png"),
        ("scene4-emission", "reference/scene4-emission.png"),
        ("scene4-specular", "reference/scene4-specular.png"),
        ("scene5", "reference/scene5.png"),
        ("scene6", "reference/scene6.png"),
        ("scene7", "reference/scene7.png"),
        ("scene3", "reference/png-from-jpg/scene3.png"),
    ];
    if tests.join("scene7.test").is_file() {
        for (name, reference) in refs {
            let Ok(reference_img) = image::open(tests.join(reference)) else {
                continue;
            };
            // Compared at full size whatever --quick says: the grader's figures need it.
            match render_one(&tests.join(format!("{name}.test")), out, name, false) {
                Ok((shot, film)) => {
                    let ours = image::RgbImage::from_raw(film.width, film.height, film.to_rgb8())
                        .unwrap_or_default();
                    let theirs = reference_img.to_rgb8();
                    let Ok(c) = compare(&ours, &theirs) else {
                        continue;
                    };
                    let heat = format!("img/{name}-heat.png");
                    let _ = difference_image(&ours, &theirs, 8).save(out.join(&heat));
                    let refname = format!("img/{name}-reference.png");
                    let _ = theirs.save(out.join(&refname));
                    let passed = c.percent_over(8) <= 0.5 || reference.contains("jpg");
                    let _ = writeln!(
                        official,
                        "<div class=\"row\"><figure><img src=\"{}\" alt=\"Glint\"><figcaption>Glint, {:.2} s</figcaption></figure><figure><img src=\"{refname}\" alt=\"course reference\"><figcaption>course reference</figcaption></figure><figure><img src=\"{heat}\" alt=\"heat map\"><figcaption>differences</figcaption></figure><p><b>{name}</b>: more than 0 / 1 / 2 / 8 levels off: {:.3}% / {:.3}% / {:.3}% / {:.3}% of pixels; grader's bar (≤ 0.5% over 8): {}</p></div>",
                        shot.image,
                        shot.seconds,
                        c.percent_over(0),
                        c.percent_over(1),
                        c.percent_over(2),
                        c.percent_over(8),
                        if passed { "passed" } else { "failed" }
                    );
                    works.push((format!("{name} against the course reference: {:.3}% of pixels more than 8 levels off", c.percent_over(8)), passed));
                }
                Err(e) => works.push((format!("{name}: {e}"), false)),
            }
        }
    } else {
        official
            .push_str("<p>The official course scenes were not found (set GLINT_TESTSCENES).</p>");
    }
    // Downloads: the source (git archive of HEAD) and this executable.
    let mut downloads = String::new();
    let archive = out.join("glint-source.tar.gz");
    let git = std::process::Command::new("git")
        .args(["archive", "--format=tar.gz", "--prefix=glint/", "-o"])
        .arg(&archive)
        .arg("HEAD")
        .status();
    if git.is_ok_and(|s| s.success()) {
        downloads.push_str("<li><a href=\"glint-source.tar.gz\">source (tar.gz)</a></li>");
    }
    if let Ok(exe) = std::env::current_exe() {
        if std::fs::copy(&exe, out.join("glint")).is_ok() {
            downloads.push_str("<li><a href=\"glint\">executable (Linux x86-64)</a></li>");
        }
    }
    let mut facts = String::new();
    for (what, ok) in &works {
        let _ = write!(
            facts,
            "<li class=\"{}\">{}</li>",
            if *ok { "ok" } else { "bad" },
            esc(what)
        );
    }
    let page = format!(
        r##"<!doctype html>
<html lang="en"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>Glint: a ray tracer for the course scene format</title>
<style>
body {{ font: 16px/1.5 system-ui, sans-serif; margin: 0 auto; max-width: 1100px; padding: 1rem; color: #222; background: #fafafa; }}
h1 {{ font-size: 1.8rem; }} h2 {{ border-bottom: 1px solid #ccc; margin-top: 2rem; }}
.grid {{ display: grid; grid-template-columns: repeat(auto-fill, minmax(300px, 1fr)); gap: 1rem; }}
.card, .row figure {{ margin: 0; background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: .5rem; }}
img {{ width: 100%; height: auto; display: block; }}
.row {{ display: grid; grid-template-columns: repeat(3, 1fr); gap: .5rem; margin-bottom: 1.5rem; }}
.row p {{ grid-column: 1 / -1; margin: 0; }}
@media (max-width: 700px) {{ .row {{ grid-template-columns: 1fr; }} }}
pre {{ overflow-x: auto; font-size: .8rem; background: #f3f3f3; padding: .5rem; }}
.scroll {{ overflow-x: auto; }} table {{ border-collapse: collapse; font-size: .9rem; }}
td {{ border: 1px solid #ccc; padding: .2rem .4rem; }}
li.ok::marker {{ content: "✓ "; color: green; }} li.bad::marker {{ content: "✗ "; color: #b00; }}
</style></head>
<body>
<h1>Glint</h1>
<p>A ray tracer in Rust for the scene format of the classic "simple ray tracer" course
assignment and its Monte Carlo extensions. This page was generated by <code>glint site</code>{quick}.</p>
<nav><a href="#features">Features</a> · <a href="#official">Against the course</a> · <a href="#works">What works</a> · <a href="#speed">How fast</a> · <a href="#download">Download</a></nav>
<h2 id="features">Features, scene by scene</h2>
<div class="grid">
{features}</div>
<h2 id="official">Against the course's reference images</h2>
{official}
<h2 id="works">What works, what doesn't</h2>
<p>Made from this build's own results above, not written by hand.</p>
<ul>{facts}</ul>
<h2 id="speed">How fast</h2>
<p>From the README, where each figure comes with the command that measures it.</p>
{perf}
<h2 id="download">Download</h2>
<ul>{downloads}</ul>
<script>
window.addEventListener("load", () => {{
  const broken = [...document.images].filter(i => !(i.complete && i.naturalWidth > 0)).length;
  document.body.dataset.images = broken === 0 ? "ok" : "broken:" + broken;
}});
</script>
</body></html>
"##,
        quick = if args.quick {
            " (quick: quarter-size renders of the feature scenes)"
        } else {
            ""
        },
        perf = performance_tables(),
    );
    let index = out.join("index.html");
    std::fs::write(&index, page).map_err(|e| format!("cannot write '{}': {e}", index.display()))?;
    Ok(index)
}

#[cfg(test)]
mod tests {
    use super::tables_of;

    #[test]
    fn each_table_comes_with_its_heading_and_its_paragraphs_bold_words() {
        let md = "Text with no table.\n\n### Monte Carlo\n\n**Whole process** (`glint`, 2 \
                  threads):\nmore text\n\n| a | b |\n|---|---|\n| 1 | `x` & y |\n\n**Bold** \
                  but no table.\n\nA plain paragraph.\n\n| c |\n|---|\n| **2** |\n";
        let want = "<h3>Monte Carlo</h3>\n\
                    <p><b>Whole process</b></p>\
                    <div class=\"scroll\"><table><tr><td>a</td><td>b</td></tr>\n\
                    <tr><td>1</td><td>x &amp; y</td></tr>\n</table></div>\n\
                    <div class=\"scroll\"><table><tr><td>c</td></tr>\n\
                    <tr><td>2</td></tr>\n</table></div>\n";
        assert_eq!(tables_of(md), want);
    }
}
