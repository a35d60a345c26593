//! Foxglove's published JSON schemas of `foxglove.FrameTransforms` and
//! `foxglove.SceneUpdate`, vendored unchanged in `log/foxglove/` (source
//! commit and MIT licence noted there) and embedded at compile time.
//! Foxglove recognises the messages by the schema name; the schema text
//! documents the fields for any other reader.

/// Schema name of the transforms message.
pub const FRAME_TRANSFORMS: &str = "foxglove.FrameTransforms";
/// Schema name of the 3D scene message.
pub const SCENE_UPDATE: &str = "foxglove.SceneUpdate";

/// The JSON schema of [`FRAME_TRANSFORMS`], as Foxglove publishes it.
pub const FRAME_TRANSFORMS_SCHEMA: &str = include_str!("foxglove/FrameTransforms.json");
/// The JSON schema of [`SCENE_UPDATE`], as Foxglove publishes it.
pub const SCENE_UPDATE_SCHEMA: &str = include_str!("foxglove/SceneUpdate.json");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vendored_schemas_are_json_objects_titled_with_their_names() {
        for (name, text) in [(FRAME_TRANSFORMS, FRAME_TRANSFORMS_SCHEMA), (SCENE_UPDATE, SCENE_UPDATE_SCHEMA)] {
            let v: serde_json::Value = serde_json::from_str(text).expect("vendored schema is JSON");
            assert_eq!(v["title"], name);
            assert_eq!(v["type"], "object");
        }
    }
}
