//! Wavefront OBJ models (`.obj`, with their `.mtl` material libraries), the
//! format of most course material and of the Stanford models, made into
//! objects of a scene.
//!
//! Parsing is the `tobj` crate's; this module holds shadelab's rules
//! around it, the same as for glTF models (docs/obj.md):
//!
//! * every file is read through [`crate::input`]: regular files only,
//!   within the size limit, and the material libraries and texture images
//!   a model names only from inside its folder (or the roots allowed);
//! * faces are triangulated as fans (OBJ polygons are convex and planar by
//!   the format's definition), points and lines are dropped;
//! * positions, normals (`vn`) and texture coordinates (`vt`) are kept;
//!   where some corner of an object lacks a normal, the object's normals
//!   are generated as for a glTF primitive without them;
//! * OBJ's texture coordinate origin is the image's bottom-left corner (as
//!   GL's `t`), shadelab's the top-left, so `v` becomes `1 - v`;
//! * materials map onto GL's: `Ka`, `Kd`, `Ks`, `Ke`, `Ns` (shininess), `d`
//!   (alpha) and `map_Kd` (the base-colour texture, `GL_MODULATE`); what
//!   the MTL file leaves out keeps GL's default material. `illum 0` and
//!   `illum 1` mean "no highlight" in the format, so they zero `Ks`.
//!
//! A material library or a texture that cannot be read is a warning (the
//! object is drawn with GL's default material, or untextured), as a glTF
//! texture that cannot be drawn is; a broken OBJ file is an error naming
//! the file and what is wrong.
//!
//! `tobj` 4.0 panics on a colour line of fewer than three numbers and
//! overflows on face indices near `usize::MAX`; `check_obj` and
//! `prepare_mtl` refuse or complete those lines first, so no input
//! reaches either.

use std::cell::RefCell;
use std::collections::HashMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::input::{decode_image, read_file, read_inside, read_inside_once, FileAccess, FileId};
use crate::scene::normals::{self, NormalOptions};
use crate::scene::texture::{ObjectTextures, Sampler, Texture, TextureImage, MAX_TEXTURE_SIDE};
use crate::scene::{Material, Mesh, Object};

/// An OBJ file's problem, with the file it is in.
#[derive(Debug, thiserror::Error)]
#[error("{}: {problem}", file.display())]
pub struct ObjError {
    /// The OBJ file.
    pub file: PathBuf,
    /// What is wrong.
    pub problem: String,
}

/// Where the files an OBJ model names (material libraries, textures) come
/// from.
#[derive(Clone, Copy, Debug)]
pub enum ObjFiles<'a> {
    /// From inside `folder` (the model's own) and the roots `access` allows.
    In {
        /// The model's folder.
        folder: &'a Path,
        /// Size limit and extra roots.
        access: &'a FileAccess,
    },
    /// None: every `mtllib` is skipped with a warning (the fuzzer's mode).
    Refused,
}

/// A loaded OBJ model: one object per OBJ object, group or material
/// change that has triangles.
#[derive(Clone, Debug)]
pub struct ObjModel {
    /// The objects, in file order.
    pub objects: Vec<Object>,
    /// One line per thing skipped or approximated.
    pub warnings: Vec<String>,
    /// The material libraries and images read.
    pub files: Vec<PathBuf>,
}

/// Loads the OBJ file at `path` with its materials, within `access`.
pub fn load_with(
    path: &Path,
    normals: NormalOptions,
    access: &FileAccess,
) -> Result<ObjModel, ObjError> {
    let fail = |problem: String| ObjError {
        file: path.to_path_buf(),
        problem,
    };
    let bytes = read_file(path, access).map_err(|e| fail(format!("cannot read it: {e}")))?;
    let folder = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    load_bytes(&bytes, ObjFiles::In { folder, access }, normals).map_err(fail)
}

/// Loads an OBJ model from memory; `files` says where its material
/// libraries and textures are looked up, if anywhere.
pub fn load_bytes(
    bytes: &[u8],
    files: ObjFiles<'_>,
    normals: NormalOptions,
) -> Result<ObjModel, String> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        format!(
            "it is not UTF-8 text (byte {} is not part of a character); an OBJ file is text",
            e.valid_up_to()
        )
    })?;
    check_obj(text)?;
    let options = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    // tobj's material loader is a `Fn`; what it reads and what goes wrong
    // is collected through cells.
    let libraries_read = RefCell::new(Vec::new());
    let library_problems = RefCell::new(Vec::new());
    let (models, materials) =
        tobj::load_obj_buf(&mut Cursor::new(text.as_bytes()), &options, |name| {
            let shown = name.display().to_string();
            let result = read_library(name, files).and_then(|(mtl, file)| {
                let mtl = prepare_mtl(&mtl).map_err(|e| format!("{e}"))?;
                let parsed = tobj::load_mtl_buf(&mut Cursor::new(mtl.as_bytes()))
                    .map_err(|e| format!("{e}"))?;
                libraries_read.borrow_mut().push(file);
                Ok(parsed)
            });
            result.map_err(|problem| {
                library_problems.borrow_mut().push(format!(
                    "material library {shown:?}: {problem}; its materials are not used \
                     (GL's default material instead)"
                ));
                tobj::LoadError::OpenFileFailed
            })
        })
        .map_err(|e| format!("{e}"))?;
    let mut files_read = libraries_read.into_inner();
    let mut warnings = library_problems.into_inner();
    let materials = materials.unwrap_or_default();
    let mut textures = TextureCache::default();
    let mut gl_materials: Vec<Option<(Material, ObjectTextures)>> = vec![None; materials.len()];
    let mut objects = Vec::new();
    let mut skipped = 0usize;
    for model in &models {
        let Some(mesh) = object_mesh(&model.mesh, &model.name, normals, &mut warnings)? else {
            skipped += 1;
            continue;
        };
        let (material, object_textures) = match model.mesh.material_id {
            Some(id) if id < materials.len() => {
                let slot = &mut gl_materials[id];
                if slot.is_none() {
                    *slot = Some(gl_material(
                        &materials[id],
                        files,
                        &mut textures,
                        &mut warnings,
                    ));
                }
                slot.clone().unwrap_or_default()
            }
            _ => (Material::default(), ObjectTextures::default()),
        };
        let mut object = Object::new(mesh, material);
        let mut object_textures = object_textures;
        if object.mesh.texcoords[0].is_empty() {
            if let Some(texture) = object_textures.base_colour.take() {
                warnings.push(format!(
                    "object {:?} has no texture coordinates (vt); its texture {:?} is not drawn",
                    model.name, texture.image.name
                ));
            }
        }
        object.textures = object_textures;
        objects.push(object);
    }
    if objects.is_empty() {
        return Err(if skipped > 0 {
            "it has no faces with three or more corners (points and lines are not drawn)".into()
        } else {
            "it has no faces (f lines)".into()
        });
    }
    files_read.append(&mut textures.files);
    Ok(ObjModel {
        objects,
        warnings,
        files: files_read,
    })
}

/// The text of the material library `name` (as the OBJ file writes it) and
/// the file it is, or why it cannot be used.
fn read_library(name: &Path, files: ObjFiles<'_>) -> Result<(String, PathBuf), String> {
    let ObjFiles::In { folder, access } = files else {
        return Err("files beside the model are not read here".into());
    };
    // Opened, then checked to lie inside the folder (docs/files.md,
    // "Opened, then checked"): no gap between a check and the read.
    let (path, bytes) = read_inside(folder, name, access).map_err(|e| e.to_string())?;
    let text = String::from_utf8(bytes).map_err(|_| "it is not UTF-8 text".to_string())?;
    Ok((text, path))
}

/// The problem of one line of a file, for messages.
#[derive(Debug)]
struct LineProblem {
    line: usize,
    problem: String,
}

impl std::fmt::Display for LineProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "line {}: {}", self.line, self.problem)
    }
}

/// Refuses what `tobj` would mishandle: a face index of 0 (OBJ counts from
/// 1; `tobj` would read it as "no index") or one beyond every element the
/// file could hold (`tobj` multiplies indices unchecked), and a relative
/// (negative) index reaching before the first element defined so far.
fn check_obj(text: &str) -> Result<(), String> {
    let line_count = text.lines().count() as i64;
    // Elements defined so far: v, vt, vn.
    let mut defined = [0i64; 3];
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => defined[0] += 1,
            Some("vt") => defined[1] += 1,
            Some("vn") => defined[2] += 1,
            Some("f" | "l" | "p") => {
                for corner in words {
                    for (kind, index) in corner.split('/').enumerate().take(3) {
                        if index.is_empty() {
                            continue;
                        }
                        let Ok(value) = index.parse::<i64>() else {
                            // tobj refuses it as a face parse error.
                            continue;
                        };
                        let what = ["vertex", "texture coordinate", "normal"][kind];
                        let bad = if value == 0 {
                            Some("0 (OBJ counts from 1)".to_string())
                        } else if value > line_count {
                            Some(format!("{value}, more than the file's {line_count} lines"))
                        } else if value < 0 && -value > defined[kind] {
                            Some(format!(
                                "{value}, before the first {what} (only {} defined so far)",
                                defined[kind]
                            ))
                        } else {
                            None
                        };
                        if let Some(bad) = bad {
                            return Err(LineProblem {
                                line: number + 1,
                                problem: format!("{what} index {bad}"),
                            }
                            .to_string());
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// An MTL file's text ready for `tobj`: a colour given as one number
/// (`Kd 0.5`, which the format defines as grey) is written out as three;
/// one of two numbers, or of none, is refused with its line (`tobj` 4.0
/// panics on both).
fn prepare_mtl(text: &str) -> Result<String, LineProblem> {
    let mut out = String::with_capacity(text.len() + 64);
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let key = words.next();
        if let Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) = key {
            let values: Vec<&str> = words.collect();
            match values.len() {
                1 => {
                    let v = values[0];
                    out.push_str(&format!("{key} {v} {v} {v}\n"));
                    continue;
                }
                n if n >= 3 => {}
                n => {
                    return Err(LineProblem {
                        line: number + 1,
                        problem: format!(
                            "{key} has {n} numbers; it takes r g b (or one number for grey)"
                        ),
                    })
                }
            }
        }
        out.push_str(line);
        out.push('\n');
    }
    Ok(out)
}

/// One OBJ object's mesh in shadelab's conventions, or `None` when it has
/// no triangles.
fn object_mesh(
    obj: &tobj::Mesh,
    name: &str,
    normal_options: NormalOptions,
    warnings: &mut Vec<String>,
) -> Result<Option<Mesh>, String> {
    if obj.indices.len() < 3 {
        return Ok(None);
    }
    let vec3s = |values: &[f32]| -> Vec<Vec3> {
        values
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect()
    };
    let positions = vec3s(&obj.positions);
    let count = positions.len();
    if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
        return Err(format!(
            "object {name:?}: vertex position {} is not finite",
            positions[i]
        ));
    }
    let mut texcoords: Vec<Vec2> = obj
        .texcoords
        .chunks_exact(2)
        // OBJ's v runs up the image from its bottom row, shadelab's down
        // from its top row.
        .map(|c| Vec2::new(c[0], 1.0 - c[1]))
        .collect();
    if !texcoords.is_empty() && texcoords.len() != count {
        warnings.push(format!(
            "object {name:?}: only some corners have texture coordinates; none are used"
        ));
        texcoords.clear();
    }
    if let Some(i) = texcoords.iter().position(|t| !t.is_finite()) {
        return Err(format!(
            "object {name:?}: texture coordinate {} is not finite",
            texcoords[i]
        ));
    }
    let mut colours = vec3s(&obj.vertex_color);
    if !colours.is_empty()
        && (colours.len() != count
            || colours
                .iter()
                .any(|c| !c.is_finite() || c.min_element() < 0.0))
    {
        warnings.push(format!(
            "object {name:?}: vertex colours are missing on some vertices or negative; none are used"
        ));
        colours.clear();
    }
    let given: Vec<Vec3> = vec3s(&obj.normals)
        .into_iter()
        .map(|n| n.try_normalize().unwrap_or(Vec3::ZERO))
        .collect();
    let usable = given.len() == count && given.iter().all(|n| *n != Vec3::ZERO);
    let texcoord_sets = [texcoords, Vec::new()];
    let mesh = if usable {
        Mesh {
            positions,
            normals: given,
            indices: obj.indices.clone(),
            colours,
            texcoords: texcoord_sets,
        }
    } else {
        if !obj.normals.is_empty() {
            warnings.push(format!(
                "object {name:?}: some corners have no normal (vn) or a zero one; \
                 its normals are generated"
            ));
        }
        normals::generate_with_texcoords(
            &positions,
            &colours,
            &texcoord_sets,
            &obj.indices,
            normal_options,
        )
    };
    mesh.validate()
        .map_err(|e| format!("object {name:?}: {e}"))?;
    Ok(Some(mesh))
}

/// Texture images read for one model, each file once.
#[derive(Default)]
struct TextureCache {
    /// By the identity of the image file (device and inode): two names
    /// for one file decode and charge it once.
    decoded: HashMap<FileId, Arc<TextureImage>>,
    files: Vec<PathBuf>,
}

/// The file name of a `map_Kd` statement: the last word when options
/// (`-clamp on`, `-s 1 1 1`, ...) come first, which shadelab does not
/// apply; the whole rest of the line otherwise (names may hold spaces).
fn map_file(statement: &str) -> (&str, bool) {
    let statement = statement.trim();
    if statement.starts_with('-') {
        (
            statement.rsplit(char::is_whitespace).next().unwrap_or(""),
            true,
        )
    } else {
        (statement, false)
    }
}

/// The GL material and texture of an MTL material.
fn gl_material(
    mtl: &tobj::Material,
    files: ObjFiles<'_>,
    cache: &mut TextureCache,
    warnings: &mut Vec<String>,
) -> (Material, ObjectTextures) {
    let gl = Material::default();
    let colour = |c: Option<[f32; 3]>, default: Vec3| c.map_or(default, Vec3::from);
    let mut material = Material {
        ambient: colour(mtl.ambient, gl.ambient),
        diffuse: colour(mtl.diffuse, gl.diffuse),
        specular: colour(mtl.specular, gl.specular),
        emission: colour(mtl.emissive, gl.emission),
        shininess: mtl.shininess.unwrap_or(gl.shininess),
        alpha: mtl.dissolve.unwrap_or(gl.alpha),
    };
    if matches!(mtl.illumination_model, Some(0 | 1)) {
        material.specular = Vec3::ZERO;
    }
    if let Some(problem) = material.problem() {
        warnings.push(format!(
            "material {:?}: {problem}; GL's default material is used instead",
            mtl.name
        ));
        material = gl;
    }
    let mut textures = ObjectTextures::default();
    if let Some(statement) = &mtl.diffuse_texture {
        let (name, had_options) = map_file(statement);
        if had_options {
            warnings.push(format!(
                "material {:?}: map_Kd options are not applied ({statement:?})",
                mtl.name
            ));
        }
        match texture_image(name, files, cache) {
            Ok(image) => {
                textures.base_colour = Some(Texture {
                    image,
                    sampler: Sampler::default(),
                    texcoord: 0,
                    transform: Default::default(),
                    srgb: None,
                });
            }
            Err(problem) => warnings.push(format!(
                "material {:?}: map_Kd {name:?}: {problem}; drawn untextured",
                mtl.name
            )),
        }
    }
    let unused: Vec<&str> = [
        ("map_Ka", mtl.ambient_texture.is_some()),
        ("map_Ks", mtl.specular_texture.is_some()),
        ("map_Ns", mtl.shininess_texture.is_some()),
        ("map_d", mtl.dissolve_texture.is_some()),
        ("bump", mtl.normal_texture.is_some()),
    ]
    .into_iter()
    .filter_map(|(key, present)| present.then_some(key))
    .collect();
    if !unused.is_empty() {
        warnings.push(format!(
            "material {:?}: {} not drawn (only map_Kd is)",
            mtl.name,
            unused.join(", ")
        ));
    }
    (material, textures)
}

/// The image a `map_Kd` names, decoded once per file.
fn texture_image(
    name: &str,
    files: ObjFiles<'_>,
    cache: &mut TextureCache,
) -> Result<Arc<TextureImage>, String> {
    let ObjFiles::In { folder, access } = files else {
        return Err("files beside the model are not read here".into());
    };
    // Opened, then checked to lie inside the folder (docs/files.md,
    // "Opened, then checked"); a file read before under another name is
    // shared, not read or charged again.
    let read = read_inside_once(folder, Path::new(name), access).map_err(|e| e.to_string())?;
    if let Some(image) = cache.decoded.get(&read.id) {
        return Ok(image.clone());
    }
    let decoded = decode_image(&read.bytes, MAX_TEXTURE_SIDE, access).map_err(|e| e.to_string())?;
    let image = Arc::new(TextureImage {
        name: name.to_string(),
        width: decoded.width,
        height: decoded.height,
        rgba8: decoded.rgba8,
    });
    cache.decoded.insert(read.id, image.clone());
    cache.files.push(read.path);
    Ok(image)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fs;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("shadelab-obj-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn load_text(dir: &Path, obj: &str) -> Result<ObjModel, ObjError> {
        let path = dir.join("model.obj");
        fs::write(&path, obj).unwrap();
        load_with(&path, NormalOptions::default(), &FileAccess::default())
    }

    /// A unit square as one quad with texture coordinates and normals,
    /// and a pentagon beside it without either.
    const SQUARE_AND_PENTAGON: &str = "\
mtllib model.mtl
o square
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 2
usemtl red
f 1/1/1 2/2/1 3/3/1 4/4/1
o pentagon
v 3 0 0
v 4 0 0
v 4.5 1 0
v 3.5 2 0
v 2.5 1 0
f -5 -4 -3 -2 -1
l 1 2
";

    #[test]
    fn faces_are_triangulated_and_materials_mapped_to_gl() {
        let dir = scratch("mapped");
        image::RgbaImage::from_pixel(2, 2, image::Rgba([10, 20, 30, 255]))
            .save(dir.join("wood.png"))
            .unwrap();
        fs::write(
            dir.join("model.mtl"),
            "newmtl red\nKa 0.1 0.2 0.3\nKd 0.5\nKs 0.7 0.8 0.9\nKe 0.01 0.02 0.03\n\
             Ns 42\nd 0.5\nillum 2\nmap_Kd wood.png\n",
        )
        .unwrap();
        let model = load_text(&dir, SQUARE_AND_PENTAGON).unwrap();
        assert_eq!(model.objects.len(), 2, "{:?}", model.warnings);
        let square = &model.objects[0];
        assert_eq!(square.mesh.triangle_count(), 2);
        assert_eq!(square.mesh.normals, vec![Vec3::Z; 4], "normalised vn");
        // OBJ's v = 0 is the image's bottom row.
        assert_eq!(square.mesh.texcoords[0][0], Vec2::new(0.0, 1.0));
        assert_eq!(square.mesh.texcoords[0][2], Vec2::new(1.0, 0.0));
        let m = square.material;
        assert_eq!(m.ambient, Vec3::new(0.1, 0.2, 0.3));
        assert_eq!(m.diffuse, Vec3::splat(0.5), "one number is grey");
        assert_eq!(m.specular, Vec3::new(0.7, 0.8, 0.9));
        assert_eq!(m.emission, Vec3::new(0.01, 0.02, 0.03));
        assert_eq!((m.shininess, m.alpha), (42.0, 0.5));
        let texture = square.textures.base_colour.as_ref().expect("map_Kd");
        assert_eq!(texture.image.texel(1, 1), [10, 20, 30, 255]);
        assert_eq!(model.files.len(), 2, "{:?}", model.files);

        let pentagon = &model.objects[1];
        assert_eq!(pentagon.mesh.triangle_count(), 3, "a fan of three");
        // `usemtl` is a state: it lasts past `o` until the next one.
        assert_eq!(pentagon.material, square.material);
        for n in &pentagon.mesh.normals {
            assert!((*n - Vec3::Z).length() < 1e-6, "generated normal {n}");
        }
        assert!(pentagon.textures.base_colour.is_none());
        assert_eq!(
            model.warnings,
            [
                "object \"pentagon\" has no texture coordinates (vt); its texture \"wood.png\" \
              is not drawn"
            ]
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn illum_1_has_no_highlight() {
        let dir = scratch("illum");
        fs::write(
            dir.join("model.mtl"),
            "newmtl red\nKs 1 1 1\nNs 10\nillum 1\n",
        )
        .unwrap();
        let model = load_text(&dir, SQUARE_AND_PENTAGON).unwrap();
        assert_eq!(model.objects[0].material.specular, Vec3::ZERO);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unreadable_materials_and_textures_are_warnings_naming_them() {
        let dir = scratch("warnings");
        let model = load_text(&dir, SQUARE_AND_PENTAGON).unwrap();
        assert_eq!(model.objects[0].material, Material::default());
        assert!(
            model.warnings.iter().any(|w| w.contains("model.mtl")),
            "{:?}",
            model.warnings
        );
        let outside = SQUARE_AND_PENTAGON.replace("mtllib model.mtl", "mtllib ../elsewhere.mtl");
        fs::write(dir.join("../elsewhere.mtl"), "newmtl red\nKd 1 0 0\n").unwrap();
        let model = load_text(&dir, &outside).unwrap();
        assert!(
            model
                .warnings
                .iter()
                .any(|w| w.contains("--allow-files-under")),
            "{:?}",
            model.warnings
        );
        assert_eq!(model.objects[0].material, Material::default());
        fs::write(
            dir.join("model.mtl"),
            "newmtl red\nKd 1 0 0\nmap_Kd -clamp on missing.png\n",
        )
        .unwrap();
        let model = load_text(&dir, SQUARE_AND_PENTAGON).unwrap();
        assert!(model.objects[0].textures.base_colour.is_none());
        assert!(
            model.warnings.iter().any(|w| w.contains("missing.png")),
            "{:?}",
            model.warnings
        );
        assert!(model.warnings.iter().any(|w| w.contains("-clamp on")));
        fs::write(dir.join("model.mtl"), "newmtl red\nKd 1 0\n").unwrap();
        let model = load_text(&dir, SQUARE_AND_PENTAGON).unwrap();
        assert!(
            model
                .warnings
                .iter()
                .any(|w| w.contains("line 2: Kd has 2 numbers")),
            "{:?}",
            model.warnings
        );
        fs::remove_dir_all(dir.join("../elsewhere.mtl")).ok();
        let _ = fs::remove_file(dir.join("../elsewhere.mtl"));
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn broken_files_are_errors_naming_the_file_and_line() {
        let dir = scratch("errors");
        let cases: &[(&str, &str)] = &[
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
                "line 4: vertex index 0",
            ),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "out of bounds"),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/99999999999999999999 2 3\n",
                "face parse error",
            ),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/4611686018427387904 2/1 3/1\n",
                "line 5: texture coordinate index 4611686018427387904",
            ),
            (
                "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/-2 2/1 3/1\n",
                "line 5: texture coordinate index -2, before the first",
            ),
            ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", "no faces"),
            (
                "v 0 0 0\nv 1 0 0\nl 1 2\n",
                "points and lines are not drawn",
            ),
            ("v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "not finite"),
            ("v 0 0\n", "position parse error"),
        ];
        for (text, needle) in cases {
            let e = load_text(&dir, text).unwrap_err().to_string();
            assert!(e.contains("model.obj"), "{e}");
            assert!(e.contains(needle), "{text:?}: {e}");
        }
        let path = dir.join("model.obj");
        fs::write(&path, b"v 0 0 0\xff\n").unwrap();
        let e = load_with(&path, NormalOptions::default(), &FileAccess::default()).unwrap_err();
        assert!(e.to_string().contains("not UTF-8"), "{e}");
        fs::remove_dir_all(&dir).unwrap();
    }
}

#[cfg(test)]
mod mutations {
    //! A few thousand deterministic mutations of a small OBJ and MTL pair,
    //! loaded from memory: none may panic (the long runs are fuzz/'s).
    use super::*;

    const OBJ: &str = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0 1\nv 0 1 0 0.5 0.5 0.5\n\
                       vt 0 0\nvt 1 0\nvn 0 0 1\no a\nusemtl red\nf 1/1/1 2/2/1 3/2/1 4/1/1\n\
                       g b\nf -1 -2 -3\nf 1//1 3//1 4//1\nl 1 2\np 3\n";
    const MTL: &str = "newmtl red\nKa 1\nKd 1 0 0\nKs 1 1 1\nNs 10\nd 0.5\nillum 1\n\
                       map_Kd -s 1 1 1 t.png\n";
    const TOKENS: [&str; 14] = [
        "0",
        "-1",
        "-99",
        "4611686018427387904",
        "99999999999999999999",
        "/",
        "//",
        "f",
        "\n",
        "Kd",
        "nan",
        "inf",
        " ",
        "1e39",
    ];

    #[test]
    fn mutated_files_load_or_fail_without_panicking() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = move |n: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n.max(1) as u64) as usize
        };
        for round in 0..3000 {
            let source = if round % 3 == 2 { MTL } else { OBJ };
            let mut text = source.to_string();
            for _ in 0..1 + next(4) {
                let at = next(text.len() + 1);
                let at = (0..=at)
                    .rev()
                    .find(|&i| text.is_char_boundary(i))
                    .unwrap_or(0);
                match next(3) {
                    0 => text.insert_str(at, TOKENS[next(TOKENS.len())]),
                    1 => {
                        let end = (at + 1 + next(8)).min(text.len());
                        let end = (end..=text.len())
                            .find(|&i| text.is_char_boundary(i))
                            .unwrap();
                        text.replace_range(at..end, "");
                    }
                    _ => {
                        let line = source
                            .lines()
                            .nth(next(source.lines().count()))
                            .unwrap_or("");
                        text.insert_str(at, &format!("\n{line}\n"));
                    }
                }
            }
            if source == MTL {
                if let Ok(mtl) = prepare_mtl(&text) {
                    let _ = tobj::load_mtl_buf(&mut Cursor::new(mtl.as_bytes()));
                }
            } else if let Ok(model) =
                load_bytes(text.as_bytes(), ObjFiles::Refused, NormalOptions::default())
            {
                for object in &model.objects {
                    object.mesh.validate().unwrap();
                }
            }
        }
    }
}
