//! Weight files in upstream's format, built here independently of the crate's writer the
//! way `torch.save` lays them out (memoised pickle with `_metadata`, data descriptors,
//! ZIP64 end records), then run through inference and compared with a naive simulation.

use std::path::Path;

use eventlab_baseline_lens::model::LensModel;
use eventlab_baseline_lens::{run, LensParams};
use eventlab_core::SensorSize;

use crate::support::frames;

// ---- an independent torch-like writer -------------------------------------------------

fn crc32_bitwise(data: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in data {
        c ^= u32::from(b);
        for _ in 0..8 {
            c = if c & 1 == 1 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A tensor as torch would pickle it: a storage (key, values) and a strided view.
struct View<'a> {
    name: &'a str,
    key: &'a str,
    storage: &'a [f32],
    offset: usize,
    size: &'a [usize],
    stride: &'a [usize],
}

struct Pickler {
    out: Vec<u8>,
    memo: u8,
}

impl Pickler {
    fn put(&mut self) {
        self.out.extend_from_slice(&[b'q', self.memo]);
        self.memo += 1;
    }
    fn global(&mut self, module: &str, name: &str) -> u8 {
        self.out.push(b'c');
        self.out
            .extend_from_slice(format!("{module}\n{name}\n").as_bytes());
        self.put();
        self.memo - 1
    }
    fn get(&mut self, slot: u8) {
        self.out.extend_from_slice(&[b'h', slot]);
    }
    fn string(&mut self, s: &str) {
        self.out.push(b'X');
        self.out.extend_from_slice(&(s.len() as u32).to_le_bytes());
        self.out.extend_from_slice(s.as_bytes());
        self.put();
    }
    fn int(&mut self, v: usize) {
        if v < 256 {
            self.out.extend_from_slice(&[b'K', v as u8]);
        } else {
            self.out.push(b'M');
            self.out.extend_from_slice(&(v as u16).to_le_bytes());
        }
    }
    fn int_tuple(&mut self, v: &[usize]) {
        match v.len() {
            1 => {
                self.int(v[0]);
                self.out.push(0x85);
            }
            2 => {
                self.int(v[0]);
                self.int(v[1]);
                self.out.push(0x86);
            }
            _ => {
                self.out.push(b'(');
                v.iter().for_each(|&x| self.int(x));
                self.out.push(b't');
            }
        }
        self.put();
    }
}

fn torch_like_pickle(views: &[View<'_>]) -> Vec<u8> {
    let mut p = Pickler {
        out: vec![0x80, 0x02],
        memo: 0,
    };
    let od = p.global("collections", "OrderedDict");
    p.out.extend_from_slice(b")R");
    p.put();
    p.out.push(b'(');
    let mut rebuild = None;
    let mut float_storage = None;
    let mut storage_str = None;
    let mut cpu = None;
    for v in views {
        p.string(v.name);
        match rebuild {
            None => rebuild = Some(p.global("torch._utils", "_rebuild_tensor_v2")),
            Some(s) => p.get(s),
        }
        p.out.extend_from_slice(b"((");
        match storage_str {
            None => {
                p.string("storage");
                storage_str = Some(p.memo - 1);
            }
            Some(s) => p.get(s),
        }
        match float_storage {
            None => float_storage = Some(p.global("torch", "FloatStorage")),
            Some(s) => p.get(s),
        }
        p.string(v.key);
        match cpu {
            None => {
                p.string("cpu");
                cpu = Some(p.memo - 1);
            }
            Some(s) => p.get(s),
        }
        p.int(v.storage.len());
        p.out.push(b't');
        p.put();
        p.out.push(b'Q');
        p.int(v.offset);
        p.int_tuple(v.size);
        p.int_tuple(v.stride);
        p.out.push(0x89);
        p.get(od);
        p.out.extend_from_slice(b")R");
        p.put();
        p.out.push(b't');
        p.put();
        p.out.push(b'R');
        p.put();
    }
    p.out.push(b'u');
    // torch attaches `_metadata = OrderedDict({'': {'version': 1}})` with BUILD.
    p.out.push(b'}');
    p.put();
    p.string("_metadata");
    p.get(od);
    p.out.extend_from_slice(b")R");
    p.put();
    p.string("");
    p.out.push(b'}');
    p.put();
    p.string("version");
    p.out
        .extend_from_slice(&[b'K', 1, b's', b's', b's', b'b', b'.']);
    p.out
}

/// A ZIP the way torch's miniz writer makes it: local headers with the data-descriptor
/// flag and zero sizes, 64-byte aligned data, ZIP64 end records before the classic one.
fn torch_like_zip(records: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data) in records {
        let offset = out.len() as u32;
        let crc = crc32_bitwise(data);
        let pad = (64 - (out.len() + 30 + name.len() + 4) % 64) % 64;
        out.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        out.extend_from_slice(&[0, 0, 0x08, 0x08, 0, 0, 0, 0, 0, 0]); // version, flags, method, time, date
        out.extend_from_slice(&[0; 12]); // crc, sizes: in the descriptor
        out.extend_from_slice(&(name.len() as u16).to_le_bytes());
        out.extend_from_slice(&((pad + 4) as u16).to_le_bytes());
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(b"FB");
        out.extend_from_slice(&(pad as u16).to_le_bytes());
        out.extend(std::iter::repeat_n(b'Z', pad));
        out.extend_from_slice(data);
        out.extend_from_slice(&0x0807_4b50u32.to_le_bytes());
        out.extend_from_slice(&crc.to_le_bytes());
        out.extend_from_slice(&(data.len() as u32).to_le_bytes());
        out.extend_from_slice(&(data.len() as u32).to_le_bytes());
        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        central.extend_from_slice(&[0x1e, 0x03, 0, 0, 0x08, 0x08, 0, 0, 0, 0, 0, 0]);
        central.extend_from_slice(&crc.to_le_bytes());
        central.extend_from_slice(&(data.len() as u32).to_le_bytes());
        central.extend_from_slice(&(data.len() as u32).to_le_bytes());
        central.extend_from_slice(&(name.len() as u16).to_le_bytes());
        central.extend_from_slice(&[0; 12]); // extra, comment, disk, int attr, ext attr
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let cd_offset = out.len() as u64;
    out.extend_from_slice(&central);
    let zip64_at = out.len() as u64;
    let n = records.len() as u64;
    out.extend_from_slice(&0x0606_4b50u32.to_le_bytes());
    out.extend_from_slice(&44u64.to_le_bytes());
    out.extend_from_slice(&[0x1e, 0x03, 0x2d, 0, 0, 0, 0, 0, 0, 0, 0, 0]);
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&n.to_le_bytes());
    out.extend_from_slice(&(central.len() as u64).to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0x0706_4b50u32.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.extend_from_slice(&zip64_at.to_le_bytes());
    out.extend_from_slice(&1u32.to_le_bytes());
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&[0, 0, 0, 0]);
    out.extend_from_slice(&(n as u16).to_le_bytes());
    out.extend_from_slice(&(n as u16).to_le_bytes());
    out.extend_from_slice(&(central.len() as u32).to_le_bytes());
    out.extend_from_slice(&(cd_offset as u32).to_le_bytes());
    out.extend_from_slice(&[0, 0]);
    out
}

fn write_upstream_file(path: &Path, archive: &str, views: &[View<'_>]) {
    let mut records = vec![(format!("{archive}/data.pkl"), torch_like_pickle(views))];
    records.push((format!("{archive}/byteorder"), b"little".to_vec()));
    let mut keys: Vec<(&str, &[f32])> = views.iter().map(|v| (v.key, v.storage)).collect();
    keys.dedup_by_key(|k| k.0);
    for (key, storage) in keys {
        let bytes = storage.iter().flat_map(|v| v.to_le_bytes()).collect();
        records.push((format!("{archive}/data/{key}"), bytes));
    }
    records.push((format!("{archive}/version"), b"3\n".to_vec()));
    std::fs::write(path, torch_like_zip(&records)).unwrap();
}

// ---- the known network ------------------------------------------------------------------

/// W1 [3 features, 4 inputs] and W2 [2 outputs, 3 features]: dyadic values, so every sum is
/// exact in any order and the naive reference below can use f64.
const W1: [[f32; 4]; 3] = [
    [1.5, 0.25, -0.5, 0.75],
    [-2.0, 1.0, 0.5, 0.125],
    [0.625, 0.625, 0.625, -1.25],
];
const W2: [[f32; 3]; 2] = [[1.0, -0.5, 0.75], [-0.25, 1.25, 0.5]];

fn known_views_file(dir: &Path) -> std::path::PathBuf {
    // W1 stored transposed (a non-contiguous view), W2 stored after two junk values.
    let w1t: Vec<f32> = (0..4).flat_map(|i| (0..3).map(move |f| W1[f][i])).collect();
    let w2_storage: Vec<f32> = [9.0, 9.0]
        .into_iter()
        .chain(W2.iter().flatten().copied())
        .collect();
    let thr_f = [0.0f32; 3];
    let thr_o = [0.0f32; 2];
    let views = [
        View {
            name: "feature_layer.thr",
            key: "0",
            storage: &thr_f,
            offset: 0,
            size: &[1, 3],
            stride: &[3, 1],
        },
        View {
            name: "feature_layer.w.weight",
            key: "1",
            storage: &w1t,
            offset: 0,
            size: &[3, 4],
            stride: &[1, 3],
        },
        View {
            name: "output_layer.thr",
            key: "2",
            storage: &thr_o,
            offset: 0,
            size: &[1, 2],
            stride: &[2, 1],
        },
        View {
            name: "output_layer.w.weight",
            key: "3",
            storage: &w2_storage,
            offset: 2,
            size: &[2, 3],
            stride: &[3, 1],
        },
    ];
    let path = dir.join("ref_LENS_IN4_FN6_DB2.pth");
    write_upstream_file(&path, "ref_LENS_IN4_FN6_DB2", &views);
    path
}

/// Naive simulation: per step, input spikes, IAF(3) with multi-spikes, subtract reset and a
/// floor at -1, IAF(2) likewise; membrane state carried from frame to frame.
fn naive_counts(inputs: &[[bool; 4]], steps: usize) -> Vec<[f64; 2]> {
    let mut v1 = [0f64; 3];
    let mut v2 = [0f64; 2];
    let mut out = Vec::new();
    for x in inputs {
        let mut counts = [0f64; 2];
        for _ in 0..steps {
            let mut s1 = [0f64; 3];
            for f in 0..3 {
                v1[f] += (0..4)
                    .filter(|&i| x[i])
                    .map(|i| f64::from(W1[f][i]))
                    .sum::<f64>();
                if v1[f] > 0.0 {
                    s1[f] = v1[f].floor();
                }
                v1[f] = (v1[f] - s1[f]).max(-1.0);
            }
            for o in 0..2 {
                v2[o] += (0..3).map(|f| s1[f] * f64::from(W2[o][f])).sum::<f64>();
                let s = if v2[o] > 0.0 { v2[o].floor() } else { 0.0 };
                v2[o] = (v2[o] - s).max(-1.0);
                counts[o] += s;
            }
        }
        out.push(counts);
    }
    out
}

#[test]
fn upstream_format_file_reproduces_naive_spike_counts() {
    let dir = tempfile::tempdir().unwrap();
    let path = known_views_file(dir.path());
    let model = LensModel::load(&path).unwrap();
    assert_eq!((model.n_input, model.n_feature, model.n_output), (4, 3, 2));
    assert_eq!(
        model.w_feature,
        W1.iter().flatten().copied().collect::<Vec<_>>()
    );
    assert_eq!(
        model.w_output,
        W2.iter().flatten().copied().collect::<Vec<_>>()
    );

    // 4x4 frames, dims 2x2: version 0.1.5 samples pixels (1,1), (1,3), (3,1), (3,3).
    let sampled = [5usize, 7, 13, 15];
    let patterns: [[bool; 4]; 4] = [
        [true, false, false, true],
        [true, true, true, true],
        [false, true, true, false],
        [true, false, true, false],
    ];
    let images: Vec<Vec<u32>> = patterns
        .iter()
        .map(|p| {
            let mut img = vec![17u32; 16]; // unsampled pixels must not matter
            for (k, &on) in p.iter().enumerate() {
                img[sampled[k]] = if on { 300 } else { 0 }; // 300 clips to 255: probability 1
            }
            img
        })
        .collect();
    let sensor = SensorSize::new(4, 4);
    let mut reference = frames(sensor, &[vec![0; 16], vec![0; 16]], 40);
    let mut query = frames(sensor, &images, 7);
    let steps = 6;
    let params = LensParams {
        dims: [2, 2],
        timebin: steps as u32,
        sequence_length: 0,
        weights: Some(path),
        ..LensParams::default()
    };
    let out = run(&mut reference, &mut query, &params, None).unwrap();
    let expected = naive_counts(&patterns, steps);
    assert_eq!((out.raw.n_ref, out.raw.n_query), (2, 4));
    for (q, counts) in expected.iter().enumerate() {
        for (r, &count) in counts.iter().enumerate() {
            assert_eq!(f64::from(out.raw.get(r, q)), count, "ref {r} query {q}");
        }
    }
    // The expected counts are not trivial.
    assert!(expected.iter().flatten().any(|&c| c >= 2.0));
    assert_eq!(out.raw.ref_place_ids, vec![40, 41]);
    assert_eq!(out.raw.query_place_ids, vec![7, 8, 9, 10]);
    assert_eq!(out.raw.kind, eventlab_core::MatrixKind::Similarity);
    assert!(out.sequence.is_none());
}

#[test]
fn shipped_upstream_model_loads_with_its_documented_properties() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/example-reference_LENS_IN100_FN200_DB100.pth");
    let m = LensModel::load(&path).unwrap();
    assert_eq!((m.n_input, m.n_feature, m.n_output), (100, 200, 100));
    // UPSTREAM.md MM1.3: both thr all zero; W1 in [-4.67, 1.04], 30 % > 0, 53 % < 0;
    // W2 in [-0.106, 0.053].
    assert!(m.thr_feature.iter().chain(&m.thr_output).all(|&t| t == 0.0));
    let range = |w: &[f32]| {
        w.iter()
            .fold((f32::MAX, f32::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)))
    };
    let (lo, hi) = range(&m.w_feature);
    assert!(
        (lo + 4.67).abs() < 0.01 && (hi - 1.04).abs() < 0.01,
        "{lo} {hi}"
    );
    let frac =
        |pred: fn(f32) -> bool| m.w_feature.iter().filter(|&&v| pred(v)).count() as f64 / 20_000.0;
    assert!((frac(|v| v > 0.0) - 0.30).abs() < 0.01 && (frac(|v| v < 0.0) - 0.53).abs() < 0.01);
    let (lo, hi) = range(&m.w_output);
    assert!(
        (lo + 0.106).abs() < 0.001 && (hi - 0.053).abs() < 0.001,
        "{lo} {hi}"
    );
    assert_eq!(
        m.upstream_file_name("example-reference"),
        path.file_name().unwrap().to_str().unwrap()
    );

    // Our writer's file reads back identically.
    let dir = tempfile::tempdir().unwrap();
    let copy = dir.path().join("copy.pth");
    m.save(&copy).unwrap();
    assert_eq!(LensModel::load(&copy).unwrap(), m);
}

#[test]
fn bad_weight_files_name_the_file_and_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let path = known_views_file(dir.path());
    let bytes = std::fs::read(&path).unwrap();
    let cut = dir.path().join("cut.pth");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let e = LensModel::load(&cut).unwrap_err().to_string();
    assert!(
        e.contains("cut.pth") && e.contains("end-of-central-directory"),
        "{e}"
    );

    let missing = dir.path().join("nope.pth");
    assert!(LensModel::load(&missing)
        .unwrap_err()
        .to_string()
        .contains("nope.pth"));

    // A state dict without LENS's keys.
    let other = dir.path().join("other.pth");
    let t = [1.0f32, 2.0];
    write_upstream_file(
        &other,
        "other",
        &[View {
            name: "conv.weight",
            key: "0",
            storage: &t,
            offset: 0,
            size: &[2],
            stride: &[1],
        }],
    );
    let e = LensModel::load(&other).unwrap_err().to_string();
    assert!(
        e.contains("other.pth")
            && e.contains("feature_layer.w.weight")
            && e.contains("conv.weight"),
        "{e}"
    );

    // A view that reaches past its storage.
    let bad = dir.path().join("bad.pth");
    write_upstream_file(
        &bad,
        "bad",
        &[View {
            name: "feature_layer.w.weight",
            key: "0",
            storage: &t,
            offset: 1,
            size: &[2],
            stride: &[1],
        }],
    );
    let e = LensModel::load(&bad).unwrap_err().to_string();
    assert!(e.contains("reaches past its storage"), "{e}");
}
