//! What the explorer shows, as the page's query string holds it: parsed
//! and checked field by field (a clear reason for anything wrong), turned
//! into a scene and render settings, and written back as the
//! `shadelab compare` command line that renders the same images.

use std::fmt::Write as _;
use std::sync::Arc;

use glam::Vec3;

use crate::gpu::{Overlay, RenderSettings};
use crate::scene::{Components, Light, LightKind, MeshSpec, Scene, SpecularModel};
use crate::shading::ShadingModel;

/// Smallest and largest image side the explorer renders (square images).
pub const SIZE_RANGE: (u32, u32) = (64, 1024);
/// UV sphere slices and stacks the explorer offers.
pub const SLICES_RANGE: (u32, u32) = (3, 256);
/// See [`SLICES_RANGE`].
pub const STACKS_RANGE: (u32, u32) = (2, 128);
/// Icosphere subdivisions (6 gives 81,920 triangles).
pub const SUBDIVISIONS_MAX: u32 = 6;
/// Shininess range (the page's slider is logarithmic over it).
pub const SHININESS_RANGE: (f32, f32) = (0.5, 256.0);
/// Most triangles a preview draws of a built-in mesh (icosphere:4 has
/// 5,120, uv-sphere:64x32 4,032; the explorer's largest, icosphere:6, has
/// 81,920).
pub const PREVIEW_TRIANGLES: u64 = 8192;
/// Longest query string accepted, in bytes.
pub const MAX_QUERY: usize = 2048;

/// Which geometry the panels show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MeshChoice {
    /// The scene's own meshes (the file `serve` was started with, or the
    /// built-in sphere).
    Scene,
    /// A UV sphere for every object.
    UvSphere {
        /// Divisions around the axis.
        slices: u32,
        /// Divisions pole to pole.
        stacks: u32,
    },
    /// An icosphere for every object.
    Icosphere {
        /// Subdivisions.
        subdivisions: u32,
    },
}

/// The light the page controls (one white light, replacing the scene's).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightChoice {
    /// At infinity, in the direction of the two angles.
    Directional,
    /// A point light at `distance` along that direction.
    Point,
    /// A spot light there, aimed at the origin.
    Spot,
}

/// Everything the page can set.
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// The panels' shading models, 2 to 4, each once.
    pub models: Vec<ShadingModel>,
    /// The difference map's pair: (test, reference), both among `models`.
    pub pair: (ShadingModel, ShadingModel),
    /// The light.
    pub light: LightChoice,
    /// Azimuth of the light direction in degrees (0 = toward +Z, the
    /// viewer; positive toward +X).
    pub azimuth: f32,
    /// Elevation in degrees (positive toward +Y).
    pub elevation: f32,
    /// Distance of a point or spot light from the origin.
    pub distance: f32,
    /// Spot cutoff in degrees, 0 to 90.
    pub cutoff: f32,
    /// Spot exponent, 0 to 128.
    pub exponent: f32,
    /// Material shininess.
    pub shininess: f32,
    /// Blinn or Phong specular.
    pub specular: SpecularModel,
    /// The terms drawn.
    pub components: Components,
    /// The geometry.
    pub mesh: MeshChoice,
    /// Local viewer.
    pub local_viewer: bool,
    /// Two-sided lighting.
    pub two_sided: bool,
    /// Square image side.
    pub size: u32,
    /// Overlays on the panels.
    pub overlay: Overlay,
    /// The pixel row of the live scanline profile; `None` is the row of
    /// the highlight (see [`super::light::highlight_row`]), found in each
    /// frame's render.
    pub row: Option<u32>,
    /// A reduced-resolution preview, asked for while a control is being
    /// dragged ([`View::preview_view`]); the full frame follows when the
    /// drag stops.
    pub preview: bool,
}

impl Default for View {
    fn default() -> Self {
        View {
            models: vec![ShadingModel::Gouraud, ShadingModel::Phong],
            pair: (ShadingModel::Gouraud, ShadingModel::Phong),
            light: LightChoice::Directional,
            azimuth: -30.0,
            elevation: 35.0,
            distance: 5.0,
            cutoff: 20.0,
            exponent: 10.0,
            shininess: 40.0,
            specular: SpecularModel::Blinn,
            components: Components::ALL,
            mesh: MeshChoice::UvSphere {
                slices: 12,
                stacks: 8,
            },
            local_viewer: false,
            two_sided: false,
            size: 512,
            overlay: Overlay::NONE,
            row: None,
            preview: false,
        }
    }
}

impl View {
    /// The view a page starts from: the defaults, on the scene's own
    /// meshes when `serve` was given a scene file or model (a teacher who
    /// names a model wants to see it, not a sphere wearing its texture).
    pub fn initial(scene_given: bool) -> View {
        View {
            mesh: if scene_given {
                MeshChoice::Scene
            } else {
                View::default().mesh
            },
            ..View::default()
        }
    }

    /// The view a preview renders: half the side (at least the smallest
    /// size), the profile row scaled with it, and a built-in mesh over
    /// [`PREVIEW_TRIANGLES`] made coarser until it is not; everything else
    /// as the full frame. lavapipe's time for a dense mesh is in its
    /// vertex stage, which pixels do not change (docs/serve.md, "How it
    /// stays responsive"); a scene's own meshes are drawn as they are.
    pub fn preview_view(&self) -> View {
        let size = (self.size / 2).max(SIZE_RANGE.0);
        let mut mesh = self.mesh;
        loop {
            let coarser = match mesh {
                MeshChoice::Icosphere { subdivisions } if subdivisions > 0 => {
                    MeshChoice::Icosphere {
                        subdivisions: subdivisions - 1,
                    }
                }
                MeshChoice::UvSphere { slices, stacks } if slices > 8 && stacks > 4 => {
                    MeshChoice::UvSphere {
                        slices: slices / 2,
                        stacks: stacks / 2,
                    }
                }
                _ => break,
            };
            let over = View {
                mesh,
                ..View::default()
            }
            .builtin_triangles()
            .is_some_and(|t| t > PREVIEW_TRIANGLES);
            if !over {
                break;
            }
            mesh = coarser;
        }
        View {
            size,
            mesh,
            row: self
                .row
                .map(|r| (u64::from(r) * u64::from(size) / u64::from(self.size)) as u32),
            preview: false,
            ..self.clone()
        }
    }
}

/// The query keys, in the order the page writes them.
pub const KEYS: &[&str] = &[
    "models",
    "pair",
    "light",
    "az",
    "el",
    "dist",
    "cutoff",
    "exponent",
    "shininess",
    "specular",
    "components",
    "mesh",
    "slices",
    "stacks",
    "subdivisions",
    "local",
    "twosided",
    "size",
    "overlay",
    "row",
    "preview",
    "client",
];

/// Decodes `%XX` and `+` in a query component; malformed escapes and
/// non-UTF-8 bytes are errors.
pub fn percent_decode(s: &str) -> Result<String, String> {
    let bytes = s.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'%' => {
                let hex = bytes
                    .get(i + 1..i + 3)
                    .and_then(|h| std::str::from_utf8(h).ok())
                    .and_then(|h| u8::from_str_radix(h, 16).ok())
                    .ok_or_else(|| format!("malformed %-escape in '{}'", shorten(s)))?;
                out.push(hex);
                i += 3;
            }
            b'+' => {
                out.push(b' ');
                i += 1;
            }
            b => {
                out.push(b);
                i += 1;
            }
        }
    }
    String::from_utf8(out).map_err(|_| format!("'{}' is not UTF-8", shorten(s)))
}

/// At most 40 characters of `s`, for messages.
fn shorten(s: &str) -> String {
    let mut t: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        t.push('…');
    }
    t
}

/// The key/value pairs of a query string, each key at most once and known.
pub fn parse_query(query: &str) -> Result<Vec<(String, String)>, String> {
    if query.len() > MAX_QUERY {
        return Err(format!(
            "the query is {} bytes; at most {MAX_QUERY} are accepted",
            query.len()
        ));
    }
    let mut pairs: Vec<(String, String)> = Vec::new();
    for part in query.split('&').filter(|p| !p.is_empty()) {
        let (key, value) = part.split_once('=').unwrap_or((part, ""));
        let key = percent_decode(key)?;
        let value = percent_decode(value)?;
        if !KEYS.contains(&key.as_str()) {
            return Err(format!(
                "unknown parameter '{}' (known: {})",
                shorten(&key),
                KEYS.join(", ")
            ));
        }
        if pairs.iter().any(|(k, _)| *k == key) {
            return Err(format!("parameter '{key}' is given more than once"));
        }
        pairs.push((key, value));
    }
    Ok(pairs)
}

fn number(key: &str, value: &str, (lo, hi): (f32, f32)) -> Result<f32, String> {
    let v: f32 = value
        .trim()
        .parse()
        .map_err(|_| format!("{key} must be a number, got '{}'", shorten(value)))?;
    if !v.is_finite() || v < lo || v > hi {
        return Err(format!(
            "{key} must be between {lo} and {hi}, got {}",
            shorten(value)
        ));
    }
    Ok(v)
}

fn whole(key: &str, value: &str, (lo, hi): (u32, u32)) -> Result<u32, String> {
    let v: u32 = value
        .trim()
        .parse()
        .map_err(|_| format!("{key} must be a whole number, got '{}'", shorten(value)))?;
    if v < lo || v > hi {
        return Err(format!("{key} must be between {lo} and {hi}, got {v}"));
    }
    Ok(v)
}

fn flag(key: &str, value: &str) -> Result<bool, String> {
    match value {
        "1" | "true" | "on" => Ok(true),
        "0" | "false" | "off" => Ok(false),
        _ => Err(format!("{key} must be 0 or 1, got '{}'", shorten(value))),
    }
}

fn model(key: &str, value: &str) -> Result<ShadingModel, String> {
    value.trim().parse::<ShadingModel>().map_err(|_| {
        format!(
            "{key}: unknown shading model '{}' (flat, interpolation, gouraud, phong)",
            shorten(value)
        )
    })
}

impl View {
    /// The view a query string describes: defaults for what it leaves out.
    /// Also returns the `client` value (which page sent it), if any.
    pub fn from_query(query: &str) -> Result<(View, Option<String>), String> {
        View::from_query_on(query, &View::default())
    }

    /// [`View::from_query`] on another starting view: a key the query
    /// leaves out keeps `initial`'s value.
    pub fn from_query_on(query: &str, initial: &View) -> Result<(View, Option<String>), String> {
        let mut view = initial.clone();
        let mut client = None;
        let mut pair = None;
        let (mut slices, mut stacks, mut subdivisions) = (12, 8, 3);
        let mut mesh_kind = match initial.mesh {
            MeshChoice::Scene => "scene",
            MeshChoice::UvSphere {
                slices: s,
                stacks: t,
            } => {
                (slices, stacks) = (s, t);
                "uv-sphere"
            }
            MeshChoice::Icosphere { subdivisions: d } => {
                subdivisions = d;
                "icosphere"
            }
        }
        .to_string();
        for (key, value) in parse_query(query)? {
            let v = value.as_str();
            match key.as_str() {
                "models" => {
                    let models = v
                        .split(',')
                        .map(|m| model("models", m))
                        .collect::<Result<Vec<_>, _>>()?;
                    if !(2..=4).contains(&models.len()) {
                        return Err(format!(
                            "models needs 2 to 4 shading models, got {}",
                            models.len()
                        ));
                    }
                    for (i, m) in models.iter().enumerate() {
                        if models[..i].contains(m) {
                            return Err(format!("models lists {m} twice"));
                        }
                    }
                    view.models = models;
                }
                "pair" => {
                    let parts: Vec<&str> = v.split(',').collect();
                    let [test, reference] = parts.as_slice() else {
                        return Err(format!("pair needs TEST,REFERENCE, got '{}'", shorten(v)));
                    };
                    let (test, reference) = (model("pair", test)?, model("pair", reference)?);
                    if test == reference {
                        return Err("pair needs two different models".into());
                    }
                    pair = Some((test, reference));
                }
                "light" => {
                    view.light = match v {
                        "directional" => LightChoice::Directional,
                        "point" => LightChoice::Point,
                        "spot" => LightChoice::Spot,
                        _ => {
                            return Err(format!(
                                "light must be directional, point or spot, got '{}'",
                                shorten(v)
                            ))
                        }
                    }
                }
                "az" => view.azimuth = number("az", v, (-180.0, 180.0))?,
                "el" => view.elevation = number("el", v, (-90.0, 90.0))?,
                "dist" => view.distance = number("dist", v, (1.5, 50.0))?,
                "cutoff" => view.cutoff = number("cutoff", v, (0.0, 90.0))?,
                "exponent" => view.exponent = number("exponent", v, (0.0, 128.0))?,
                "shininess" => view.shininess = number("shininess", v, SHININESS_RANGE)?,
                "specular" => {
                    view.specular = match v {
                        "blinn" => SpecularModel::Blinn,
                        "phong" => SpecularModel::Phong,
                        _ => {
                            return Err(format!(
                                "specular must be blinn or phong, got '{}'",
                                shorten(v)
                            ))
                        }
                    }
                }
                "components" => {
                    let mut c = Components::NONE;
                    for part in v.split(',').filter(|p| !p.is_empty()) {
                        match part {
                            "ambient" => c.ambient = true,
                            "diffuse" => c.diffuse = true,
                            "specular" => c.specular = true,
                            "emission" => c.emission = true,
                            _ => return Err(format!("components: unknown term '{}' (ambient, diffuse, specular, emission)", shorten(part))),
                        }
                    }
                    if c == Components::NONE {
                        return Err(
                            "components needs at least one of ambient, diffuse, specular, emission"
                                .into(),
                        );
                    }
                    view.components = c;
                }
                "mesh" => match v {
                    "scene" | "uv-sphere" | "icosphere" => mesh_kind = v.to_string(),
                    _ => {
                        return Err(format!(
                            "mesh must be scene, uv-sphere or icosphere, got '{}'",
                            shorten(v)
                        ))
                    }
                },
                "slices" => slices = whole("slices", v, SLICES_RANGE)?,
                "stacks" => stacks = whole("stacks", v, STACKS_RANGE)?,
                "subdivisions" => subdivisions = whole("subdivisions", v, (0, SUBDIVISIONS_MAX))?,
                "local" => view.local_viewer = flag("local", v)?,
                "twosided" => view.two_sided = flag("twosided", v)?,
                "size" => view.size = whole("size", v, SIZE_RANGE)?,
                "overlay" => view.overlay = v.parse()?,
                "row" => view.row = Some(whole("row", v, (0, SIZE_RANGE.1 - 1))?),
                "preview" => view.preview = flag("preview", v)?,
                "client" => {
                    if v.is_empty() || v.len() > 64 || !v.bytes().all(|b| b.is_ascii_alphanumeric())
                    {
                        return Err("client must be 1 to 64 letters and digits".into());
                    }
                    client = Some(v.to_string());
                }
                _ => unreachable!("parse_query admits only KEYS"),
            }
        }
        view.mesh = match mesh_kind.as_str() {
            "scene" => MeshChoice::Scene,
            "icosphere" => MeshChoice::Icosphere { subdivisions },
            _ => MeshChoice::UvSphere { slices, stacks },
        };
        if let Some(row) = view.row {
            if row >= view.size {
                return Err(format!(
                    "row must be between 0 and {} (the image is {} pixels high), got {row}",
                    view.size - 1,
                    view.size
                ));
            }
        }
        view.pair = match pair {
            Some(p) => p,
            // The first model against the last, as compare measures.
            None => (view.models[0], view.models[view.models.len() - 1]),
        };
        for m in [view.pair.0, view.pair.1] {
            if !view.models.contains(&m) {
                return Err(format!("pair names {m}, which is not one of the models"));
            }
        }
        Ok((view, client))
    }

    /// Unit vector toward the light from the two angles.
    pub fn direction(&self) -> Vec3 {
        let (az, el) = (self.azimuth.to_radians(), self.elevation.to_radians());
        Vec3::new(az.sin() * el.cos(), el.sin(), az.cos() * el.cos())
    }

    /// The light as the scene gets it.
    pub fn light_kind(&self) -> LightKind {
        let d = self.direction();
        match self.light {
            LightChoice::Directional => LightKind::Directional { direction: d },
            LightChoice::Point => LightKind::Point {
                position: d * self.distance,
            },
            LightChoice::Spot => LightKind::Spot {
                position: d * self.distance,
                direction: -(d * self.distance),
                cutoff_degrees: self.cutoff,
                exponent: self.exponent,
            },
        }
    }

    /// The built-in mesh chosen, if any.
    pub fn mesh_spec(&self) -> Option<MeshSpec> {
        match self.mesh {
            MeshChoice::Scene => None,
            MeshChoice::UvSphere { slices, stacks } => Some(MeshSpec::UvSphere { slices, stacks }),
            MeshChoice::Icosphere { subdivisions } => Some(MeshSpec::Icosphere { subdivisions }),
        }
    }

    /// `base` changed as the view says, as `shadelab compare`'s flags change
    /// it. `mesh` is the built-in mesh already built for this view (built
    /// meshes are cached by the caller).
    pub fn scene(&self, base: &Scene, mesh: Option<Arc<crate::scene::Mesh>>) -> Scene {
        let mut scene = base.clone();
        if let Some(mesh) = mesh {
            for object in &mut scene.objects {
                object.mesh = mesh.clone();
            }
        }
        scene.lights = vec![Light::white(self.light_kind())];
        for object in &mut scene.objects {
            let back_was_front = object.back_material == object.material;
            object.material.shininess = self.shininess;
            if back_was_front {
                object.back_material = object.material;
            }
        }
        let options = &mut scene.options;
        options.components = self.components;
        options.local_viewer |= self.local_viewer;
        options.two_sided |= self.two_sided;
        options.specular = self.specular;
        scene
    }

    /// The render settings of model `m`, with or without the overlays.
    pub fn settings(&self, shading: ShadingModel, overlay: Overlay) -> RenderSettings {
        RenderSettings {
            width: self.size,
            height: self.size,
            samples: 1,
            srgb: false,
            shading,
            overlay,
        }
    }

    /// The `shadelab compare` command that renders and measures the same:
    /// `scene_file` is the file the server was started with, `row` the
    /// profile's row (the highlight's when the view leaves it open).
    pub fn command(&self, scene_file: Option<&str>, row: u32) -> String {
        let mut c = String::from("shadelab compare");
        if let Some(file) = scene_file {
            let _ = write!(c, " '{}'", file.replace('\'', "'\\''"));
        }
        let names: Vec<&str> = self.models.iter().map(|m| m.name()).collect();
        let _ = write!(
            c,
            " --models {} --reference {}",
            names.join(","),
            self.pair.1
        );
        let _ = write!(c, " --size {}", self.size);
        if let Some(spec) = self.mesh_spec() {
            let _ = write!(c, " --mesh {spec}");
        }
        let v = |v: Vec3| format!("{},{},{}", v.x, v.y, v.z);
        let light = match self.light_kind() {
            LightKind::Directional { direction } => format!("directional:dir={}", v(direction)),
            LightKind::Point { position } => format!("point:pos={}", v(position)),
            LightKind::Spot {
                position,
                direction,
                cutoff_degrees,
                exponent,
            } => format!(
                "spot:pos={}:dir={}:cutoff={cutoff_degrees}:exponent={exponent}",
                v(position),
                v(direction)
            ),
        };
        let _ = write!(c, " --light={light}");
        let _ = write!(c, " --material shininess={}", self.shininess);
        let _ = write!(
            c,
            " --specular {}",
            match self.specular {
                SpecularModel::Blinn => "blinn",
                SpecularModel::Phong => "phong",
            }
        );
        let terms: Vec<&str> = [
            (self.components.ambient, "ambient"),
            (self.components.diffuse, "diffuse"),
            (self.components.specular, "specular"),
            (self.components.emission, "emission"),
        ]
        .iter()
        .filter(|(on, _)| *on)
        .map(|(_, n)| *n)
        .collect();
        let _ = write!(c, " --components {}", terms.join(","));
        if self.local_viewer {
            c.push_str(" --local-viewer");
        }
        if self.two_sided {
            c.push_str(" --two-sided");
        }
        if !self.overlay.is_none() {
            let _ = write!(c, " --overlay {}", self.overlay);
        }
        let _ = write!(c, " --profile row:{row}");
        c
    }

    /// Triangles of the chosen built-in mesh (from its parameters alone).
    pub fn builtin_triangles(&self) -> Option<u64> {
        match self.mesh {
            MeshChoice::Scene => None,
            MeshChoice::UvSphere { slices, stacks } => {
                Some(2 * u64::from(slices) * u64::from(stacks.saturating_sub(1)))
            }
            MeshChoice::Icosphere { subdivisions } => Some(20 * 4u64.pow(subdivisions)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_and_every_key() {
        let (view, client) = View::from_query("").unwrap();
        assert_eq!(view, View::default());
        assert_eq!(client, None);
        let (view, client) = View::from_query(
            "models=flat,gouraud,phong&pair=flat,phong&light=spot&az=10&el=-5&dist=4&cutoff=15\
             &exponent=2&shininess=0.5&specular=phong&components=diffuse,specular&mesh=icosphere\
             &subdivisions=2&local=1&twosided=1&size=256&overlay=wireframe&row=40&client=abc1",
        )
        .unwrap();
        assert_eq!(view.models.len(), 3);
        assert_eq!(view.pair, (ShadingModel::Flat, ShadingModel::Phong));
        assert_eq!(view.mesh, MeshChoice::Icosphere { subdivisions: 2 });
        assert_eq!(client.as_deref(), Some("abc1"));
        assert!(view
            .command(None, 40)
            .contains("--mesh icosphere:subdivisions=2"));
        assert!(view.command(None, 40).ends_with(" --profile row:40"));
        assert_eq!(View::default().row, None);
    }

    #[test]
    fn a_server_given_a_model_starts_on_it() {
        let initial = View::initial(true);
        let (view, _) = View::from_query_on("", &initial).unwrap();
        assert_eq!(view.mesh, MeshChoice::Scene);
        // The page names the sphere when the user picks it.
        let (view, _) = View::from_query_on("mesh=uv-sphere", &initial).unwrap();
        assert_eq!(
            view.mesh,
            MeshChoice::UvSphere {
                slices: 12,
                stacks: 8
            }
        );
        assert_eq!(View::initial(false), View::default());
    }

    #[test]
    fn a_preview_is_half_the_side_with_the_row_scaled() {
        let (view, _) = View::from_query("size=512&row=301&preview=1").unwrap();
        assert!(view.preview);
        let preview = view.preview_view();
        assert_eq!(
            (preview.size, preview.row, preview.preview),
            (256, Some(150), false)
        );
        let (small, _) = View::from_query("size=64&preview=1").unwrap();
        assert_eq!(small.preview_view().size, 64);
        // Dense built-in meshes are drawn coarser, light ones as they are.
        assert_eq!(view.preview_view().mesh, view.mesh);
        for (query, mesh) in [
            (
                "mesh=icosphere&subdivisions=6",
                MeshChoice::Icosphere { subdivisions: 4 },
            ),
            (
                "mesh=icosphere&subdivisions=4",
                MeshChoice::Icosphere { subdivisions: 4 },
            ),
            (
                "slices=256&stacks=128",
                MeshChoice::UvSphere {
                    slices: 64,
                    stacks: 32,
                },
            ),
            (
                "slices=64&stacks=8",
                MeshChoice::UvSphere {
                    slices: 64,
                    stacks: 8,
                },
            ),
            ("mesh=scene", MeshChoice::Scene),
        ] {
            let (v, _) = View::from_query(query).unwrap();
            assert_eq!(v.preview_view().mesh, mesh, "{query}");
        }
        assert!(View::from_query("preview=2").is_err());
    }

    #[test]
    fn every_bad_value_is_refused_with_its_reason() {
        for (query, reason) in [
            ("size=63", "size must be between 64 and 1024"),
            ("size=99999999999", "size must be a whole number"),
            ("shininess=nan", "shininess must be between"),
            ("shininess=1e40", "shininess must be between"),
            ("az=x", "az must be a number"),
            ("models=phong", "2 to 4"),
            ("models=phong,phong", "twice"),
            (
                "models=flat,phong&pair=gouraud,phong",
                "not one of the models",
            ),
            ("pair=phong,phong", "two different"),
            ("size=64&size=64", "more than once"),
            ("colour=red", "unknown parameter 'colour'"),
            ("mesh=../../etc/passwd", "mesh must be"),
            ("slices=1000", "slices must be between 3 and 256"),
            ("subdivisions=7", "subdivisions must be between 0 and 6"),
            ("local=yes", "local must be 0 or 1"),
            ("overlay=arrows", "unknown overlay"),
            ("size=256&row=256", "row must be between 0 and 255"),
            ("row=-1", "row must be a whole number"),
            ("row=5000", "row must be between 0 and 1023"),
            ("client=a%20b", "client must be"),
            ("az=%zz", "malformed %-escape"),
            ("az=%ff", "not UTF-8"),
        ] {
            let err = View::from_query(query).unwrap_err();
            assert!(err.contains(reason), "{query}: {err}");
        }
        let long = format!("az={}", "1".repeat(MAX_QUERY));
        assert!(View::from_query(&long).unwrap_err().contains("at most"));
    }
}
