//! fetch() against real HTTP servers on 127.0.0.1 serving the real sample recordings.

mod common;

use std::time::Duration;

use common::{md5_hex, sample, sha256_hex, Behaviour, Server};
use eventlab_download::{fetch, part_path, DownloadError, FetchOptions, FileSpec, Progress};

const AEDAT: &str = "aedat4/davis346.aedat4";
const EVENTS_TXT: &str = "ecd_slider_depth/events.txt";

fn opts() -> FetchOptions {
    FetchOptions {
        retries: 3,
        backoff_initial: Duration::from_millis(5),
        backoff_max: Duration::from_millis(20),
        connect_timeout: Duration::from_secs(5),
        read_timeout: Duration::from_secs(10),
        zenodo_api_base: "http://127.0.0.1:9/api".into(),
        zenodo_token: None,
        progress: Progress::Off,
        ..FetchOptions::default()
    }
}

fn spec(url: String, body: &[u8]) -> FileSpec {
    FileSpec {
        url,
        size: Some(body.len() as u64),
        sha256: Some(sha256_hex(body)),
        md5: Some(md5_hex(body)),
    }
}

#[test]
fn normal_download_is_verified_and_renamed() {
    let body = sample(AEDAT);
    let server = Server::start().unwrap();
    server.route("/f.aedat4", body.clone(), Behaviour::Normal);
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("sub/f.aedat4");
    let r = fetch(&spec(server.url("/f.aedat4"), &body), &dest, &opts()).unwrap();
    assert_eq!(std::fs::read(&dest).unwrap(), body);
    assert_eq!(r.bytes, body.len() as u64);
    assert_eq!(r.downloaded, body.len() as u64);
    assert_eq!(r.sha256, sha256_hex(&body));
    assert_eq!(
        (r.attempts, r.resumed, r.already_present),
        (1, false, false)
    );
    assert!(!part_path(&dest).exists());
    let seen = server.seen();
    assert_eq!(seen.len(), 1);
    assert!(seen[0].range.is_none());
    assert!(seen[0]
        .user_agent
        .as_deref()
        .unwrap_or("")
        .starts_with("eventlab/"));

    // A second fetch finds the verified file and transfers nothing.
    let again = fetch(&spec(server.url("/f.aedat4"), &body), &dest, &opts()).unwrap();
    assert!(again.already_present);
    assert_eq!(again.downloaded, 0);
    assert_eq!(server.seen().len(), 1);
}

#[test]
fn partial_file_is_resumed_with_range() {
    let body = sample(EVENTS_TXT);
    let server = Server::start().unwrap();
    server.route("/events.txt", body.clone(), Behaviour::Normal);
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("events.txt");
    let cut = body.len() / 3;
    std::fs::write(part_path(&dest), &body[..cut]).unwrap();
    let r = fetch(&spec(server.url("/events.txt"), &body), &dest, &opts()).unwrap();
    assert_eq!(std::fs::read(&dest).unwrap(), body);
    assert!(r.resumed);
    assert_eq!(r.downloaded, (body.len() - cut) as u64);
    // One attempt: the digest over the kept prefix plus the new bytes verified at once.
    assert_eq!(
        (r.attempts, r.sha256.as_str()),
        (1, sha256_hex(&body).as_str())
    );
    assert_eq!(
        server.seen()[0].range.as_deref(),
        Some(format!("bytes={cut}-").as_str())
    );
}

#[test]
fn dropped_connection_is_retried_and_resumed() {
    let body = sample(AEDAT);
    let server = Server::start().unwrap();
    let after = 100_000;
    server.route("/f", body.clone(), Behaviour::DropAfter { after, times: 1 });
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("f.aedat4");
    let r = fetch(&spec(server.url("/f"), &body), &dest, &opts()).unwrap();
    assert_eq!(std::fs::read(&dest).unwrap(), body);
    assert_eq!(r.attempts, 2);
    assert!(r.resumed, "the second attempt continued the partial file");
    let seen = server.seen();
    assert_eq!(seen.len(), 2);
    assert_eq!(seen[0].range, None);
    // The second request continues where the first one broke off.
    assert_eq!(
        seen[1].range.as_deref(),
        Some(format!("bytes={after}-").as_str())
    );
}

#[test]
fn server_that_ignores_range_restarts_the_file() {
    let body = sample(EVENTS_TXT);
    let server = Server::start().unwrap();
    server.route("/e", body.clone(), Behaviour::IgnoreRange);
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("events.txt");
    // A partial file with wrong bytes: appending the 200 body to it would corrupt the file.
    std::fs::write(part_path(&dest), vec![b'#'; 5000]).unwrap();
    let r = fetch(&spec(server.url("/e"), &body), &dest, &opts()).unwrap();
    assert_eq!(std::fs::read(&dest).unwrap(), body);
    assert!(!r.resumed);
    assert_eq!((r.attempts, r.md5.as_str()), (1, md5_hex(&body).as_str()));
    assert_eq!(server.seen()[0].range.as_deref(), Some("bytes=5000-"));
}

#[test]
fn checksum_mismatch_leaves_nothing_under_the_final_name() {
    let body = sample(EVENTS_TXT);
    let server = Server::start().unwrap();
    server.route("/e", body.clone(), Behaviour::Normal);
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("events.txt");
    let mut bad = spec(server.url("/e"), &body);
    bad.sha256 = Some("0".repeat(64));
    let err = fetch(&bad, &dest, &opts()).unwrap_err();
    match &err {
        DownloadError::ChecksumMismatch {
            algorithm, actual, ..
        } => {
            assert_eq!(*algorithm, "sha256");
            assert_eq!(actual, &sha256_hex(&body));
        }
        other => panic!("expected a checksum mismatch, got {other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains(&server.url("/e")) && text.contains(&dest.display().to_string()),
        "{text}"
    );
    assert!(!dest.exists());
    assert!(!part_path(&dest).exists());

    // MD5 is checked too, and a wrong size is named as such.
    let mut bad_md5 = spec(server.url("/e"), &body);
    bad_md5.md5 = Some("f".repeat(32));
    assert!(matches!(
        fetch(&bad_md5, &dest, &opts()),
        Err(DownloadError::ChecksumMismatch {
            algorithm: "md5",
            ..
        })
    ));
    let mut bad_size = spec(server.url("/e"), &body);
    bad_size.size = Some(body.len() as u64 + 10);
    bad_size.sha256 = None;
    bad_size.md5 = None;
    let err = fetch(&bad_size, &dest, &opts()).unwrap_err();
    assert!(matches!(err, DownloadError::SizeMismatch { .. }), "{err}");
    assert!(!dest.exists());
}

#[test]
fn existing_file_with_wrong_checksum_is_left_untouched() {
    let body = sample(EVENTS_TXT);
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("events.txt");
    std::fs::write(&dest, b"not the file").unwrap();
    let err = fetch(&spec("http://127.0.0.1:9/e".into(), &body), &dest, &opts()).unwrap_err();
    assert!(
        matches!(err, DownloadError::ExistingMismatch { .. }),
        "{err}"
    );
    assert!(err.to_string().contains("Delete it"), "{err}");
    assert_eq!(std::fs::read(&dest).unwrap(), b"not the file");
}

#[test]
fn server_errors_are_retried_and_404_is_not() {
    let body = sample(EVENTS_TXT);
    let server = Server::start().unwrap();
    server.route(
        "/e",
        body.clone(),
        Behaviour::FailWith {
            status: 503,
            times: 2,
        },
    );
    let dir = tempfile::tempdir().unwrap();
    let r = fetch(
        &spec(server.url("/e"), &body),
        &dir.path().join("a"),
        &opts(),
    )
    .unwrap();
    assert_eq!(r.attempts, 3);

    let err = fetch(
        &spec(server.url("/missing"), &body),
        &dir.path().join("b"),
        &opts(),
    )
    .unwrap_err();
    match &err {
        DownloadError::Status { status: 404, .. } => {}
        other => panic!("expected HTTP 404, got {other}"),
    }
    assert!(err.to_string().contains("may have moved"), "{err}");
    assert_eq!(
        server
            .seen()
            .iter()
            .filter(|s| s.path == "/missing")
            .count(),
        1
    );
}

#[test]
fn no_network_names_the_url_and_where_to_put_the_file() {
    // A port nobody listens on: connection refused, as on a machine without network.
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let url = format!("http://127.0.0.1:{port}/data/file.hdf5");
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("file.hdf5");
    let mut o = opts();
    o.retries = 2;
    let err = fetch(
        &FileSpec {
            url: url.clone(),
            ..Default::default()
        },
        &dest,
        &o,
    )
    .unwrap_err();
    match &err {
        DownloadError::Network { attempts, .. } => assert_eq!(*attempts, 3),
        other => panic!("expected a network error, got {other}"),
    }
    let text = err.to_string();
    assert!(text.contains(&url), "{text}");
    assert!(
        text.contains(&format!("place it at {}", dest.display())),
        "{text}"
    );
    assert!(!dest.exists());
}

#[test]
fn unwritable_destination_gives_a_clear_message() {
    use std::os::unix::fs::PermissionsExt;
    let body = sample(EVENTS_TXT);
    let server = Server::start().unwrap();
    server.route("/e", body.clone(), Behaviour::Normal);
    let dir = tempfile::tempdir().unwrap();
    let ro = dir.path().join("readonly");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    // Root ignores permission bits; then use a folder no one may create (sysfs).
    let probe = ro.join("probe");
    let dest = if std::fs::write(&probe, b"x").is_ok() {
        std::fs::remove_file(&probe).unwrap();
        let sys = std::path::Path::new("/sys");
        assert!(
            sys.is_dir(),
            "running as root and /sys is absent: no unwritable folder to test with"
        );
        sys.join("eventlab-download-test/events.txt")
    } else {
        ro.join("events.txt")
    };
    let err = fetch(&spec(server.url("/e"), &body), &dest, &opts()).unwrap_err();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
    assert!(matches!(err, DownloadError::Write { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("permission denied") || text.contains("not permitted"),
        "{text}"
    );
    assert!(text.contains(&server.url("/e")), "{text}");
}

#[test]
fn full_disk_gives_a_clear_message() {
    let full = std::path::Path::new("/dev/full");
    assert!(full.exists(), "/dev/full is needed to simulate a full disk");
    let body = sample(EVENTS_TXT);
    let server = Server::start().unwrap();
    server.route("/e", body.clone(), Behaviour::Normal);
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join("events.txt");
    // Every write to the partial file now fails with ENOSPC.
    std::os::unix::fs::symlink(full, part_path(&dest)).unwrap();
    let err = fetch(&spec(server.url("/e"), &body), &dest, &opts()).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, DownloadError::Write { .. }), "{text}");
    assert!(text.contains("no space left"), "{text}");
    assert!(!dest.exists());
}

#[test]
fn zenodo_urls_are_resolved_through_the_record_api() {
    let body = sample(EVENTS_TXT);
    let server = Server::start().unwrap();
    let key = "20200421_170039-sunset1_concat.nmea";
    server.route("/files/real-download", body.clone(), Behaviour::Normal);
    let record = serde_json::json!({
        "id": 4302805,
        "files": [
            {"key": "other.bag", "size": 1, "checksum": "md5:00000000000000000000000000000000",
             "links": {"self": server.url("/nope")}},
            {"key": key, "size": body.len(), "checksum": format!("md5:{}", md5_hex(&body)),
             "links": {"self": server.url("/files/real-download")}}
        ]
    });
    server.route_typed(
        "/api/records/4302805",
        record.to_string().into_bytes(),
        Behaviour::Normal,
        "application/json",
    );
    let dir = tempfile::tempdir().unwrap();
    let dest = dir.path().join(key);
    let mut o = opts();
    o.zenodo_api_base = server.url("/api");
    let url = format!("https://zenodo.org/records/4302805/files/{key}?download=1");
    let r = fetch(
        &FileSpec {
            url: url.clone(),
            ..Default::default()
        },
        &dest,
        &o,
    )
    .unwrap();
    assert_eq!(r.url, server.url("/files/real-download"));
    assert_eq!(std::fs::read(&dest).unwrap(), body);
    assert_eq!(r.md5, md5_hex(&body));

    // The record's MD5 is enforced: a record whose checksum disagrees with the bytes fails.
    let wrong = serde_json::json!({"files": [{"key": key, "size": body.len(),
        "checksum": "md5:ffffffffffffffffffffffffffffffff",
        "links": {"self": server.url("/files/real-download")}}]});
    server.route(
        "/api/records/1",
        wrong.to_string().into_bytes(),
        Behaviour::Normal,
    );
    let url1 = format!("https://zenodo.org/records/1/files/{key}");
    let dest1 = dir.path().join("second.nmea");
    let err = fetch(
        &FileSpec {
            url: url1,
            ..Default::default()
        },
        &dest1,
        &o,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            DownloadError::ChecksumMismatch {
                algorithm: "md5",
                ..
            }
        ),
        "{err}"
    );
    assert!(!dest1.exists());

    // A key the record does not list is named with what it does list.
    let url2 = "https://zenodo.org/records/4302805/files/missing.nmea".to_string();
    let err = fetch(
        &FileSpec {
            url: url2,
            ..Default::default()
        },
        &dir.path().join("m"),
        &o,
    )
    .unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, DownloadError::Zenodo { .. }), "{text}");
    assert!(text.contains("other.bag") && text.contains(key), "{text}");
}
