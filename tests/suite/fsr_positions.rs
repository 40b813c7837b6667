//! The foot pressure sensor positions the runtime controller computes the CoP
//! from, against the FSR frames of the NAO V5 URDF
//! (`../shared/reference/nao-v5.urdf`): the URDF's eight
//! `*FSR*_sensor_fixedjoint` joints are composed into the sole frames, and
//! the x the generated script holds for each ALMemory key must match, as
//! must the description's frames (x, y, and z on the sole).

use crate::common;

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Rotation3, Vector3};

/// The script prints 6 significant digits; the URDF gives 0.01 mm.
const TOLERANCE_M: f64 = 5e-6;

/// A link's pose in its parent's frame, from a URDF `<origin>`.
struct Origin {
    parent: String,
    xyz: Vector3<f64>,
    rotation: Matrix3<f64>,
}

fn numbers(text: Option<&str>) -> Vector3<f64> {
    let v: Vec<f64> = text.unwrap_or("0 0 0").split_whitespace().map(|t| t.parse().unwrap()).collect();
    Vector3::new(v[0], v[1], v[2])
}

/// Every joint of the URDF by name, and every child link's origin.
fn joints(urdf: &str) -> (BTreeMap<String, String>, BTreeMap<String, Origin>) {
    let doc = roxmltree::Document::parse(urdf).expect("the URDF parses");
    let mut child_of = BTreeMap::new();
    let mut origins = BTreeMap::new();
    for joint in
        doc.descendants().filter(|n| n.has_tag_name("joint") && n.parent().is_some_and(|p| p.has_tag_name("robot")))
    {
        let name = joint.attribute("name").unwrap().to_string();
        let find = |tag: &str| joint.children().find(|n| n.has_tag_name(tag));
        let parent = find("parent").unwrap().attribute("link").unwrap().to_string();
        let child = find("child").unwrap().attribute("link").unwrap().to_string();
        let origin = find("origin");
        let rpy = numbers(origin.and_then(|o| o.attribute("rpy")));
        let rotation = *Rotation3::from_euler_angles(rpy.x, rpy.y, rpy.z).matrix();
        origins
            .insert(child.clone(), Origin { parent, xyz: numbers(origin.and_then(|o| o.attribute("xyz"))), rotation });
        child_of.insert(name, child);
    }
    (child_of, origins)
}

/// `link`'s position and orientation in the frame of its ancestor `root`.
fn pose_in(origins: &BTreeMap<String, Origin>, link: &str, root: &str) -> (Vector3<f64>, Matrix3<f64>) {
    let (mut p, mut r) = (Vector3::zeros(), Matrix3::identity());
    let mut at = link.to_string();
    while at != root {
        let o = origins.get(&at).unwrap_or_else(|| panic!("`{link}` does not hang from `{root}`"));
        p = o.xyz + o.rotation * p;
        r = o.rotation * r;
        at = o.parent.clone();
    }
    (p, r)
}

#[test]
#[cfg_attr(not(stsc_reference), ignore = "needs ../shared/reference/nao-v5.urdf")]
fn controller_sensor_positions_are_the_urdf_fsr_frames() {
    let path = common::reference("nao-v5.urdf");
    let (child_of, origins) = joints(&std::fs::read_to_string(path).unwrap());

    // Each FSR in the frame of its foot's sole (the URDF's `l_sole` and
    // `r_sole`, below the ankle axes), by the ALMemory key the sensor has.
    let mut urdf: BTreeMap<String, Vector3<f64>> = BTreeMap::new();
    for (joint, link) in child_of.iter().filter(|(j, _)| j.contains("/FSR/") && j.ends_with("_sensor_fixedjoint")) {
        let (foot, place) = joint.trim_end_matches("_sensor_fixedjoint").split_once("/FSR/").unwrap();
        let sole = if foot == "LFoot" { "l_sole" } else { "r_sole" };
        let ankle = &origins[sole].parent;
        let (p_fsr, _) = pose_in(&origins, link, ankle);
        let (p_sole, r_sole) = pose_in(&origins, sole, ankle);
        let key = format!("Device/SubDeviceList/{foot}/FSR/{place}/Sensor/Value");
        urdf.insert(key, r_sole.transpose() * (p_fsr - p_sole));
    }
    assert_eq!(urdf.len(), 8, "the URDF has eight FSR frames: {:?}", urdf.keys());
    for (key, p) in &urdf {
        assert!(p.z.abs() < TOLERANCE_M, "{key} is {} mm off the sole plane", p.z * 1000.0);
    }

    // What a generated script holds: the runtime controller's
    // CONTROLLER_FSR_KEYS and its data's `fsr_x_m`, in the same order.
    let out = assert_cmd::Command::cargo_bin("stsc")
        .unwrap()
        .args(["compile", "--chair", "11", "-q", "-o", "-"])
        .assert()
        .success();
    let script = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    let block = |name: &str| -> String {
        let start = script.find(&format!("{name} = [")).unwrap_or_else(|| panic!("the script defines {name}"));
        let rest = &script[start + name.len() + 4..];
        rest[..rest.find(']').unwrap()].to_string()
    };
    let keys: Vec<String> = block("CONTROLLER_FSR_KEYS")
        .split(',')
        .map(|k| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty())
        .collect();
    let controller = stsc::read::controller::from_python(&script, "stand.py").unwrap().unwrap();
    let xs: Vec<f64> = controller.fsr_x_m.to_vec();
    assert_eq!(keys.len(), 8, "{keys:?}");
    assert_eq!(keys.len(), xs.len());
    for (key, x) in keys.iter().zip(&xs) {
        let p = urdf.get(key).unwrap_or_else(|| panic!("the URDF has no FSR for `{key}`"));
        assert!((x - p.x).abs() < TOLERANCE_M, "{key}: the script has x = {x} m, the URDF {} m", p.x);
    }

    // The description the controller takes them from: x, y and the sole plane.
    let nao = stsc::robot::Robot::nao_v5();
    for (side, foot) in [("L", "LFoot"), ("R", "RFoot")] {
        let sole = nao.frames.iter().find(|f| f.name == format!("{}_sole", side.to_lowercase())).unwrap();
        for (short, place) in [("FL", "FrontLeft"), ("FR", "FrontRight"), ("RL", "RearLeft"), ("RR", "RearRight")] {
            let frame = nao.frames.iter().find(|f| f.name == format!("{side}Fsr{short}")).unwrap();
            assert_eq!(frame.link, sole.link, "{side}Fsr{short} hangs from the ankle link");
            let p = frame.origin_m - sole.origin_m;
            let want = urdf[&format!("Device/SubDeviceList/{foot}/FSR/{place}/Sensor/Value")];
            assert!((p - want).amax() < TOLERANCE_M, "{side}Fsr{short}: description {p:?}, URDF {want:?}");
        }
    }
}
