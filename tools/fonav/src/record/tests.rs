use super::foxglove::{SceneUpdate, Time};
use super::{scene, schemas};
use fonav_shared_types::Pose;
use serde_json::{Value, json};

/// Every key a schema object requires is in `v`, recursively (properties and array items).
fn conforms(schema: &Value, v: &Value, at: &str) {
    if let Some(required) = schema["required"].as_array() {
        for key in required {
            let key = key.as_str().unwrap();
            assert!(v.get(key).is_some(), "{at}: missing `{key}` in {v}");
        }
    }
    if let (Some(props), Some(obj)) = (schema["properties"].as_object(), v.as_object()) {
        for (k, sub) in obj {
            let s = props
                .get(k)
                .unwrap_or_else(|| panic!("{at}: `{k}` is not in the schema"));
            conforms(s, sub, &format!("{at}.{k}"));
        }
    }
    match schema["type"].as_str() {
        Some("array") => {
            for (i, item) in v.as_array().expect("an array").iter().enumerate() {
                conforms(&schema["items"], item, &format!("{at}[{i}]"));
            }
        }
        Some("number") => assert!(v.is_number(), "{at}: {v} is not a number"),
        Some("integer") => assert!(v.is_u64() || v.is_i64(), "{at}: {v} is not an integer"),
        Some("boolean") => assert!(v.is_boolean(), "{at}: {v} is not a boolean"),
        Some("string") => assert!(v.is_string(), "{at}: {v} is not a string"),
        _ => {}
    }
}

#[test]
fn a_robot_entity_is_a_cylinder_and_a_heading_arrow_in_the_map_frame() {
    let pose = Pose {
        x: 1.5,
        y: -2.0,
        theta: std::f64::consts::FRAC_PI_2,
    };
    let t = Time::from_ns(1_200_000_000);
    let e = serde_json::to_value(scene::robot(1, &pose, 0.25, t)).unwrap();
    assert_eq!(e["id"], "robot/1");
    assert_eq!(e["frame_id"], "map");
    assert_eq!(e["timestamp"], json!({ "sec": 1, "nsec": 200_000_000 }));
    assert_eq!(e["lifetime"], json!({ "sec": 0, "nsec": 0 }));
    let body = &e["cylinders"][0];
    assert_eq!(
        body["pose"]["position"],
        json!({ "x": 1.5, "y": -2.0, "z": 0.2 })
    );
    assert_eq!(body["size"], json!({ "x": 0.5, "y": 0.5, "z": 0.4 }));
    assert_eq!(body["bottom_scale"], 1.0);
    // Robot 1's colour, opaque enough to see.
    assert_eq!(body["color"]["g"], 160.0 / 255.0);
    let arrow = &e["arrows"][0];
    let q = &arrow["pose"]["orientation"];
    let h = std::f64::consts::FRAC_PI_4;
    assert_eq!((q["x"].as_f64(), q["y"].as_f64()), (Some(0.0), Some(0.0)));
    assert!((q["z"].as_f64().unwrap() - h.sin()).abs() < 1e-12, "{q}");
    assert!((q["w"].as_f64().unwrap() - h.cos()).abs() < 1e-12, "{q}");
    assert_eq!(arrow["shaft_length"], 1.4 * 0.25);
    for empty in ["cubes", "spheres", "lines", "triangles", "texts", "models"] {
        assert_eq!(e[empty], json!([]), "{empty}");
    }
    // The message it goes out in conforms to the schema the channel carries.
    let update = SceneUpdate {
        deletions: [],
        entities: vec![scene::robot(1, &pose, 0.25, t)],
    };
    let schema = schemas::scene_update();
    assert_eq!(schema["title"], "foxglove.SceneUpdate");
    conforms(
        &schema,
        &serde_json::to_value(update).unwrap(),
        "SceneUpdate",
    );
}

#[test]
fn times_split_into_seconds_and_nanoseconds() {
    assert_eq!(Time::from_ns(0), Time { sec: 0, nsec: 0 });
    assert_eq!(
        Time::from_ns(37 * 200_000_000),
        Time {
            sec: 7,
            nsec: 400_000_000
        }
    );
}

#[test]
fn the_plot_schemas_name_their_fields() {
    for (s, name, fields) in [
        (
            schemas::command(),
            "fonav.Command",
            &["omega", "timestamp", "v"][..],
        ),
        (
            schemas::latency(),
            "fonav.Latency",
            &["ms", "timestamp"][..],
        ),
    ] {
        assert_eq!(s["title"], name);
        assert_eq!(s["required"], json!(fields));
    }
}
