//! Stand-ins in the published layout, built from the real samples.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

use eventlab_dataset_ecd::Params;

/// The slider_depth sample files (name, bytes), as the ECD zip holds them.
pub fn slider_depth_members() -> Vec<(String, Vec<u8>)> {
    let dir = eventlab_plugin_testkit::samples::samples_dir().join("ecd_slider_depth");
    ["events.txt", "groundtruth.txt", "calib.txt", "images.txt"]
        .iter()
        .map(|name| {
            let p = dir.join(name);
            let bytes =
                std::fs::read(&p).unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()));
            (name.to_string(), bytes)
        })
        .collect()
}

/// A stored (uncompressed) zip archive of `members`.
pub fn zip_bytes(members: &[(String, Vec<u8>)]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data) in members {
        let offset = out.len() as u32;
        let crc = crc32fast::hash(data);
        let header = |sig: u32, central: bool| {
            let mut h = Vec::new();
            h.extend_from_slice(&sig.to_le_bytes());
            if central {
                h.extend_from_slice(&20u16.to_le_bytes()); // version made by
            }
            h.extend_from_slice(&20u16.to_le_bytes()); // version needed
            h.extend_from_slice(&0u16.to_le_bytes()); // flags
            h.extend_from_slice(&0u16.to_le_bytes()); // method: stored
            h.extend_from_slice(&0u32.to_le_bytes()); // time, date
            h.extend_from_slice(&crc.to_le_bytes());
            h.extend_from_slice(&(data.len() as u32).to_le_bytes());
            h.extend_from_slice(&(data.len() as u32).to_le_bytes());
            h.extend_from_slice(&(name.len() as u16).to_le_bytes());
            h.extend_from_slice(&0u16.to_le_bytes()); // extra
            if central {
                h.extend_from_slice(&[0u8; 6]); // comment length, disk, internal attrs
                h.extend_from_slice(&0u32.to_le_bytes()); // external attrs
                h.extend_from_slice(&offset.to_le_bytes());
            }
            h.extend_from_slice(name.as_bytes());
            h
        };
        out.extend(header(0x0403_4b50, false));
        out.extend_from_slice(data);
        central.extend(header(0x0201_4b50, true));
    }
    let cd_offset = out.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    out.extend_from_slice(&[0u8; 4]);
    out.extend_from_slice(&(members.len() as u16).to_le_bytes());
    out.extend_from_slice(&(members.len() as u16).to_le_bytes());
    out.extend_from_slice(&(central.len() as u32).to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out
}

/// `<raw_root>/slider_depth/slider_depth.zip` from the real sample.
pub fn write_slider_depth_zip(raw_root: &Path) -> PathBuf {
    let dir = raw_root.join("slider_depth");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("slider_depth.zip");
    std::fs::write(&path, zip_bytes(&slider_depth_members())).unwrap();
    path
}

/// The plugin's defaults with top-level `overrides`, as the host merges them.
pub fn params(overrides: serde_json::Value) -> Params {
    eventlab_plugin_testkit::params_from_yaml(include_str!("../../ecd.yaml"), &overrides).unwrap()
}
