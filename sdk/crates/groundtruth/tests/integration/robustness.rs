//! Readers never panic on damaged input: seeded random byte mutations of valid files must
//! give a track or an error, nothing else.

use eventlab_core::TimeUnit;
use eventlab_groundtruth::{
    parse_nmea, parse_pose_csv, parse_track_csv, parse_tum, CsvColumn, CsvPoseSpec, CsvPositions,
    NmeaOptions, NmeaTimeBase, TumOptions,
};
use std::path::Path;

/// Seed of the mutations (xorshift64*), recorded for replay.
const SEED: u64 = 0xBAD_F11E;

fn mutations(valid: &[u8], n: usize, mut state: u64, mut check: impl FnMut(&[u8])) {
    let alphabet = b"$*,.-+0123456789ABCDEFeNSEWVA \n\r\t#\xff\xc3";
    for _ in 0..n {
        let mut bytes = valid.to_vec();
        let edits = 1 + (state % 4) as usize;
        for _ in 0..edits {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let r = state.wrapping_mul(0x2545_F491_4F6C_DD1D);
            let pos = (r as usize) % bytes.len().max(1);
            match (r >> 32) % 3 {
                0 if !bytes.is_empty() => {
                    bytes[pos] = alphabet[((r >> 40) as usize) % alphabet.len()]
                }
                1 if !bytes.is_empty() => {
                    bytes.remove(pos);
                }
                _ => bytes.insert(
                    pos.min(bytes.len()),
                    alphabet[((r >> 40) as usize) % alphabet.len()],
                ),
            }
        }
        check(&bytes);
    }
}

#[test]
fn damaged_files_give_errors_not_panics() {
    let nmea = "$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47\n\
                $GPRMC,123519,A,4807.038,N,01131.000,E,022.4,084.4,230394,003.1,W*6A\n";
    let opts = NmeaOptions {
        time_unit: TimeUnit::Us,
        time_base: NmeaTimeBase::RelativeToFirstFix { first_fix_at: 0 },
        origin: None,
        strict: false,
    };
    mutations(nmea.as_bytes(), 3000, SEED, |b| {
        let _ = parse_nmea(b, Path::new("m.nmea"), &opts);
    });

    let track = "# eventlab position track v1\n# frame: enu lat_deg=-27.5 lon_deg=153 height_m=1\nt_us,x_m,y_m,z_m\n0,1,2,3\n10,4,5,6\n";
    mutations(track.as_bytes(), 3000, SEED ^ 1, |b| {
        let _ = parse_track_csv(&String::from_utf8_lossy(b), Path::new("t.csv"));
    });

    let tum = "0.022291582 0.1116875 0.0 0.0 0.0 0.0 0.0 1.0\n0.031785369 0.113791666667 0.0 0.0 0.0 0.0 0.0 1.0\n";
    let topts = TumOptions {
        time_unit: TimeUnit::Ns,
        time_offset: 0,
        frame_name: "m".into(),
    };
    mutations(tum.as_bytes(), 3000, SEED ^ 2, |b| {
        let _ = parse_tum(&String::from_utf8_lossy(b), Path::new("g.txt"), &topts);
    });

    let csv = "t,lat,lon\n1629361542.25,-27.5,153.0\n1629361543.25,-27.5001,153.0001\n";
    let spec = CsvPoseSpec {
        delimiter: ',',
        has_header: true,
        time: CsvColumn::Name("t".into()),
        time_unit_in_file: TimeUnit::S,
        time_unit: TimeUnit::Us,
        time_offset: 0,
        positions: CsvPositions::Geodetic {
            lat: CsvColumn::Name("lat".into()),
            lon: CsvColumn::Name("lon".into()),
            height: None,
        },
        origin: None,
    };
    mutations(csv.as_bytes(), 3000, SEED ^ 3, |b| {
        let _ = parse_pose_csv(&String::from_utf8_lossy(b), Path::new("p.csv"), &spec);
    });
}
