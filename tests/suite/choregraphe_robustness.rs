//! The Choregraphe readers never panic: arbitrary text, and valid files
//! with random edits (XML-significant characters spliced in, bytes flipped,
//! truncation), must give `Ok` or an `Err`, nothing else. Errors must stay
//! one line and carry the origin.

use crate::common;

use common::splice;
use proptest::prelude::*;
use stsc::emit::{cbl, xar as xar_out};
use stsc::read::{archive, xap, xar};
use stsc::timeline::{Curve, CurveUnit, Handle, Interpolation, Key, Timeline};

fn timeline() -> Timeline {
    let h = |dt: f64| Handle { interpolation: Interpolation::Bezier, dt_s: dt, dv: 0.01 };
    let keys = (1..6)
        .map(|i| Key { time_s: f64::from(i) * 0.2, value: 0.1 * f64::from(i), left: h(-0.05), right: h(0.05) })
        .collect();
    let hand = vec![Key { time_s: 0.4, value: 0.5, left: h(-0.1), right: h(0.0) }];
    Timeline {
        fps: 25,
        start_frame: 1,
        curves: vec![
            Curve { joint: "LKneePitch".into(), unit: CurveUnit::Radian, muted: false, keys },
            Curve { joint: "LHand".into(), unit: CurveUnit::Ratio, muted: true, keys: hand },
        ],
    }
}

const XAP: &str = "<ChoregraphePositionLibrary><folder><title>F</title><position><Motors><Motor><name>HeadYaw</name><value>10</value></Motor></Motors><name>P</name><version>2</version></position></folder></ChoregraphePositionLibrary>";

fn one_line_error<T>(result: Result<T, stsc::Error>, origin: &str) -> Result<(), TestCaseError> {
    if let Err(e) = result {
        let text = e.to_string();
        prop_assert!(!text.contains('\n'), "{}", text);
        prop_assert!(text.starts_with(origin), "{}", text);
    }
    Ok(())
}

/// The cbl's members, with `data.tar.gz` replaced by `edit` applied to
/// its unpacked tar (re-compressed, so the edit reaches the tar reader).
fn cbl_with_edited_tar(edit: impl Fn(&mut Vec<u8>)) -> Vec<u8> {
    use std::io::{Read, Write};
    let bytes = cbl::write(&timeline(), "lib", &xar_out::XarOptions::default()).unwrap();
    let mut members = Vec::new();
    let mut a = ar::Archive::new(&bytes[..]);
    while let Some(entry) = a.next_entry() {
        let mut entry = entry.unwrap();
        let name = entry.header().identifier().to_vec();
        let mut data = Vec::new();
        entry.read_to_end(&mut data).unwrap();
        if name == b"data.tar.gz" {
            let mut tar = Vec::new();
            flate2::read::GzDecoder::new(&data[..]).read_to_end(&mut tar).unwrap();
            edit(&mut tar);
            let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
            e.write_all(&tar).unwrap();
            data = e.finish().unwrap();
        }
        members.push((name, data));
    }
    let mut b = ar::GnuBuilder::new(Vec::new(), members.iter().map(|m| m.0.clone()).collect());
    for (name, data) in &members {
        b.append(&ar::Header::new(name.clone(), data.len() as u64), &data[..]).unwrap();
    }
    b.into_inner().unwrap()
}

fn xml_noise() -> impl Strategy<Value = String> {
    prop::collection::vec(
        prop::sample::select(vec![
            "<",
            ">",
            "/",
            "\"",
            "'",
            "=",
            "&",
            ";",
            "<!--",
            "-->",
            "<![CDATA[",
            "]]>",
            "<!DOCTYPE x>",
            "&#x0;",
            "&#xFFFFFFFF;",
            "&lt;",
            "<Key frame=\"3\" value=\"1\"/>",
            "<Tangent side=\"left\"/>",
            "</Key>",
            "<ActuatorCurve actuator=\"X\">",
            "</Timeline>",
            "<Timeline enable=\"1\" fps=\"25\">",
            "-1",
            "1e309",
            "é",
            "\u{feff}",
            " ",
            "\n",
            "\r",
            "x",
        ]),
        0..6,
    )
    .prop_map(|parts| parts.concat())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn arbitrary_text_never_panics(text in ".{0,400}") {
        one_line_error(xar::read(&text, "a.xar"), "a.xar")?;
        one_line_error(xap::read(&text, "a.xap"), "a.xap")?;
    }

    #[test]
    fn edited_xar_never_panics(at in 0.0..1.0f64, cut in 0usize..40, noise in xml_noise()) {
        let text = xar_out::write(&timeline(), &xar_out::XarOptions::default()).unwrap();
        let edited = splice(&text, at, cut, &noise);
        one_line_error(xar::read(&edited, "e.xar"), "e.xar")?;
        let edited = splice(XAP, at, cut, &noise);
        one_line_error(xap::read(&edited, "e.xap"), "e.xap")?;
    }

    #[test]
    fn edited_archives_never_panic(flips in prop::collection::vec((0.0..1.0f64, any::<u8>()), 0..8), keep in 0.0..=1.0f64) {
        let mut bytes = cbl::write(&timeline(), "lib", &xar_out::XarOptions::default()).unwrap();
        for (at, value) in flips {
            let i = ((bytes.len() as f64) * at) as usize % bytes.len();
            bytes[i] = value;
        }
        bytes.truncate(((bytes.len() as f64) * keep) as usize);
        one_line_error(archive::read_cbl(&bytes, "e.cbl"), "e.cbl")?;
        one_line_error(archive::read_crg(&bytes, "e.crg"), "e.crg")?;
    }

    #[test]
    fn edited_tars_never_panic(flips in prop::collection::vec((0.0..1.0f64, any::<u8>()), 1..8), keep in 0.5..=1.0f64) {
        let bytes = cbl_with_edited_tar(|tar| {
            for &(at, value) in &flips {
                // Mostly the headers (the first 512 bytes of each entry).
                let i = ((tar.len() as f64) * at) as usize % tar.len();
                let i = if value % 2 == 0 { i - i % 512 + (i % 512) % 160 } else { i };
                tar[i] = value;
            }
            let len = ((tar.len() as f64) * keep) as usize;
            tar.truncate(len);
        });
        one_line_error(archive::read_cbl(&bytes, "t.cbl"), "t.cbl")?;
    }
}
