//! The HTML report in a real browser: `bifurcar reproduce --quick` writes `index.html`, and
//! headless Chromium renders it. Checked: every image loaded and every inline SVG figure laid
//! out (in a harness page that loads the report in a frame), no console message, and a
//! screenshot that is not blank. The same checks are first shown to fail on a broken page.
//!
//! Without a browser (`chromium`, `chromium-browser` or `google-chrome` on the PATH, or the
//! program named by `BIFURCAR_BROWSER`) the test prints why and passes, unless
//! `BIFURCAR_REQUIRE_BROWSER=1` or `CI` is set (as `.ci/run` does): then it fails.

use std::path::{Path, PathBuf};
use std::process::Command;

mod common;

use common::temp_dir;

/// The browser to use, or `None` (after saying why) when the test may skip.
fn browser() -> Option<PathBuf> {
    let named = std::env::var_os("BIFURCAR_BROWSER").map(PathBuf::from);
    let found = named.or_else(|| {
        let path = std::env::var_os("PATH")?;
        ["chromium", "chromium-browser", "google-chrome"]
            .iter()
            .flat_map(|b| std::env::split_paths(&path).map(move |d| d.join(b)))
            .find(|p| p.is_file())
    });
    let required = std::env::var("BIFURCAR_REQUIRE_BROWSER").is_ok_and(|v| v == "1")
        || std::env::var_os("CI").is_some();
    match found {
        Some(b) => Some(b),
        None if required => panic!(
            "no browser found (chromium, chromium-browser, google-chrome or BIFURCAR_BROWSER) \
             and BIFURCAR_REQUIRE_BROWSER=1 or CI is set: install chromium"
        ),
        None => {
            eprintln!(
                "SKIPPED: report_browser: no headless browser found (install Debian's chromium, \
                 or set BIFURCAR_BROWSER); set BIFURCAR_REQUIRE_BROWSER=1 to make this a failure"
            );
            None
        }
    }
}

/// Runs the browser headless on `url` with `args`; returns (stdout, stderr).
fn headless(browser: &Path, profile: &Path, args: &[&str], url: &str) -> (String, String) {
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--no-first-run",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .output()
        .expect("the browser starts");
    (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// What the harness page measured in the frame.
#[derive(Debug)]
struct Loaded {
    images: u64,
    broken: Vec<String>,
    svgs: u64,
    empty_svgs: u64,
}

/// Loads `page` (in `dir`) in a frame of a harness page and reads what it measured: the
/// images and whether each loaded, the inline SVG figures and how many have no size.
fn load_in_frame(browser: &Path, dir: &Path, page: &str) -> Loaded {
    let harness = dir.join("harness.html");
    std::fs::write(
        &harness,
        format!(
            r#"<!DOCTYPE html><html><body><pre id="result">pending</pre>
<iframe id="frame" src="{page}" width="1400" height="900"></iframe>
<script>
document.getElementById("frame").addEventListener("load", function () {{
  var d = this.contentDocument;
  var images = Array.prototype.slice.call(d.images);
  var svgs = Array.prototype.slice.call(d.querySelectorAll(".figure > svg"));
  document.getElementById("result").textContent = "RESULT " + JSON.stringify({{
    images: images.length,
    broken: images.filter(function (i) {{ return !i.complete || i.naturalWidth === 0; }})
      .map(function (i) {{ return i.getAttribute("src"); }}),
    svgs: svgs.length,
    empty_svgs: svgs.filter(function (s) {{
      var r = s.getBoundingClientRect(); return r.width < 100 || r.height < 100; }}).length
  }});
}});
</script></body></html>"#
        ),
    )
    .unwrap();
    let (dom, stderr) = headless(
        browser,
        &dir.join("profile-frame"),
        &[
            "--allow-file-access-from-files",
            "--virtual-time-budget=20000",
            "--dump-dom",
        ],
        &format!("file://{}", harness.display()),
    );
    let json = dom
        .split("RESULT ")
        .nth(1)
        .and_then(|rest| rest.split("</pre>").next())
        .unwrap_or_else(|| panic!("the harness did not report; DOM: {dom}\nstderr: {stderr}"));
    let v: serde_json::Value = serde_json::from_str(json).expect("the harness's JSON");
    Loaded {
        images: v["images"].as_u64().unwrap(),
        broken: v["broken"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap_or("").to_owned())
            .collect(),
        svgs: v["svgs"].as_u64().unwrap(),
        empty_svgs: v["empty_svgs"].as_u64().unwrap(),
    }
}

/// Renders `page` into a screenshot; returns the console messages and the share of pixels
/// that are not white.
fn screenshot(browser: &Path, dir: &Path, page: &str) -> (Vec<String>, f64) {
    let shot = dir.join(format!("{page}.png"));
    let (_, stderr) = headless(
        browser,
        &dir.join(format!("profile-{page}")),
        &[
            "--enable-logging=stderr",
            "--v=0",
            "--window-size=1400,1800",
            "--virtual-time-budget=20000",
            &format!("--screenshot={}", shot.display()),
        ],
        &format!("file://{}", dir.join(page).display()),
    );
    let console: Vec<String> = stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE"))
        .map(str::to_owned)
        .collect();
    let file = std::fs::File::open(&shot)
        .unwrap_or_else(|e| panic!("no screenshot {}: {e}\n{stderr}", shot.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels = &buf[..info.buffer_size()];
    let total = pixels.len() / channels;
    let ink = pixels
        .chunks(channels)
        .filter(|p| p.iter().take(3).any(|&c| c < 200))
        .count();
    (console, ink as f64 / total as f64)
}

#[test]
fn the_html_report_renders_in_a_headless_browser() {
    let Some(browser) = browser() else {
        return;
    };
    let dir = temp_dir("run");

    // The checks catch a broken page: a missing image, a console error, nothing drawn.
    std::fs::write(
        dir.join("broken.html"),
        "<!DOCTYPE html><html><body><img src=\"missing.png\">\
         <script>console.error(\"broken on purpose\")</script></body></html>",
    )
    .unwrap();
    let loaded = load_in_frame(&browser, &dir, "broken.html");
    assert_eq!(loaded.broken, ["missing.png"], "{loaded:?}");
    let (console, ink) = screenshot(&browser, &dir, "broken.html");
    assert!(
        console.iter().any(|l| l.contains("broken on purpose")),
        "{console:?}"
    );
    assert!(ink < 0.001, "the broken page has ink {ink}");

    let out = Command::new(env!("CARGO_BIN_EXE_bifurcar"))
        .args(["reproduce", "--quick", "--out-dir"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let page = std::fs::read_to_string(dir.join("index.html")).unwrap();
    let report = std::fs::read_to_string(dir.join("REPORT.md")).unwrap();
    // Every SVG figure the report shows is inline, the others stay images.
    let shown: Vec<&str> = report.lines().filter(|l| l.starts_with("![")).collect();
    let inline = shown.iter().filter(|l| l.ends_with(".svg)")).count();
    assert!(inline >= 16, "{shown:?}");
    assert!(
        page.contains(" LP1: sigma = -58.740"),
        "no tooltip on the limit point of fig. 4.3"
    );

    let loaded = load_in_frame(&browser, &dir, "index.html");
    assert!(loaded.broken.is_empty(), "images not loaded: {loaded:?}");
    assert_eq!(loaded.images as usize, shown.len() - inline, "{loaded:?}");
    assert_eq!(loaded.svgs as usize, inline, "{loaded:?}");
    assert_eq!(loaded.empty_svgs, 0, "{loaded:?}");
    let (console, ink) = screenshot(&browser, &dir, "index.html");
    assert!(console.is_empty(), "console messages: {console:?}");
    assert!(ink > 0.01, "the screenshot is blank (ink {ink})");
    let _ = std::fs::remove_dir_all(&dir);
}
