//! The write-up website (`glint site`), checked in a real browser: headless Chromium loads the
//! generated page, every image on it loads (the page's own script reports broken ones), every
//! internal link resolves, and screenshots of the top at laptop and phone widths are kept in
//! `target/site/` as build artifacts. Skipped loudly without Chromium; required where the
//! course scenes are (`.ci/run` installs it).

mod common;

use std::path::Path;
use std::process::Command;

fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

fn headless(browser: &str, profile: &Path) -> Command {
    let mut c = Command::new(browser);
    c.args([
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--virtual-time-budget=5000",
    ])
    .arg(format!("--user-data-dir={}", profile.display()));
    c
}

#[test]
fn the_site_loads_in_a_browser_with_every_image_and_link() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = root.join("target/site");
    let _ = std::fs::remove_dir_all(&out);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_glint"));
    cmd.current_dir(root)
        .args(["site"])
        .arg(&out)
        .arg("--quick");
    if let Some(dir) = common::testscenes() {
        cmd.arg("--testscenes").arg(dir);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(out.join("index.html")).unwrap();
    // Self-contained: no resource from the network.
    assert!(
        !html.contains("http://") && !html.contains("https://"),
        "an external resource"
    );
    // Every internal link and image resolves to a file of the site.
    let mut refs = 0;
    for attr in ["src=\"", "href=\""] {
        for part in html.split(attr).skip(1) {
            let target = &part[..part.find('"').unwrap()];
            if let Some(anchor) = target.strip_prefix('#') {
                assert!(
                    html.contains(&format!("id=\"{anchor}\"")),
                    "no anchor #{anchor}"
                );
            } else {
                assert!(out.join(target).is_file(), "{target} does not exist");
            }
            refs += 1;
        }
    }
    assert!(refs > 20, "{refs} links and images");
    assert!(
        html.contains("glint-source.tar.gz") && html.contains("href=\"glint\""),
        "downloads"
    );
    if common::testscenes().is_some() {
        assert!(
            html.contains("scene7</b>: more than 0 / 1 / 2 / 8 levels off"),
            "the course comparison"
        );
        assert!(html.contains("grader's bar"));
    }
    let Some(browser) = chromium() else {
        assert!(
            !common::required("GLINT_REQUIRE_TESTSCENES"),
            "Chromium is required here (apt-get install chromium)"
        );
        common::skipped("Chromium is not installed; the site was not checked in a browser");
        return;
    };
    let page = format!("file://{}", out.join("index.html").display());
    let dom = headless(browser, &out.join("profile-dom"))
        .arg("--dump-dom")
        .arg(&page)
        .output()
        .unwrap();
    let dom = String::from_utf8_lossy(&dom.stdout);
    assert!(
        dom.contains("<body data-images=\"ok\">"),
        "broken images: {}",
        &dom[..dom.len().min(300)]
    );
    for (name, size) in [("laptop", "1280,900"), ("phone", "390,844")] {
        let shot = out.join(format!("screenshot-{name}.png"));
        let o = headless(browser, &out.join(format!("profile-{name}")))
            .arg(format!("--window-size={size}"))
            .arg(format!("--screenshot={}", shot.display()))
            .arg(&page)
            .output()
            .unwrap();
        assert!(
            shot.is_file(),
            "no screenshot: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let img = image::open(&shot).unwrap().to_rgb8();
        let w = size.split(',').next().unwrap().parse::<u32>().unwrap();
        assert_eq!(img.width(), w);
        // The page is drawn: the top is not one flat colour.
        let first = *img.get_pixel(0, 0);
        assert!(img.pixels().any(|p| *p != first), "a blank screenshot");
    }
}
