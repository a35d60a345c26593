//! Foxglove's published JSON schemas of `foxglove.FrameTransforms` and
//! `foxglove.SceneUpdate` (from the foxglove-sdk `schemas/jsonschema`
//! folder), built from their shared parts (time, Vector3, Quaternion, Pose,
//! Color ...). Foxglove recognises the messages by the schema name; the
//! schema text documents the fields for any other reader.

use serde_json::{json, Value};

/// Schema name of the transforms message.
pub const FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
/// Schema name of the 3D scene message.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";

fn object(title: &str, description: &str, properties: Value, required: &[&str]) -> Value {
    json!({"title": title, "description": description, "type": "object", "properties": properties, "required": required})
}

fn num(d: &str) -> Value {
    json!({"type": "number", "description": d})
}

fn time(d: &str) -> Value {
    json!({"type": "object", "title": "time", "properties": {
        "sec": {"type": "integer", "minimum": 0},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
    }, "description": d})
}

fn duration(d: &str) -> Value {
    json!({"type": "object", "title": "duration", "properties": {
        "sec": {"type": "integer"},
        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
    }, "description": d})
}

fn vector3(d: &str) -> Value {
    object(
        "foxglove.Vector3",
        d,
        json!({"x": num("x coordinate length"), "y": num("y coordinate length"), "z": num("z coordinate length")}),
        &["x", "y", "z"],
    )
}

fn point3() -> Value {
    object(
        "foxglove.Point3",
        "A point representing a position in 3D space",
        json!({"x": num("x coordinate position"), "y": num("y coordinate position"), "z": num("z coordinate position")}),
        &["x", "y", "z"],
    )
}

fn quaternion(d: &str) -> Value {
    object(
        "foxglove.Quaternion",
        d,
        json!({"x": num("x value"), "y": num("y value"), "z": num("z value"), "w": num("w value")}),
        &["x", "y", "z", "w"],
    )
}

fn pose(d: &str) -> Value {
    object(
        "foxglove.Pose",
        d,
        json!({
            "position": vector3("Point denoting position in 3D space"),
            "orientation": quaternion("Quaternion denoting orientation in 3D space"),
        }),
        &["position", "orientation"],
    )
}

fn color(d: &str) -> Value {
    object(
        "foxglove.Color",
        d,
        json!({
            "r": num("Red value between 0 and 1"),
            "g": num("Green value between 0 and 1"),
            "b": num("Blue value between 0 and 1"),
            "a": num("Alpha value between 0 and 1"),
        }),
        &["r", "g", "b", "a"],
    )
}

fn array(items: Value, d: &str) -> Value {
    json!({"type": "array", "items": items, "description": d})
}

fn indices() -> Value {
    array(json!({"type": "integer", "minimum": 0}), "Indices into the `points` and `colors` attribute arrays, which can be used to avoid duplicating attribute data.\n\nIf omitted or empty, indexing will not be used. This default behavior is equivalent to specifying [0, 1, ..., N-1] for the indices (where N is the number of `points` provided).")
}

/// `foxglove.FrameTransforms { transforms: [FrameTransform] }`.
pub fn frame_transforms_schema() -> Value {
    let transform = object(
        "foxglove.FrameTransform",
        "A transform between two reference frames in 3D space. The transform defines the position and orientation of a child frame within a parent frame. Foxglove applies the translation first and then the rotation.",
        json!({
            "timestamp": time("Timestamp of transform"),
            "parent_frame_id": {"type": "string", "description": "Name of the parent frame"},
            "child_frame_id": {"type": "string", "description": "Name of the child frame"},
            "translation": vector3("Translation component of the transform, representing the position of the child frame's origin in the parent frame."),
            "rotation": quaternion("Rotation component of the transform, representing the orientation of the child frame in the parent frame"),
        }),
        &["timestamp", "parent_frame_id", "child_frame_id", "translation", "rotation"],
    );
    object(FRAME_TRANSFORMS, "An array of FrameTransform messages", json!({"transforms": array(transform, "Array of transforms")}), &["transforms"])
}

/// A primitive of `pose`, `size` and `color` (cubes and spheres).
fn sized(title: &str, description: &str, pose_d: &str, size_d: &str, color_d: &str) -> Value {
    object(title, description, json!({"pose": pose(pose_d), "size": vector3(size_d), "color": color(color_d)}), &["pose", "size", "color"])
}

fn scene_entity() -> Value {
    let arrow = object(
        "foxglove.ArrowPrimitive",
        "A primitive representing an arrow",
        json!({
            "pose": pose("Position of the arrow's tail and orientation of the arrow. Identity orientation means the arrow points in the +x direction."),
            "shaft_length": num("Length of the arrow shaft"),
            "shaft_diameter": num("Diameter of the arrow shaft"),
            "head_length": num("Length of the arrow head"),
            "head_diameter": num("Diameter of the arrow head"),
            "color": color("Color of the arrow"),
        }),
        &["pose", "shaft_length", "shaft_diameter", "head_length", "head_diameter", "color"],
    );
    let cube = sized(
        "foxglove.CubePrimitive",
        "A primitive representing a cube or rectangular prism",
        "Position of the center of the cube and orientation of the cube",
        "Size of the cube along each axis",
        "Color of the cube",
    );
    let sphere = sized(
        "foxglove.SpherePrimitive",
        "A primitive representing a sphere or ellipsoid",
        "Position of the center of the sphere and orientation of the sphere",
        "Size (diameter) of the sphere along each axis",
        "Color of the sphere",
    );
    let cylinder = object(
        "foxglove.CylinderPrimitive",
        "A primitive representing a cylinder, elliptic cylinder, or truncated cone",
        json!({
            "pose": pose("Position of the center of the cylinder and orientation of the cylinder. The flat face(s) are perpendicular to the z-axis."),
            "size": vector3("Size of the cylinder's bounding box"),
            "bottom_scale": num("0-1, ratio of the diameter of the cylinder's bottom face (min z) to the bottom of the bounding box"),
            "top_scale": num("0-1, ratio of the diameter of the cylinder's top face (max z) to the top of the bounding box"),
            "color": color("Color of the cylinder"),
        }),
        &["pose", "size", "bottom_scale", "top_scale", "color"],
    );
    let line_type = json!({"title": "foxglove.LineType", "description": "Drawing primitive to use for lines", "oneOf": [
        {"title": "LINE_STRIP", "const": 0, "description": "Connected line segments: 0-1, 1-2, ..., (n-1)-n"},
        {"title": "LINE_LOOP", "const": 1, "description": "Closed polygon: 0-1, 1-2, ..., (n-1)-n, n-0"},
        {"title": "LINE_LIST", "const": 2, "description": "Individual line segments: 0-1, 2-3, 4-5, ..."}
    ]});
    let line = object(
        "foxglove.LinePrimitive",
        "A primitive representing a series of points connected by lines",
        json!({
            "type": line_type,
            "pose": pose("Origin of lines relative to reference frame"),
            "thickness": num("Line thickness"),
            "scale_invariant": {"type": "boolean", "description": "Indicates whether `thickness` is a fixed size in screen pixels (true), or specified in world coordinates and scales with distance from the camera (false)"},
            "points": array(point3(), "Points along the line"),
            "color": color("Solid color to use for the whole line. Ignored if `colors` is non-empty."),
            "colors": array(color("A color in RGBA format"), "Per-point colors (if specified, must have the same length as `points`)."),
            "indices": indices(),
        }),
        &["type", "pose", "thickness", "scale_invariant", "points", "color", "colors", "indices"],
    );
    let triangles = object(
        "foxglove.TriangleListPrimitive",
        "A primitive representing a set of triangles or a surface tiled by triangles",
        json!({
            "pose": pose("Origin of triangles relative to reference frame"),
            "points": array(point3(), "Vertices to use for triangles, interpreted as a list of triples (0-1-2, 3-4-5, ...)"),
            "color": color("Solid color to use for the whole shape. One of `color` or `colors` must be provided."),
            "colors": array(color("A color in RGBA format"), "Per-vertex colors (if specified, must have the same length as `points`). One of `color` or `colors` must be provided."),
            "indices": indices(),
        }),
        &["pose", "points", "color", "colors", "indices"],
    );
    let text = object(
        "foxglove.TextPrimitive",
        "A primitive representing a text label",
        json!({
            "pose": pose("Position of the center of the text box and orientation of the text. Identity orientation means the text is oriented in the xy-plane and flows from -x to +x."),
            "billboard": {"type": "boolean", "description": "Whether the text should respect `pose.orientation` (false) or always face the camera (true)"},
            "font_size": num("Font size (height of one line of text)"),
            "scale_invariant": {"type": "boolean", "description": "Indicates whether `font_size` is a fixed size in screen pixels (true), or specified in world coordinates and scales with distance from the camera (false)"},
            "color": color("Color of the text"),
            "text": {"type": "string", "description": "Text"},
        }),
        &["pose", "billboard", "font_size", "scale_invariant", "color", "text"],
    );
    let model = object(
        "foxglove.ModelPrimitive",
        "A primitive representing a 3D model file loaded from an external URL or embedded data",
        json!({
            "pose": pose("Origin of model relative to reference frame"),
            "scale": vector3("Scale factor to apply to the model along each axis"),
            "color": color("Solid color to use for the whole model if `override_color` is true."),
            "override_color": {"type": "boolean", "description": "Whether to use the color specified in `color` instead of any materials embedded in the original model."},
            "url": {"type": "string", "description": "URL pointing to model file. One of `url` or `data` should be provided."},
            "media_type": {"type": "string", "description": "[Media type](https://developer.mozilla.org/en-US/docs/Web/HTTP/Basics_of_HTTP/MIME_types) of embedded model (e.g. `model/gltf-binary`). Required if `data` is provided instead of `url`. Overrides the inferred media type if `url` is provided."},
            "data": {"type": "string", "contentEncoding": "base64", "description": "Embedded model. One of `url` or `data` should be provided. If `data` is provided, `media_type` must be set to indicate the type of the data."},
        }),
        &["pose", "scale", "color", "override_color", "url", "media_type", "data"],
    );
    let key_value = object(
        "foxglove.KeyValuePair",
        "A key with its associated value",
        json!({"key": {"type": "string", "description": "Key"}, "value": {"type": "string", "description": "Value"}}),
        &["key", "value"],
    );
    object(
        "foxglove.SceneEntity",
        "A visual element in a 3D scene. An entity may be composed of multiple primitives which all share the same frame of reference.",
        json!({
            "timestamp": time("Timestamp of the entity"),
            "frame_id": {"type": "string", "description": "Frame of reference"},
            "id": {"type": "string", "description": "Identifier for the entity. A entity will replace any prior entity on the same topic with the same `id`."},
            "lifetime": duration("Length of time (relative to `timestamp`) after which the entity should be automatically removed. Zero value indicates the entity should remain visible until it is replaced or deleted."),
            "frame_locked": {"type": "boolean", "description": "Whether the entity should keep its location in the fixed frame (false) or follow the frame specified in `frame_id` as it moves relative to the fixed frame (true)"},
            "metadata": array(key_value, "Additional user-provided metadata associated with the entity. Keys must be unique."),
            "arrows": array(arrow, "Arrow primitives"),
            "cubes": array(cube, "Cube primitives"),
            "spheres": array(sphere, "Sphere primitives"),
            "cylinders": array(cylinder, "Cylinder primitives"),
            "lines": array(line, "Line primitives"),
            "triangles": array(triangles, "Triangle list primitives"),
            "texts": array(text, "Text primitives"),
            "models": array(model, "Model primitives"),
        }),
        &["timestamp", "frame_id", "id", "lifetime", "frame_locked", "metadata", "arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"],
    )
}

/// `foxglove.SceneUpdate { deletions: [SceneEntityDeletion], entities: [SceneEntity] }`.
pub fn scene_update_schema() -> Value {
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        "Command to remove previously published entities",
        json!({
            "timestamp": time("Timestamp of the deletion. Only matching entities earlier than this timestamp will be deleted."),
            "type": {"title": "foxglove.SceneEntityDeletionType", "description": "Type of deletion action to perform", "oneOf": [
                {"title": "MATCHING_ID", "const": 0, "description": "Delete the existing entity on the same topic that has the provided `id`"},
                {"title": "ALL", "const": 1, "description": "Delete all existing entities on the same topic"}
            ]},
            "id": {"type": "string", "description": "Identifier which must match if `type` is `MATCHING_ID`."},
        }),
        &["timestamp", "type", "id"],
    );
    object(
        SCENE_UPDATE,
        "An update to the entities displayed in a 3D scene",
        json!({
            "deletions": array(deletion, "Scene entities to delete"),
            "entities": array(scene_entity(), "Scene entities to add or replace"),
        }),
        &["deletions", "entities"],
    )
}
