//! The AEDAT 4.0 `infoNode`: a small XML tree of `<node name path>` and
//! `<attr key type>value</attr>` elements describing each stream.
//!
//! Only that shape is read (DV writes nothing else there), so a few lines of scanning do
//! what an XML crate would: every attribute is attributed to the innermost enclosing node's
//! `path`, and a stream's id is the path segment after `outInfo/`.

use std::collections::BTreeMap;

/// What the info node says about one stream.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StreamDescription {
    /// Stream id (packets carry it).
    pub id: i32,
    /// `typeIdentifier`: EVTS, FRME, IMUS, TRIG, ...
    pub type_identifier: String,
    /// `compression` as written (NONE, LZ4, LZ4_HIGH, ZSTD, ZSTD_HIGH).
    pub compression: String,
    /// `info/sizeX`.
    pub size_x: Option<u16>,
    /// `info/sizeY`.
    pub size_y: Option<u16>,
    /// `info/source` (camera model and serial).
    pub source: Option<String>,
}

fn attr_value<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!("{name}=\"");
    let start = tag.find(&key)? + key.len();
    let len = tag[start..].find('"')?;
    Some(&tag[start..start + len])
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Parses the streams described in `xml`, by id.
pub fn parse_streams(xml: &str) -> BTreeMap<i32, StreamDescription> {
    let mut streams: BTreeMap<i32, StreamDescription> = BTreeMap::new();
    let mut paths: Vec<String> = Vec::new();
    let mut rest = xml;
    while let Some(lt) = rest.find('<') {
        rest = &rest[lt + 1..];
        let Some(gt) = rest.find('>') else { break };
        let tag = &rest[..gt];
        rest = &rest[gt + 1..];
        if tag.starts_with("/node") {
            paths.pop();
        } else if let Some(stripped) = tag.strip_prefix("node") {
            if !stripped.ends_with('/') {
                paths.push(attr_value(tag, "path").unwrap_or("").to_string());
            }
        } else if tag.starts_with("attr") {
            let Some(end) = rest.find("</attr>") else {
                break;
            };
            let value = unescape(rest[..end].trim());
            rest = &rest[end + 7..];
            let (Some(key), Some(path)) = (attr_value(tag, "key"), paths.last()) else {
                continue;
            };
            let Some(after) = path.split("outInfo/").nth(1) else {
                continue;
            };
            let mut segs = after.split('/').filter(|s| !s.is_empty());
            let Some(id) = segs.next().and_then(|s| s.parse::<i32>().ok()) else {
                continue;
            };
            let sub = segs.next();
            let s = streams.entry(id).or_insert_with(|| StreamDescription {
                id,
                ..Default::default()
            });
            match (sub, key) {
                (None, "typeIdentifier") => s.type_identifier = value,
                (None, "compression") => s.compression = value,
                (Some("info"), "sizeX") => s.size_x = value.parse().ok(),
                (Some("info"), "sizeY") => s.size_y = value.parse().ok(),
                (Some("info"), "source") => s.source = Some(value),
                _ => {}
            }
        }
    }
    streams
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_stream_descriptions() {
        let xml = r#"<dv version="2.0"><node name="outInfo" path="/m/outInfo/">
            <node name="0" path="/m/outInfo/0/">
              <attr key="compression" type="string">LZ4</attr>
              <attr key="typeIdentifier" type="string">EVTS</attr>
              <node name="info" path="/m/outInfo/0/info/">
                <attr key="sizeX" type="int">346</attr><attr key="sizeY" type="int">260</attr>
                <attr key="source" type="string">DAVIS346 &amp; co</attr>
              </node></node>
            <node name="3" path="/m/outInfo/3/"><attr key="typeIdentifier" type="string">IMUS</attr></node>
            </node></dv>"#;
        let s = parse_streams(xml);
        assert_eq!(s.len(), 2);
        assert_eq!(s[&0].type_identifier, "EVTS");
        assert_eq!((s[&0].size_x, s[&0].size_y), (Some(346), Some(260)));
        assert_eq!(s[&0].source.as_deref(), Some("DAVIS346 & co"));
        assert_eq!(s[&3].type_identifier, "IMUS");
    }
}
