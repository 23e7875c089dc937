//! The page `egc simulate --html` writes, opened in headless Chromium: its script runs,
//! `#t=` sets the time, and it draws the robot. Without Chromium the test says that it
//! skipped and passes.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use assert_cmd::cargo::CommandCargoExt;

/// The first of the usual names of a Chromium binary found on the PATH.
fn chromium() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .flat_map(|name| std::env::split_paths(&path).map(move |dir| dir.join(name)))
        .find(|p| p.is_file())
}

/// Run headless Chromium on `url` with `args` in a profile of its own; its stdout.
/// A browser that hangs is killed after a minute.
fn headless(browser: &Path, profile: &Path, args: &[String], url: &str) -> Vec<u8> {
    std::fs::create_dir_all(profile).expect("the profile directory can be made");
    let dump = profile.join("stdout");
    let mut child = Command::new(browser)
        .args([
            "--headless",
            // Tests run as root in CI, where Chromium's sandbox refuses to start.
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--no-first-run",
            "--window-size=1000,1100",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .stdin(Stdio::null())
        // To a file, not a pipe: a page's DOM is larger than a pipe holds, and Chromium
        // would block on it while this waits for Chromium.
        .stdout(std::fs::File::create(&dump).expect("the dump file can be made"))
        .stderr(Stdio::null())
        .spawn()
        .expect("Chromium starts");
    let started = Instant::now();
    loop {
        if child
            .try_wait()
            .expect("Chromium can be waited for")
            .is_some()
        {
            break;
        }
        if started.elapsed() > Duration::from_secs(60) {
            child.kill().ok();
            panic!("headless Chromium did not finish within a minute");
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let status = child.wait().expect("Chromium can be waited for");
    assert!(status.success(), "Chromium failed: {status:?}");
    std::fs::read(&dump).expect("Chromium's output")
}

fn screenshot(browser: &Path, dir: &Path, name: &str, url: &str) -> Vec<u8> {
    let png = dir.join(format!("{name}.png"));
    headless(
        browser,
        &dir.join(format!("profile-{name}")),
        &[format!("--screenshot={}", png.display())],
        url,
    );
    let bytes = std::fs::read(&png).expect("Chromium wrote the screenshot");
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{name} is a PNG");
    bytes
}

#[test]
fn the_page_plays_in_a_browser_and_opens_at_the_given_time() {
    let Some(browser) = chromium() else {
        eprintln!(
            "SKIPPED: no Chromium (chromium, chromium-browser or google-chrome) on the PATH; \
             the motion page was not opened in a browser"
        );
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let page = tmp.path().join("motion.html");
    let o = Command::cargo_bin("egc")
        .unwrap()
        .args(["simulate", "examples/hop.learned.egraph", "--html"])
        .arg(&page)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let url = format!("file://{}", page.display());

    // The script ran to the end and `#t=1.25` set the time and paused there.
    let dom = headless(
        &browser,
        &tmp.path().join("profile-dom"),
        &["--dump-dom".into()],
        &format!("{url}#t=1.25"),
    );
    let dom = String::from_utf8_lossy(&dom);
    assert!(dom.contains(r#"data-time="1.250""#), "{dom}");
    assert!(dom.contains(r#"<output id="time">1.250 s</output>"#));
    assert!(
        dom.contains(r#"<button id="play" type="button">Play</button>"#),
        "paused"
    );
    assert!(
        dom.contains("u1 -&gt; J1 (hip)"),
        "the legend names the ports"
    );

    // Drawn: far more to a screenshot than to an empty page of the same size, and the
    // robot in another pose at another time.
    let blank = tmp.path().join("blank.html");
    std::fs::write(&blank, "<!doctype html><title>blank</title>").unwrap();
    let empty = screenshot(
        &browser,
        tmp.path(),
        "blank",
        &format!("file://{}", blank.display()),
    );
    let at_1_25 = screenshot(&browser, tmp.path(), "t1.25", &format!("{url}#t=1.25"));
    let at_0_2 = screenshot(&browser, tmp.path(), "t0.2", &format!("{url}#t=0.2"));
    assert!(
        at_1_25.len() > 5 * empty.len() && at_0_2.len() > 5 * empty.len(),
        "screenshots of {} and {} bytes against an empty page's {}",
        at_1_25.len(),
        at_0_2.len(),
        empty.len()
    );
    assert_ne!(at_1_25, at_0_2, "another time, another picture");
}

/// Put before the page's own script: every text and path point the page draws on a
/// canvas is checked against that canvas (through the context's transform; a text by
/// its measured width and alignment), and what falls outside is listed in
/// `<pre id="outside">`, which the DOM dump then shows.
const CANVAS_WATCH: &str = r#"<script>
(() => {
  const out = [];
  const note = (ctx, what, x, y) => {
    const p = ctx.getTransform().transformPoint(new DOMPoint(x, y));
    const c = ctx.canvas;
    if (!(p.x >= -0.5 && p.x <= c.width + 0.5 && p.y >= -0.5 && p.y <= c.height + 0.5)) {
      out.push(c.id + ": " + what + " at " + p.x.toFixed(1) + "," + p.y.toFixed(1));
    }
  };
  const P = CanvasRenderingContext2D.prototype;
  const fillText = P.fillText;
  P.fillText = function (text, x, y) {
    const w = this.measureText(text).width;
    const a = this.textAlign;
    const lo = a === "center" ? x - w / 2 : (a === "right" || a === "end") ? x - w : x;
    note(this, "text `" + text + "`", lo, y);
    note(this, "text `" + text + "`", lo + w, y);
    return fillText.apply(this, arguments);
  };
  for (const name of ["moveTo", "lineTo"]) {
    const f = P[name];
    P[name] = function (x, y) { note(this, name, x, y); return f.apply(this, arguments); };
  }
  const publish = () => {
    let el = document.getElementById("outside");
    if (!el) { el = document.createElement("pre"); el.id = "outside"; document.body.appendChild(el); }
    el.textContent = out.length + " outside\n" + out.slice(0, 10).join("\n");
  };
  window.addEventListener("load", () => setTimeout(publish, 0));
})();
</script>"#;

/// The player of a hopper on the trampoline, a floor robot, a fixed arm and a 3-D URDF
/// tree, opened at three times: no text or line of either canvas leaves it.
#[test]
fn the_player_draws_inside_its_canvases_for_any_robot() {
    let Some(browser) = chromium() else {
        eprintln!(
            "SKIPPED: no Chromium (chromium, chromium-browser or google-chrome) on the PATH; \
             the players were not opened in a browser"
        );
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let files = [
        "examples/thesis/hop.egraph",
        "examples/robots/monopod.egraph",
        "tests/robots/arm.egraph",
        "tests/robots/tree.egraph",
    ];
    for (k, file) in files.iter().enumerate() {
        let page = tmp.path().join(format!("motion-{k}.html"));
        let o = Command::cargo_bin("egc")
            .unwrap()
            .args(["simulate", file, "--html"])
            .arg(&page)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "{file}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let html = std::fs::read_to_string(&page).unwrap();
        assert!(html.contains("<head>"));
        std::fs::write(
            &page,
            html.replacen("<head>", &format!("<head>\n{CANVAS_WATCH}"), 1),
        )
        .unwrap();
        let url = format!("file://{}", page.display());
        for t in ["0", "0.3", "0.9"] {
            let dom = headless(
                &browser,
                &tmp.path().join(format!("profile-{k}-{t}")),
                &["--dump-dom".into()],
                &format!("{url}#t={t}"),
            );
            let dom = String::from_utf8_lossy(&dom);
            assert!(
                dom.contains(r#"<pre id="outside">0 outside"#),
                "{file} at {t} s: {}",
                dom.split(r#"<pre id="outside">"#)
                    .nth(1)
                    .unwrap_or("no report: the page did not load")
            );
        }
    }
}
