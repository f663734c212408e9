//! The report page in a real headless browser: it loads, shows its tables, and every image
//! decodes (an `<img>` with a broken link or an undecodable file has naturalWidth 0).
//!
//! Uses Debian's `chromium` (or the binary named by `EVENTLAB_CHROMIUM`); when none is
//! installed the test prints why it did not run and passes, so a bare developer machine
//! can run the suite. CI installs chromium, so there it always runs.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn find_chromium() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("EVENTLAB_CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for dir in std::env::split_paths(&path) {
        for name in ["chromium", "chromium-browser"] {
            let candidate = dir.join(name);
            if candidate.is_file() {
                return Some(candidate);
            }
        }
    }
    None
}

/// Marks every image with whether it decoded, once the page has loaded.
const PROBE: &str = "<script>window.addEventListener('load',function(){\
for(const img of document.images){img.setAttribute('data-decoded',(img.complete&&img.naturalWidth>0)?'yes':'no');}\
document.body.setAttribute('data-probe','done');});</script>";

fn dump_dom(chromium: &Path, page: &Path, profile: &Path) -> String {
    let url = format!("file://{}", page.display());
    let mut child = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg("--dump-dom")
        .arg(&url)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cannot start chromium");
    let deadline = Instant::now() + Duration::from_secs(90);
    loop {
        if child.try_wait().expect("wait for chromium").is_some() {
            break;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("chromium did not finish within 90 s");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let out = child.wait_with_output().expect("chromium output");
    assert!(
        out.status.success(),
        "chromium failed ({}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn report_page_loads_with_tables_and_decoded_images() {
    let Some(chromium) = find_chromium() else {
        println!("SKIPPED report_page_loads_with_tables_and_decoded_images: chromium is not installed (apt-get install -y chromium, or set EVENTLAB_CHROMIUM)");
        return;
    };
    let root = tempfile::tempdir().unwrap();
    common::standard_set(root.path());
    let out = tempfile::tempdir().unwrap();
    let report = out.path().join("report");
    let summary = eventlab_report::build_report(root.path(), &report).unwrap();
    let page = std::fs::read_to_string(&summary.index_html).unwrap();
    let n_images = page.matches("<img ").count();
    assert!(
        n_images >= 9,
        "expected the summary, PR, window and match plots, found {n_images} images"
    );
    let probe = report.join("probe.html");
    std::fs::write(&probe, page.replace("</body>", &format!("{PROBE}</body>"))).unwrap();
    let profile = tempfile::tempdir().unwrap();
    let dom = dump_dom(&chromium, &probe, profile.path());

    assert!(
        dom.contains("data-probe=\"done\""),
        "the page's load event never fired:\n{dom}"
    );
    assert!(dom.contains("<h1>eventlab results</h1>"));
    let decoded = dom.matches("data-decoded=\"yes\"").count();
    let broken = dom.matches("data-decoded=\"no\"").count();
    assert_eq!(
        (decoded, broken),
        (n_images, 0),
        "images that did not decode in the browser"
    );
    for table in ["Summary", "Recall vs window", "Timings", "Runs"] {
        assert!(
            dom.contains(&format!("data-table=\"{table}\"")),
            "table {table} missing from the rendered page"
        );
    }
    // The summary table rendered its five group rows (plus the header row).
    let start = dom.find("data-table=\"Summary\"").unwrap();
    let end = start + dom[start..].find("</table>").unwrap();
    assert_eq!(dom[start..end].matches("<tr>").count(), 6);
}
