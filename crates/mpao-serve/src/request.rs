//! The requests' JSON, each field checked as the CLI checks a camera frame's files, and the
//! errors a request gets: a status and the message the CLI would print.

use base64::Engine;
use mpao_render::view_files::{camera_from_json, frame_from_png, FrameFiles};
use serde::Deserialize;

/// An error answer: the HTTP status and what is wrong, naming the field.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ApiError {
    /// HTTP status code.
    pub status: u16,
    /// The message (as the CLI would print it).
    pub message: String,
}

impl ApiError {
    /// A 400: the request is malformed.
    pub fn bad_request(message: impl Into<String>) -> Self {
        Self::new(400, message)
    }

    /// An error with `status` and `message`.
    pub fn new(status: u16, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }
}

/// `error` and every cause below it, joined as the CLI prints them (`a: b: c`).
pub fn error_chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let part = cause.to_string();
        if !text.ends_with(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
        source = cause.source();
    }
    text
}

/// `POST /v1/detect`'s body: the frame fields both routes take.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameRequest {
    /// The RGB image: a base64 8-bit RGB PNG.
    pub rgb_png: String,
    /// The depth image: a base64 16-bit greyscale PNG in millimetres (0: nothing seen).
    pub depth_png: String,
    /// The camera, as a camera file holds it (intrinsics, `scene_from_camera` in a floor frame).
    pub camera: serde_json::Value,
    /// The target pixel `[u, v]`; default: the camera's `handle_pixel`.
    #[serde(default)]
    pub pixel: Option<[f64; 2]>,
}

/// `POST /v1/plan`'s body: [`FrameRequest`]'s fields and `max_tries` (serde's
/// `deny_unknown_fields` does not combine with `flatten`, so the fields are spelled out).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanRequest {
    /// See [`FrameRequest::rgb_png`].
    pub rgb_png: String,
    /// See [`FrameRequest::depth_png`].
    pub depth_png: String,
    /// See [`FrameRequest::camera`].
    pub camera: serde_json::Value,
    /// See [`FrameRequest::pixel`].
    #[serde(default)]
    pub pixel: Option<[f64; 2]>,
    /// Tries before giving up (1 … the size of Θ; default 100).
    #[serde(default)]
    pub max_tries: Option<usize>,
}

impl PlanRequest {
    /// The frame and the tries asked for (checked against 1 … the size of Θ).
    pub fn split(self) -> Result<(FrameRequest, usize), ApiError> {
        let size = mpao_search::theta::SIZE;
        let tries = self.max_tries.unwrap_or(100);
        if !(1..=size).contains(&tries) {
            return Err(ApiError::bad_request(format!(
                "max_tries: {tries} is not in 1…{size}"
            )));
        }
        let frame = FrameRequest {
            rgb_png: self.rgb_png,
            depth_png: self.depth_png,
            camera: self.camera,
            pixel: self.pixel,
        };
        Ok((frame, tries))
    }
}

/// Parses a body as `T`, the JSON error naming the line, column and field.
pub fn parse_body<T: serde::de::DeserializeOwned>(body: &[u8]) -> Result<T, ApiError> {
    serde_json::from_slice(body).map_err(|e| ApiError::bad_request(format!("request body: {e}")))
}

impl FrameRequest {
    /// The frame's camera and images, decoded and checked, and the target pixel asked for (the
    /// detectors check it against the image).
    pub fn decode(self) -> Result<(FrameFiles, Option<[f64; 2]>), ApiError> {
        let (camera, marked) = camera_from_json(self.camera, "camera")
            .map_err(|e| ApiError::bad_request(error_chain(&e)))?;
        let rgb = base64_field(&self.rgb_png, "rgb_png")?;
        let depth = base64_field(&self.depth_png, "depth_png")?;
        let files = frame_from_png(camera, marked, &rgb, &depth)
            .map_err(|e| ApiError::bad_request(error_chain(&e)))?;
        Ok((files, self.pixel))
    }
}

/// The bytes a base64 field holds.
fn base64_field(text: &str, field: &str) -> Result<Vec<u8>, ApiError> {
    base64::engine::general_purpose::STANDARD
        .decode(text)
        .map_err(|e| ApiError::bad_request(format!("{field}: not base64 ({e})")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_fields_and_bad_json_are_refused_naming_them() {
        let e =
            parse_body::<PlanRequest>(br#"{"rgb_png":"","depth_png":"","camera":{},"colour":1}"#)
                .unwrap_err();
        assert_eq!(e.status, 400);
        assert!(
            e.message.contains("unknown field `colour`"),
            "{}",
            e.message
        );
        let e = parse_body::<PlanRequest>(b"{\"rgb_png\": ").unwrap_err();
        assert!(e.message.starts_with("request body: EOF"), "{}", e.message);
    }

    #[test]
    fn max_tries_outside_theta_is_refused() {
        let r: PlanRequest =
            parse_body(br#"{"rgb_png":"","depth_png":"","camera":{},"max_tries":0}"#).unwrap();
        assert_eq!(
            r.split().unwrap_err().message,
            "max_tries: 0 is not in 1…7040"
        );
    }

    #[test]
    fn a_camera_without_its_fields_names_them() {
        let r: FrameRequest =
            parse_body(br#"{"rgb_png":"","depth_png":"","camera":{"width":4}}"#).unwrap();
        let e = r.decode().unwrap_err();
        assert!(
            e.message.starts_with("camera: not a camera file's fields"),
            "{}",
            e.message
        );
        assert!(
            e.message.contains("missing field `height`"),
            "{}",
            e.message
        );
    }
}
