//! jAER address words → eventlab pixels (top-left origin, y down).
//!
//! Bit layouts (jAER's own extractors; UPSTREAM D3):
//! - DAVIS family (`Davis346BaseCamera`, `DavisBaseCamera`): bit 31 = 1 marks an APS (frame
//!   ADC) or IMU sample; for bit 31 = 0, bit 10 set marks an external-input (trigger)
//!   event; otherwise y = bits 30–22, x = bits 21–12, polarity = bit 11 (1 = ON).
//! - DVS128 (`DVS128.Extractor`): x = bits 7–1, y = bits 14–8, bit 0 = 1 for OFF (jAER
//!   flips the raw bit: "The ON events have raw polarity 0"); bit 15 (sync) or bit 31 set
//!   marks a special event.
//!
//! Orientation: jAER stores the pixel as the sensor reads it out and shows it with a
//! bottom-left origin: its extractors compute `x = width-1 - raw_x`, `y = raw_y` with y
//! pointing up. eventlab's convention (eventlab-core `events.rs`, the standard HDF5 and
//! every other reader here) is image coordinates: x to the right, y DOWN, origin top-left.
//! So both axes are mirrored: `x = width-1 - raw_x`, `y = height-1 - raw_y` — the same
//! result tonic's `read_davis_346` gives (345 − x, 259 − y) and what DV/libcaer would have
//! recorded for the same scene. A frame built from these events is upright.

use eventlab_core::SensorSize;

/// How a jAER address word is laid out (the chip family, not the exact model).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Aedat2Layout {
    /// DAVIS cameras (DAVIS346 red/B/blue/mini/..., DAVIS240A/B/C): x bits 21–12, y bits
    /// 30–22, polarity bit 11; bit 31 = APS/IMU sample.
    Davis,
    /// DVS128 (Tmpdiff128 camera, 128x128): x bits 7–1, y bits 14–8, bit 0 = OFF.
    Dvs128,
}

impl Aedat2Layout {
    /// A short human name.
    pub const fn name(self) -> &'static str {
        match self {
            Aedat2Layout::Davis => "DAVIS",
            Aedat2Layout::Dvs128 => "DVS128",
        }
    }

    /// The sensor size the layout alone implies (DVS128 exists in one size only).
    pub const fn implied_sensor(self) -> Option<SensorSize> {
        match self {
            Aedat2Layout::Davis => None,
            Aedat2Layout::Dvs128 => Some(SensorSize::new(128, 128)),
        }
    }

    /// What the address word `a` holds.
    #[inline(always)]
    pub(crate) fn decode(self, a: u32) -> Address {
        match self {
            Aedat2Layout::Davis => {
                if a & 0x8000_0000 != 0 {
                    Address::ApsImu
                } else if a & (1 << 10) != 0 {
                    Address::Special
                } else {
                    Address::Pixel {
                        raw_x: ((a >> 12) & 0x3FF) as u16,
                        raw_y: ((a >> 22) & 0x1FF) as u16,
                        p: ((a >> 11) & 1) as u8,
                    }
                }
            }
            Aedat2Layout::Dvs128 => {
                if a & 0x8000_8000 != 0 {
                    Address::Special
                } else {
                    Address::Pixel {
                        raw_x: ((a >> 1) & 0x7F) as u16,
                        raw_y: ((a >> 8) & 0x7F) as u16,
                        p: 1 - (a & 1) as u8,
                    }
                }
            }
        }
    }
}

impl std::fmt::Display for Aedat2Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One decoded address word.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Address {
    /// A DVS event, in the sensor's raw (jAER) coordinates; polarity 1 = ON.
    Pixel { raw_x: u16, raw_y: u16, p: u8 },
    /// A DAVIS APS ADC sample or IMU sample word (bit 31).
    ApsImu,
    /// An external-input / sync event.
    Special,
}

/// Raw sensor coordinates → eventlab image coordinates, or `None` when the raw pixel lies
/// outside `sensor` (both axes mirrored; see the module docs).
#[inline(always)]
pub(crate) fn to_image(raw_x: u16, raw_y: u16, sensor: SensorSize) -> Option<(u16, u16)> {
    if raw_x < sensor.width && raw_y < sensor.height {
        Some((sensor.width - 1 - raw_x, sensor.height - 1 - raw_y))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn davis_words() {
        // y=259, x=345, ON: the raw bottom-right corner of jAER's array.
        let a = (259u32 << 22) | (345 << 12) | (1 << 11);
        assert_eq!(
            Aedat2Layout::Davis.decode(a),
            Address::Pixel {
                raw_x: 345,
                raw_y: 259,
                p: 1
            }
        );
        assert_eq!(Aedat2Layout::Davis.decode(a | 0x8000_0000), Address::ApsImu);
        assert_eq!(Aedat2Layout::Davis.decode(1 << 10), Address::Special);
        let s = SensorSize::new(346, 260);
        assert_eq!(to_image(345, 259, s), Some((0, 0)));
        assert_eq!(to_image(0, 0, s), Some((345, 259)));
        assert_eq!(to_image(346, 0, s), None);
        assert_eq!(to_image(0, 260, s), None);
    }

    #[test]
    fn dvs128_words() {
        let a = (5u32 << 8) | (7 << 1); // raw bit 0 = 0: ON
        assert_eq!(
            Aedat2Layout::Dvs128.decode(a),
            Address::Pixel {
                raw_x: 7,
                raw_y: 5,
                p: 1
            }
        );
        assert_eq!(
            Aedat2Layout::Dvs128.decode(a | 1),
            Address::Pixel {
                raw_x: 7,
                raw_y: 5,
                p: 0
            }
        );
        assert_eq!(Aedat2Layout::Dvs128.decode(a | 0x8000), Address::Special);
    }
}
