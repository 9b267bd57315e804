//! JSON schemas of the channels (schema encoding `jsonschema`). `foxglove.SceneUpdate` is
//! Foxglove's published schema cut down to the fields fonav writes, with their names, types and
//! nesting as published, so Foxglove's 3D panel takes the messages with no set-up; the kinds of
//! primitive fonav does not draw stay as arrays whose items are only named. `fonav.Command` and
//! `fonav.Latency` are fonav's own small plot topics.

use serde_json::{Value, json};

/// Schema name of the scene and map topics.
pub(crate) const SCENE_UPDATE: &str = "foxglove.SceneUpdate";
/// Schema name of the command topics.
pub(crate) const COMMAND: &str = "fonav.Command";
/// Schema name of the latency topics.
pub(crate) const LATENCY: &str = "fonav.Latency";

fn object(title: &str, description: &str, properties: Value) -> Value {
    let required: Vec<Value> = properties
        .as_object()
        .map(|p| p.keys().map(|k| Value::String(k.clone())).collect())
        .unwrap_or_default();
    json!({
        "title": title,
        "description": description,
        "type": "object",
        "properties": properties,
        "required": required,
    })
}

fn number(description: &str) -> Value {
    json!({ "type": "number", "description": description })
}

fn array_of(items: Value, description: &str) -> Value {
    json!({ "type": "array", "items": items, "description": description })
}

/// `time` (`foxglove.Time`): unsigned seconds and nanoseconds.
fn time(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "time",
        "properties": {
            "sec": { "type": "integer", "minimum": 0 },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "description": description,
    })
}

fn duration(description: &str) -> Value {
    json!({
        "type": "object",
        "title": "duration",
        "properties": {
            "sec": { "type": "integer" },
            "nsec": { "type": "integer", "minimum": 0, "maximum": 999_999_999 }
        },
        "description": description,
    })
}

fn xyz(title: &str, description: &str) -> Value {
    object(
        title,
        description,
        json!({
            "x": number("x component"),
            "y": number("y component"),
            "z": number("z component"),
        }),
    )
}

fn pose(description: &str) -> Value {
    let quaternion = object(
        "foxglove.Quaternion",
        "Quaternion denoting orientation in 3D space",
        json!({
            "x": number("x value"),
            "y": number("y value"),
            "z": number("z value"),
            "w": number("w value"),
        }),
    );
    object(
        "foxglove.Pose",
        description,
        json!({
            "position": xyz("foxglove.Vector3", "Point denoting position in 3D space"),
            "orientation": quaternion,
        }),
    )
}

fn color(description: &str) -> Value {
    object(
        "foxglove.Color",
        description,
        json!({
            "r": number("Red value between 0 and 1"),
            "g": number("Green value between 0 and 1"),
            "b": number("Blue value between 0 and 1"),
            "a": number("Alpha value between 0 and 1"),
        }),
    )
}

fn arrow() -> Value {
    object(
        "foxglove.ArrowPrimitive",
        "An arrow",
        json!({
            "pose": pose("Position of the arrow's tail and its orientation (+x: the arrow's direction)"),
            "shaft_length": number("Length of the shaft"),
            "shaft_diameter": number("Diameter of the shaft"),
            "head_length": number("Length of the head"),
            "head_diameter": number("Diameter of the head"),
            "color": color("Color of the arrow"),
        }),
    )
}

fn cylinder() -> Value {
    object(
        "foxglove.CylinderPrimitive",
        "A cylinder or elliptic cylinder",
        json!({
            "pose": pose("Position of the centre and orientation (flat faces perpendicular to z)"),
            "size": xyz("foxglove.Vector3", "Size of the bounding box"),
            "bottom_scale": number("0-1, ratio of the bottom face's diameter to the bounding box's"),
            "top_scale": number("0-1, ratio of the top face's diameter to the bounding box's"),
            "color": color("Color of the cylinder"),
        }),
    )
}

fn line() -> Value {
    let line_type = json!({
        "title": "foxglove.LineType",
        "description": "How the points are joined",
        "oneOf": [
            { "title": "LINE_STRIP", "const": 0, "description": "0-1, 1-2, ..., (n-1)-n" },
            { "title": "LINE_LOOP", "const": 1, "description": "0-1, 1-2, ..., (n-1)-n, n-0" },
            { "title": "LINE_LIST", "const": 2, "description": "0-1, 2-3, 4-5, ..." }
        ]
    });
    object(
        "foxglove.LinePrimitive",
        "Points joined by lines",
        json!({
            "type": line_type,
            "pose": pose("Origin of the points in the frame"),
            "thickness": number("Line thickness"),
            "scale_invariant": { "type": "boolean", "description": "Thickness in pixels (true) or metres (false)" },
            "points": array_of(xyz("foxglove.Point3", "A point in 3D space"), "Points along the line"),
            "color": color("Color of the whole line, unless `colors` is non-empty"),
            "colors": array_of(color("A color in RGBA format"), "Per-point colors (empty here)"),
            "indices": array_of(json!({ "type": "integer", "minimum": 0 }), "Indices into `points` (empty here)"),
        }),
    )
}

/// An array of a primitive kind fonav never writes (always empty).
fn unused(title: &str) -> Value {
    array_of(
        json!({ "title": title, "type": "object" }),
        "Not used by fonav (always empty)",
    )
}

fn entity() -> Value {
    let pair = object(
        "foxglove.KeyValuePair",
        "A key with its value",
        json!({
            "key": { "type": "string", "description": "Key" },
            "value": { "type": "string", "description": "Value" },
        }),
    );
    object(
        "foxglove.SceneEntity",
        "A visual element of the scene",
        json!({
            "timestamp": time("Timestamp of the entity"),
            "frame_id": { "type": "string", "description": "Frame of reference" },
            "id": { "type": "string", "description": "Identifier; replaces any prior entity with the same id" },
            "lifetime": duration("Time after `timestamp` until removal; zero: until replaced"),
            "frame_locked": { "type": "boolean", "description": "Whether the entity follows its frame" },
            "metadata": array_of(pair, "Additional metadata"),
            "arrows": array_of(arrow(), "Arrow primitives"),
            "cubes": unused("foxglove.CubePrimitive"),
            "spheres": unused("foxglove.SpherePrimitive"),
            "cylinders": array_of(cylinder(), "Cylinder primitives"),
            "lines": array_of(line(), "Line primitives"),
            "triangles": unused("foxglove.TriangleListPrimitive"),
            "texts": unused("foxglove.TextPrimitive"),
            "models": unused("foxglove.ModelPrimitive"),
        }),
    )
}

/// `foxglove.SceneUpdate`.
pub(crate) fn scene_update() -> Value {
    let deletion_type = json!({
        "title": "foxglove.SceneEntityDeletionType",
        "description": "Type of deletion",
        "oneOf": [
            { "title": "MATCHING_ID", "const": 0, "description": "Delete the entity with `id`" },
            { "title": "ALL", "const": 1, "description": "Delete every entity on the topic" }
        ]
    });
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        "Removes entities",
        json!({
            "timestamp": time("Only matching entities earlier than this are deleted"),
            "type": deletion_type,
            "id": { "type": "string", "description": "Identifier, for MATCHING_ID" },
        }),
    );
    let mut s = object(
        SCENE_UPDATE,
        "An update to the entities displayed in a 3D scene",
        json!({
            "deletions": array_of(deletion, "Entities to delete (none here)"),
            "entities": array_of(entity(), "Entities to add or replace"),
        }),
    );
    s["$comment"] =
        json!("Foxglove's published foxglove.SceneUpdate, cut to the fields fonav writes");
    s
}

/// `fonav.Command`.
pub(crate) fn command() -> Value {
    object(
        COMMAND,
        "The command a robot's base applied over one tick",
        json!({
            "timestamp": time("Simulated time the command started"),
            "v": number("Linear speed, m/s"),
            "omega": number("Angular speed, rad/s"),
        }),
    )
}

/// `fonav.Latency`.
pub(crate) fn latency() -> Value {
    object(
        LATENCY,
        "A wall-clock duration of one stage in one tick",
        json!({
            "timestamp": time("Simulated time of the tick"),
            "ms": number("Milliseconds"),
        }),
    )
}
