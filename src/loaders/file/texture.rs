//! A scene file's textures: `[object.texture]` and
//! `[object.emissive_texture]`, an image file (PNG or JPEG, relative to the
//! scene file) with glTF's sampler, coordinate set and transform, as
//! docs/scene-format.md ("Textures") describes. The same semantics as a
//! glTF texture: see [`crate::scene::texture`].

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Vec2;
use serde::Deserialize;

use super::values::Scale2;
use crate::input::{decode_image, read_inside_once, FileAccess, FileId};
use crate::scene::texture::{
    BorderColour, Filter, Sampler, Texture, TextureImage, TextureTransform, Wrap,
    MAX_TEXCOORD_SETS, MAX_TEXTURE_SIDE,
};

/// `[object.texture]` or `[object.emissive_texture]`.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct TextureTable {
    image: Option<PathBuf>,
    mag_filter: Option<String>,
    min_filter: Option<String>,
    wrap: Option<String>,
    wrap_s: Option<String>,
    wrap_t: Option<String>,
    texcoord: Option<usize>,
    #[serde(default, deserialize_with = "super::values::exact_opt")]
    offset: Option<[f32; 2]>,
    rotation: Option<f32>,
    scale: Option<Scale2>,
    srgb: Option<bool>,
    border_colour: Option<String>,
}

/// GL's names without `GL_`, lower case, `-` or `_` between words.
fn canonical(name: &str) -> String {
    let lower = name.trim().to_ascii_lowercase().replace('-', "_");
    lower.strip_prefix("gl_").unwrap_or(&lower).to_string()
}

fn mag_filter(name: &str) -> Result<Filter, String> {
    match canonical(name).as_str() {
        "nearest" => Ok(Filter::Nearest),
        "linear" => Ok(Filter::Linear),
        _ => Err(format!(
            "unknown mag_filter {name:?} (expected nearest or linear)"
        )),
    }
}

/// A minification filter: within a level, and between levels (`None`: the
/// base level only).
fn min_filter(name: &str) -> Result<(Filter, Option<Filter>), String> {
    use Filter::{Linear, Nearest};
    match canonical(name).as_str() {
        "nearest" => Ok((Nearest, None)),
        "linear" => Ok((Linear, None)),
        "nearest_mipmap_nearest" => Ok((Nearest, Some(Nearest))),
        "linear_mipmap_nearest" => Ok((Linear, Some(Nearest))),
        "nearest_mipmap_linear" => Ok((Nearest, Some(Linear))),
        "linear_mipmap_linear" => Ok((Linear, Some(Linear))),
        _ => Err(format!(
            "unknown min_filter {name:?} (expected nearest, linear, nearest_mipmap_nearest, \
             linear_mipmap_nearest, nearest_mipmap_linear or linear_mipmap_linear)"
        )),
    }
}

fn wrap(key: &str, name: &str) -> Result<Wrap, String> {
    match canonical(name).as_str() {
        "repeat" => Ok(Wrap::Repeat),
        "clamp_to_edge" | "clamp" => Ok(Wrap::ClampToEdge),
        "mirrored_repeat" | "mirror" => Ok(Wrap::MirroredRepeat),
        // The border colour is set from border_colour afterwards.
        "clamp_to_border" => Ok(Wrap::ClampToBorder(BorderColour::default())),
        _ => Err(format!(
            "unknown {key} {name:?} (expected repeat, clamp_to_edge, mirrored_repeat or clamp_to_border)"
        )),
    }
}

impl TextureTable {
    /// The sampler, coordinate set and transform the table gives, glTF's
    /// defaults (and shadelab's filters) for what it leaves out.
    fn settings(&self) -> Result<(Sampler, usize, TextureTransform), String> {
        let mut sampler = Sampler::default();
        if let Some(m) = &self.mag_filter {
            sampler.mag_filter = mag_filter(m)?;
        }
        if let Some(m) = &self.min_filter {
            (sampler.min_filter, sampler.mipmap) = min_filter(m)?;
        }
        if self.wrap.is_some() && (self.wrap_s.is_some() || self.wrap_t.is_some()) {
            return Err("give wrap or wrap_s/wrap_t, not both".into());
        }
        if let Some(w) = &self.wrap {
            sampler.wrap_s = wrap("wrap", w)?;
            sampler.wrap_t = sampler.wrap_s;
        }
        if let Some(w) = &self.wrap_s {
            sampler.wrap_s = wrap("wrap_s", w)?;
        }
        if let Some(w) = &self.wrap_t {
            sampler.wrap_t = wrap("wrap_t", w)?;
        }
        if let Some(name) = &self.border_colour {
            let colour = match canonical(name).as_str() {
                "transparent_black" => BorderColour::TransparentBlack,
                "opaque_black" | "black" => BorderColour::OpaqueBlack,
                "opaque_white" | "white" => BorderColour::OpaqueWhite,
                _ => {
                    return Err(format!(
                        "unknown border_colour {name:?} (expected transparent_black, opaque_black or opaque_white)"
                    ))
                }
            };
            let mut clamped = false;
            for w in [&mut sampler.wrap_s, &mut sampler.wrap_t] {
                if let Wrap::ClampToBorder(c) = w {
                    *c = colour;
                    clamped = true;
                }
            }
            if !clamped {
                return Err(
                    "border_colour needs wrap (or wrap_s/wrap_t) = \"clamp_to_border\"".into(),
                );
            }
        }
        let texcoord = self.texcoord.unwrap_or(0);
        if texcoord >= MAX_TEXCOORD_SETS {
            return Err(format!("texcoord = {texcoord}: only sets 0 and 1 exist"));
        }
        let transform = TextureTransform {
            offset: self.offset.map_or(Vec2::ZERO, Vec2::from),
            rotation: self.rotation.unwrap_or(0.0).to_radians(),
            scale: match self.scale {
                None => Vec2::ONE,
                Some(Scale2::Uniform(s)) => Vec2::splat(s),
                Some(Scale2::Axes(a)) => Vec2::from(a),
            },
        };
        if !transform.is_finite() {
            return Err("offset, rotation and scale must be finite".into());
        }
        Ok((sampler, texcoord, transform))
    }
}

/// Reads and decodes a scene file's texture images, each file once.
pub(super) struct TextureImages<'a> {
    /// The scene file's folder (`None`: image files are refused).
    pub folder: Option<&'a Path>,
    /// Size limit and extra roots.
    pub access: &'a FileAccess,
    /// Images already decoded, by the identity of their file (device and
    /// inode), so that two names for one file (`a.png`, a hard link, a
    /// link inside the folder) decode and charge it once.
    pub decoded: HashMap<FileId, Arc<TextureImage>>,
    /// The image files read.
    pub files: Vec<PathBuf>,
}

impl TextureImages<'_> {
    /// The texture `table` (under `key`, for messages) describes.
    pub fn texture(&mut self, key: &str, table: &TextureTable) -> Result<Texture, String> {
        let Some(relative) = &table.image else {
            return Err(format!("{key} needs image = \"PATH\" (a PNG or JPEG file)"));
        };
        let (sampler, texcoord, transform) = table.settings().map_err(|e| format!("{key}: {e}"))?;
        let shown = relative.display().to_string();
        let Some(folder) = self.folder else {
            return Err(format!("{key}: image files are not allowed here"));
        };
        let cannot = |e: String| format!("{key}: cannot use image = {shown:?}: {e}");
        // The rule of glTF models and buffers: nothing outside the scene
        // file's folder (and the roots allowed) is read, and the check is
        // on the file opened, not on a path that may be swapped before the
        // read (docs/files.md, "Opened, then checked"). A file read before
        // under another name is shared, not read or charged again.
        let read =
            read_inside_once(folder, relative, self.access).map_err(|e| cannot(e.to_string()))?;
        let image = match self.decoded.get(&read.id) {
            Some(image) => image.clone(),
            None => {
                let decoded = decode_image(&read.bytes, MAX_TEXTURE_SIDE, self.access)
                    .map_err(|e| cannot(e.to_string()))?;
                let image = Arc::new(TextureImage {
                    name: shown.clone(),
                    width: decoded.width,
                    height: decoded.height,
                    rgba8: decoded.rgba8,
                });
                self.decoded.insert(read.id, image.clone());
                self.files.push(read.path);
                image
            }
        };
        Ok(Texture {
            image,
            sampler,
            texcoord,
            transform,
            srgb: table.srgb,
        })
    }
}
