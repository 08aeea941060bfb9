//! The two JSON topics, written straight into the encoding buffer: the same bytes as
//! serializing the documents with serde_json (which writes every number and string here, so
//! the number format and the escaping are serde_json's), without its per-entry overhead.

use crate::record::schema::TickFrame;

fn number(buf: &mut Vec<u8>, v: impl serde::Serialize) {
    // Writing into a Vec cannot fail, and numbers always serialize (non-finite as null).
    let _ = serde_json::to_writer(&mut *buf, &v);
}

/// A real number with the precision of an `f32` (its shortest round-trip form): the
/// readings and the command are `f32` to begin with, and seven significant digits are
/// more than a plot shows, while f64's seventeen made most of these documents. Values
/// beyond the `f32` range keep their `f64` form; non-finite values are `null`.
fn real(buf: &mut Vec<u8>, v: f64) {
    let f = v as f32;
    if f.is_finite() || !v.is_finite() {
        number(buf, f);
    } else {
        number(buf, v);
    }
}

/// The start both documents share: `{"tick":…,"time_s":…`.
fn open_with_time(frame: &TickFrame, buf: &mut Vec<u8>) {
    buf.extend_from_slice(b"{\"tick\":");
    number(buf, frame.tick);
    buf.extend_from_slice(b",\"time_s\":");
    real(buf, frame.time_s);
}

fn key(buf: &mut Vec<u8>, k: &str) {
    let _ = serde_json::to_writer(&mut *buf, k);
    buf.push(b':');
}

/// `/controller/scalars`: `{tick, time_s, pattern_code?, NAME: value…}`; non-finite values
/// are written as `null` (serde_json's rule); scalars named `tick` or `time_s` are left
/// out, and `pattern_code` is added from the pattern only when the controller did not
/// supply one.
pub(super) fn scalars(frame: &TickFrame, buf: &mut Vec<u8>) {
    open_with_time(frame, buf);
    if let Some(pattern) = &frame.pattern {
        if !frame.scalars.contains_key("pattern_code") {
            buf.extend_from_slice(b",\"pattern_code\":");
            number(buf, pattern.code);
        }
    }
    for (k, v) in &frame.scalars {
        if k != "tick" && k != "time_s" {
            buf.push(b',');
            key(buf, k);
            real(buf, *v);
        }
    }
    buf.push(b'}');
}

/// `/sensors/readings`: `{tick, time_s, sensors: {NAME: {raw_px, scaled}}}`.
pub(super) fn readings(frame: &TickFrame, buf: &mut Vec<u8>) {
    open_with_time(frame, buf);
    buf.extend_from_slice(b",\"sensors\":{");
    for (i, s) in frame.sensors.iter().enumerate() {
        if i > 0 {
            buf.push(b',');
        }
        key(buf, &s.name);
        buf.extend_from_slice(b"{\"raw_px\":");
        real(buf, s.raw_px);
        buf.extend_from_slice(b",\"scaled\":");
        real(buf, s.scaled);
        buf.push(b'}');
    }
    buf.extend_from_slice(b"}}");
}

#[cfg(test)]
mod tests {
    use crate::record::{SensorReading, TickFrame};
    use serde::Serialize;

    /// A real as the documents write it: the `f32` value, or the `f64` one beyond the
    /// `f32` range.
    struct Real(f64);

    impl Serialize for Real {
        fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            let f = self.0 as f32;
            if f.is_finite() || !self.0.is_finite() {
                f.serialize(serializer)
            } else {
                self.0.serialize(serializer)
            }
        }
    }

    // The documents written with serde: the reference for the bytes.
    /// `/controller/scalars`: `{tick, time_s, pattern_code?, NAME: value…}`; non-finite values are
    /// written as `null` (serde_json's rule); scalars named `tick` or `time_s` are left out, and
    /// `pattern_code` is added from the pattern only when the controller did not supply one.
    pub(super) struct ScalarsDoc<'a>(&'a TickFrame);

    impl Serialize for ScalarsDoc<'_> {
        fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            use serde::ser::SerializeMap;
            let frame = self.0;
            let mut map = serializer.serialize_map(None)?;
            map.serialize_entry("tick", &frame.tick)?;
            map.serialize_entry("time_s", &Real(frame.time_s))?;
            if let Some(pattern) = &frame.pattern {
                if !frame.scalars.contains_key("pattern_code") {
                    map.serialize_entry("pattern_code", &pattern.code)?;
                }
            }
            for (key, value) in &frame.scalars {
                if key != "tick" && key != "time_s" {
                    map.serialize_entry(key, &Real(*value))?;
                }
            }
            map.end()
        }
    }

    /// `/sensors/readings`: `{tick, time_s, sensors: {NAME: {raw_px, scaled}}}`.
    pub(super) struct ReadingsDoc<'a>(&'a TickFrame);

    impl Serialize for ReadingsDoc<'_> {
        fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            use serde::ser::SerializeMap;
            struct Sensors<'a>(&'a [SensorReading]);
            impl Serialize for Sensors<'_> {
                fn serialize<S: serde::Serializer>(
                    &self,
                    serializer: S,
                ) -> Result<S::Ok, S::Error> {
                    let mut map = serializer.serialize_map(Some(self.0.len()))?;
                    for s in self.0 {
                        map.serialize_entry(
                            &s.name,
                            &Reading {
                                raw_px: Real(s.raw_px),
                                scaled: Real(s.scaled),
                            },
                        )?;
                    }
                    map.end()
                }
            }
            #[derive(Serialize)]
            struct Reading {
                raw_px: Real,
                scaled: Real,
            }
            let frame = self.0;
            let mut map = serializer.serialize_map(Some(3))?;
            map.serialize_entry("tick", &frame.tick)?;
            map.serialize_entry("time_s", &Real(frame.time_s))?;
            map.serialize_entry("sensors", &Sensors(&frame.sensors))?;
            map.end()
        }
    }

    #[test]
    fn the_json_documents_equal_serde_json_s() {
        let mut frames: Vec<TickFrame> = (0..300).map(crate::record::synthetic::frame).collect();
        let mut odd = crate::record::synthetic::frame(7);
        odd.scalars.insert("RF".into(), f64::INFINITY);
        odd.scalars.insert("tick".into(), 3.0);
        odd.scalars.insert("quote\"and\\back\u{1}".into(), -0.0);
        odd.scalars.insert("pattern_code".into(), 1e300);
        odd.scalars.insert("tiny".into(), 1e-45);
        odd.scalars.insert("big".into(), -3.5e38);
        odd.sensors.push(SensorReading {
            name: "naïve \"x\"".into(),
            raw_px: f64::NAN,
            scaled: 1e-310,
        });
        odd.time_s = 1234.5678901234567;
        frames.push(odd);
        let mut none = crate::record::synthetic::frame(8);
        none.pattern = None;
        none.sensors.clear();
        none.scalars.clear();
        frames.push(none);
        for frame in &frames {
            let mut buf = Vec::new();
            super::scalars(frame, &mut buf);
            assert_eq!(buf, serde_json::to_vec(&ScalarsDoc(frame)).unwrap());
            buf.clear();
            super::readings(frame, &mut buf);
            assert_eq!(buf, serde_json::to_vec(&ReadingsDoc(frame)).unwrap());
        }
    }
}
