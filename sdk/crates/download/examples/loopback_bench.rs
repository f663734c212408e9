//! Throughput of `fetch` over loopback against a plain socket-to-file copy (the floor).
//!
//! `cargo run -p eventlab-download --example loopback_bench [MiB]` (default 256 MiB).
//! A server thread on 127.0.0.1 answers every request with the same seeded pseudo-random
//! body. Three timings, each on a fresh file:
//! - floor: a raw TCP read of the response copied into a file (no HTTP parsing, no hashing);
//! - fetch: eventlab-download with the SHA-256 and MD5 known (transfer, fsync, one digest pass, rename);
//! - digest: `digest_file` alone on the result (the verification share).
//!
//! Ratios are against the floor, measured in the same process.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::sync::Arc;
use std::time::Instant;

use eventlab_download::{digest_file, fetch, FetchOptions, FileSpec, Progress};

fn body(len: usize) -> Vec<u8> {
    // xorshift64*, seed 0x5eed: the same bytes on every run.
    let mut state: u64 = 0x5eed;
    let mut out = Vec::with_capacity(len);
    while out.len() < len {
        state ^= state >> 12;
        state ^= state << 25;
        state ^= state >> 27;
        out.extend_from_slice(&state.wrapping_mul(0x2545_F491_4F6C_DD1D).to_le_bytes());
    }
    out.truncate(len);
    out
}

fn serve(listener: TcpListener, data: Arc<Vec<u8>>) {
    for stream in listener.incoming().flatten() {
        let data = data.clone();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stream.try_clone().expect("clone socket"));
            let mut line = String::new();
            while reader.read_line(&mut line).unwrap_or(0) > 0 && line != "\r\n" {
                line.clear();
            }
            let mut out = stream;
            let head = format!(
                "HTTP/1.1 200 OK\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                data.len()
            );
            let _ = out.write_all(head.as_bytes());
            let _ = out.write_all(&data);
        });
    }
}

fn main() {
    let mib: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(256);
    let data = Arc::new(body(mib << 20));
    let listener = TcpListener::bind("127.0.0.1:0").expect("bind loopback");
    let addr = listener.local_addr().expect("address");
    let served = data.clone();
    std::thread::spawn(move || serve(listener, served));
    let dir = tempfile::tempdir().expect("temp dir");
    let secs = |t: Instant| t.elapsed().as_secs_f64();
    let rate = |s: f64| mib as f64 / s;

    let floor_path = dir.path().join("floor.bin");
    let t = Instant::now();
    let mut stream = TcpStream::connect(addr).expect("connect");
    stream
        .write_all(b"GET /f HTTP/1.1\r\nHost: x\r\n\r\n")
        .expect("request");
    let mut reader = BufReader::with_capacity(1 << 20, stream);
    let mut line = String::new();
    while reader.read_line(&mut line).expect("headers") > 0 && line != "\r\n" {
        line.clear();
    }
    let mut file = std::fs::File::create(&floor_path).expect("create");
    let copied =
        std::io::copy(&mut reader.by_ref().take(data.len() as u64), &mut file).expect("copy");
    file.sync_all().expect("fsync");
    let floor = secs(t);
    assert_eq!(copied, data.len() as u64);

    let digest = digest_file(&floor_path).expect("digest");
    let spec = FileSpec {
        url: format!("http://{addr}/f"),
        size: Some(data.len() as u64),
        sha256: Some(digest.sha256.clone()),
        md5: Some(digest.md5.clone()),
    };
    let opts = FetchOptions {
        progress: Progress::Off,
        ..FetchOptions::default()
    };
    let dest = dir.path().join("fetched.bin");
    let t = Instant::now();
    let report = fetch(&spec, &dest, &opts).expect("fetch");
    let fetched = secs(t);
    assert_eq!(report.bytes, data.len() as u64);

    let t = Instant::now();
    digest_file(&dest).expect("digest");
    let digest_only = secs(t);

    println!("payload {mib} MiB over 127.0.0.1 (seed 0x5eed)");
    println!(
        "floor  (socket -> file)       {floor:7.3} s {:8.1} MiB/s  1.00x",
        rate(floor)
    );
    println!(
        "fetch  (HTTP + verify + move) {fetched:7.3} s {:8.1} MiB/s  {:.2}x floor time",
        rate(fetched),
        fetched / floor
    );
    println!(
        "digest (SHA-256 + MD5 only)   {digest_only:7.3} s {:8.1} MiB/s  {:.2}x floor time",
        rate(digest_only),
        digest_only / floor
    );
}
