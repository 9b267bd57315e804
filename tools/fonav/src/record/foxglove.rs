//! The Foxglove message types a recording writes, as JSON: the fields of `foxglove.SceneUpdate`
//! and its parts that fonav uses, named and shaped as Foxglove publishes them (see
//! [`super::schemas`]). Every field the published schema requires is written, the primitive
//! kinds fonav does not draw as empty arrays, so each message is valid against the full schema.

use serde::Serialize;

/// `foxglove.Time` / `time`: seconds and nanoseconds since the episode's start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub(crate) struct Time {
    pub(crate) sec: u32,
    pub(crate) nsec: u32,
}

impl Time {
    /// The time `ns` nanoseconds after the start.
    pub(crate) fn from_ns(ns: u64) -> Self {
        Self {
            sec: u32::try_from(ns / 1_000_000_000).unwrap_or(u32::MAX),
            nsec: (ns % 1_000_000_000) as u32,
        }
    }
}

/// `duration`: zero means "until replaced".
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub(crate) struct Duration {
    pub(crate) sec: i32,
    pub(crate) nsec: u32,
}

/// `foxglove.Vector3` (also `foxglove.Point3`, which has the same fields).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Vector3 {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
}

/// `foxglove.Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Quaternion {
    pub(crate) x: f64,
    pub(crate) y: f64,
    pub(crate) z: f64,
    pub(crate) w: f64,
}

/// `foxglove.Pose`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Pose {
    pub(crate) position: Vector3,
    pub(crate) orientation: Quaternion,
}

impl Pose {
    /// At (x, y, z), turned by `yaw` about +z.
    pub(crate) fn planar(x: f64, y: f64, z: f64, yaw: f64) -> Self {
        let (s, c) = (yaw / 2.0).sin_cos();
        Self {
            position: Vector3 { x, y, z },
            orientation: Quaternion {
                x: 0.0,
                y: 0.0,
                z: s,
                w: c,
            },
        }
    }
}

/// `foxglove.Color`, each part in [0, 1].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct Color {
    pub(crate) r: f64,
    pub(crate) g: f64,
    pub(crate) b: f64,
    pub(crate) a: f64,
}

impl Color {
    /// From 8-bit RGB and an alpha in [0, 1].
    pub(crate) fn rgb8(r: u8, g: u8, b: u8, a: f64) -> Self {
        let f = |v: u8| f64::from(v) / 255.0;
        Self {
            r: f(r),
            g: f(g),
            b: f(b),
            a,
        }
    }
}

/// `foxglove.ArrowPrimitive`: tail at `pose`, pointing along its +x.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct ArrowPrimitive {
    pub(crate) pose: Pose,
    pub(crate) shaft_length: f64,
    pub(crate) shaft_diameter: f64,
    pub(crate) head_length: f64,
    pub(crate) head_diameter: f64,
    pub(crate) color: Color,
}

/// `foxglove.CylinderPrimitive`: `size` is the bounding box (x, y diameters, z height).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct CylinderPrimitive {
    pub(crate) pose: Pose,
    pub(crate) size: Vector3,
    pub(crate) bottom_scale: f64,
    pub(crate) top_scale: f64,
    pub(crate) color: Color,
}

impl CylinderPrimitive {
    /// An upright elliptic cylinder standing on z = `z0`, `height` tall.
    pub(crate) fn upright(
        centre: (f64, f64),
        diameters: (f64, f64),
        yaw: f64,
        z0: f64,
        height: f64,
        color: Color,
    ) -> Self {
        Self {
            pose: Pose::planar(centre.0, centre.1, z0 + height / 2.0, yaw),
            size: Vector3 {
                x: diameters.0,
                y: diameters.1,
                z: height,
            },
            bottom_scale: 1.0,
            top_scale: 1.0,
            color,
        }
    }
}

/// `foxglove.LineType`: `LINE_STRIP` = 0, `LINE_LOOP` = 1 (`LINE_LIST` = 2 is unused).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LineType {
    Strip,
    Loop,
}

impl Serialize for LineType {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(match self {
            Self::Strip => 0,
            Self::Loop => 1,
        })
    }
}

/// `foxglove.LinePrimitive` with one colour (`colors` and `indices` empty).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct LinePrimitive {
    #[serde(rename = "type")]
    pub(crate) kind: LineType,
    pub(crate) pose: Pose,
    pub(crate) thickness: f64,
    pub(crate) scale_invariant: bool,
    pub(crate) points: Vec<Vector3>,
    pub(crate) color: Color,
    pub(crate) colors: [Color; 0],
    pub(crate) indices: [u32; 0],
}

impl LinePrimitive {
    /// Points at height `z`, `thickness` metres wide, in the map frame.
    pub(crate) fn planar(
        kind: LineType,
        points: impl IntoIterator<Item = (f64, f64)>,
        z: f64,
        thickness: f64,
        color: Color,
    ) -> Self {
        Self {
            kind,
            pose: Pose::planar(0.0, 0.0, 0.0, 0.0),
            thickness,
            scale_invariant: false,
            points: points
                .into_iter()
                .map(|(x, y)| Vector3 { x, y, z })
                .collect(),
            color,
            colors: [],
            indices: [],
        }
    }
}

/// `foxglove.KeyValuePair`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct KeyValuePair {
    pub(crate) key: String,
    pub(crate) value: String,
}

/// No primitive of this kind (the kinds fonav does not draw).
type None0 = [(); 0];

/// `foxglove.SceneEntity`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct SceneEntity {
    pub(crate) timestamp: Time,
    pub(crate) frame_id: &'static str,
    pub(crate) id: String,
    pub(crate) lifetime: Duration,
    pub(crate) frame_locked: bool,
    pub(crate) metadata: Vec<KeyValuePair>,
    pub(crate) arrows: Vec<ArrowPrimitive>,
    pub(crate) cubes: None0,
    pub(crate) spheres: None0,
    pub(crate) cylinders: Vec<CylinderPrimitive>,
    pub(crate) lines: Vec<LinePrimitive>,
    pub(crate) triangles: None0,
    pub(crate) texts: None0,
    pub(crate) models: None0,
}

/// The frame every entity is in.
pub(crate) const FRAME: &str = "map";

impl SceneEntity {
    /// An empty entity `id` in the map frame at `timestamp`, shown until replaced.
    pub(crate) fn new(id: impl Into<String>, timestamp: Time) -> Self {
        Self {
            timestamp,
            frame_id: FRAME,
            id: id.into(),
            lifetime: Duration::default(),
            frame_locked: false,
            metadata: Vec::new(),
            arrows: Vec::new(),
            cubes: [],
            spheres: [],
            cylinders: Vec::new(),
            lines: Vec::new(),
            triangles: [],
            texts: [],
            models: [],
        }
    }

    /// Adds a metadata pair (keys must be unique).
    pub(crate) fn with_meta(mut self, key: &str, value: impl ToString) -> Self {
        self.metadata.push(KeyValuePair {
            key: key.into(),
            value: value.to_string(),
        });
        self
    }
}

/// `foxglove.SceneUpdate`: the entities given replace those with the same id; fonav sends a
/// fixed set of ids per episode (an absent person or a robot without a plan is an empty
/// entity), so it never needs deletions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub(crate) struct SceneUpdate {
    pub(crate) deletions: [(); 0],
    pub(crate) entities: Vec<SceneEntity>,
}

/// `fonav.Command`: a robot's command, for the Plot panel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct CommandMsg {
    pub(crate) timestamp: Time,
    /// Linear speed, m/s.
    pub(crate) v: f64,
    /// Angular speed, rad/s.
    pub(crate) omega: f64,
}

/// `fonav.Latency`: one wall-clock duration, for the Plot panel.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub(crate) struct LatencyMsg {
    pub(crate) timestamp: Time,
    /// Milliseconds.
    pub(crate) ms: f64,
}
