//! The Rust uniform structs (src/gpu/uniforms.rs) against the block layout
//! glslang actually chose, read from the compiled SPIR-V: every member's
//! Offset decoration, the light array's stride and length, the object
//! array's stride, and each block's size.

use std::collections::HashMap;
use std::mem::{offset_of, size_of};

use shadelab::gpu::shaders;
use shadelab::gpu::uniforms::{GpuLight, GpuMaterial, ObjectBlock, SceneBlock};
use shadelab::lighting::MAX_LIGHTS;

const OP_NAME: u32 = 5;
const OP_MEMBER_NAME: u32 = 6;
const OP_CONSTANT: u32 = 43;
const OP_TYPE_ARRAY: u32 = 28;
const OP_TYPE_RUNTIME_ARRAY: u32 = 29;
const OP_DECORATE: u32 = 71;
const OP_MEMBER_DECORATE: u32 = 72;
const DECORATION_ARRAY_STRIDE: u32 = 6;
const DECORATION_OFFSET: u32 = 35;

/// What the layout test needs from a SPIR-V module.
#[derive(Default)]
struct Reflection {
    names: HashMap<u32, String>,
    member_names: HashMap<(u32, u32), String>,
    offsets: HashMap<(u32, u32), u32>,
    array_strides: HashMap<u32, u32>,
    /// array type id -> length constant id
    array_lengths: HashMap<u32, u32>,
    /// runtime (unsized) array type ids
    runtime_arrays: Vec<u32>,
    constants: HashMap<u32, u32>,
}

fn string_at(words: &[u32]) -> String {
    let bytes: Vec<u8> = words
        .iter()
        .flat_map(|w| w.to_le_bytes())
        .take_while(|&b| b != 0)
        .collect();
    String::from_utf8(bytes).expect("SPIR-V strings are UTF-8")
}

fn reflect(spirv: &[u8]) -> Reflection {
    let words: Vec<u32> = spirv
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    assert_eq!(words[0], 0x0723_0203, "SPIR-V magic number");
    let mut r = Reflection::default();
    let mut i = 5;
    while i < words.len() {
        let count = (words[i] >> 16) as usize;
        let op = words[i] & 0xffff;
        let operands = &words[i + 1..i + count];
        match op {
            OP_NAME => {
                r.names.insert(operands[0], string_at(&operands[1..]));
            }
            OP_MEMBER_NAME => {
                r.member_names
                    .insert((operands[0], operands[1]), string_at(&operands[2..]));
            }
            OP_MEMBER_DECORATE if operands[2] == DECORATION_OFFSET => {
                r.offsets.insert((operands[0], operands[1]), operands[3]);
            }
            OP_DECORATE if operands[1] == DECORATION_ARRAY_STRIDE => {
                r.array_strides.insert(operands[0], operands[2]);
            }
            OP_TYPE_ARRAY => {
                r.array_lengths.insert(operands[0], operands[2]);
            }
            OP_TYPE_RUNTIME_ARRAY => {
                r.runtime_arrays.push(operands[0]);
            }
            OP_CONSTANT => {
                r.constants.insert(operands[1], operands[2]);
            }
            _ => {}
        }
        i += count.max(1);
    }
    r
}

impl Reflection {
    /// The laid-out type called `name`. Function-local copies of a struct
    /// (`Light light = scene.lights[i]`) get their own, undecorated type of
    /// the same name, so the one with Offset decorations is the block's.
    fn type_named(&self, name: &str) -> u32 {
        let mut ids = self
            .names
            .iter()
            .filter(|(id, n)| n.as_str() == name && self.offsets.contains_key(&(**id, 0)));
        let id = *ids
            .next()
            .unwrap_or_else(|| panic!("no laid-out type {name} in SPIR-V"))
            .0;
        assert!(ids.next().is_none(), "two laid-out types named {name}");
        id
    }

    /// Member name -> offset for struct `name`.
    fn members(&self, name: &str) -> HashMap<String, u32> {
        let id = self.type_named(name);
        self.member_names
            .iter()
            .filter(|((t, _), _)| *t == id)
            .map(|((t, m), member)| (member.clone(), self.offsets[&(*t, *m)]))
            .collect()
    }
}

fn assert_members(r: &Reflection, glsl: &str, rust: &[(&str, usize)]) {
    let members = r.members(glsl);
    assert_eq!(
        members.len(),
        rust.len(),
        "{glsl}: member count, GLSL has {members:?}"
    );
    for (name, offset) in rust {
        assert_eq!(
            members.get(*name).copied(),
            Some(*offset as u32),
            "{glsl}.{name}: GLSL offset vs Rust offset"
        );
    }
}

fn check_module(spirv: &[u8], module: &str) {
    let r = reflect(spirv);
    assert_members(
        &r,
        "SceneBlock",
        &[
            ("projection", offset_of!(SceneBlock, projection)),
            ("global_ambient", offset_of!(SceneBlock, global_ambient)),
            ("lights", offset_of!(SceneBlock, lights)),
        ],
    );
    assert_members(
        &r,
        "Light",
        &[
            ("position", offset_of!(GpuLight, position)),
            ("ambient", offset_of!(GpuLight, ambient)),
            ("diffuse", offset_of!(GpuLight, diffuse)),
            ("specular", offset_of!(GpuLight, specular)),
            ("spot_direction", offset_of!(GpuLight, spot_direction)),
            ("spot_cos_cutoff", offset_of!(GpuLight, spot_cos_cutoff)),
            ("attenuation", offset_of!(GpuLight, attenuation)),
            ("spot_exponent", offset_of!(GpuLight, spot_exponent)),
        ],
    );
    assert_members(
        &r,
        "Material",
        &[
            ("ambient", offset_of!(GpuMaterial, ambient)),
            ("diffuse", offset_of!(GpuMaterial, diffuse)),
            ("specular", offset_of!(GpuMaterial, specular)),
            ("emission", offset_of!(GpuMaterial, emission)),
            ("shininess", offset_of!(GpuMaterial, shininess)),
        ],
    );
    assert_members(
        &r,
        "ObjectBlock",
        &[
            ("model_view", offset_of!(ObjectBlock, model_view)),
            ("normal_matrix", offset_of!(ObjectBlock, normal_matrix)),
            ("front", offset_of!(ObjectBlock, front)),
            ("back", offset_of!(ObjectBlock, back)),
            (
                "base_colour_transform",
                offset_of!(ObjectBlock, base_colour_transform),
            ),
            (
                "emissive_transform",
                offset_of!(ObjectBlock, emissive_transform),
            ),
            ("texcoord_sets", offset_of!(ObjectBlock, texcoord_sets)),
            ("padding0", offset_of!(ObjectBlock, padding)),
            ("padding1", offset_of!(ObjectBlock, padding) + 16),
            ("padding2", offset_of!(ObjectBlock, padding) + 32),
            ("padding3", offset_of!(ObjectBlock, padding) + 48),
            ("padding4", offset_of!(ObjectBlock, padding) + 64),
        ],
    );
    // The decorated arrays: the light array (sized) and, in a module that
    // reads the storage buffer (an instanced one, and the overlay), the
    // object array (unsized, indexed by the instance); the shaders of a draw
    // of one object read its block as a uniform buffer instead.
    assert!(r.runtime_arrays.len() <= 1, "{module}: one object array");
    assert_eq!(
        r.array_strides.len(),
        1 + r.runtime_arrays.len(),
        "{module}: expected the light array and the object arrays"
    );
    if let Some(&objects) = r.runtime_arrays.first() {
        assert_eq!(
            r.array_strides.get(&objects).map(|&s| s as usize),
            Some(size_of::<ObjectBlock>()),
            "{module}: object array stride"
        );
    }
    let (&array, &stride) = r
        .array_strides
        .iter()
        .find(|(id, _)| !r.runtime_arrays.contains(id))
        .unwrap();
    assert_eq!(
        stride as usize,
        size_of::<GpuLight>(),
        "{module}: light array stride"
    );
    assert_eq!(
        r.constants[&r.array_lengths[&array]] as usize, MAX_LIGHTS,
        "{module}: MAX_LIGHTS"
    );
    // std140 sizes: the last member's end rounded up to 16.
    let light_end = offset_of!(SceneBlock, lights) + MAX_LIGHTS * stride as usize;
    assert_eq!(
        size_of::<SceneBlock>(),
        light_end,
        "{module}: SceneBlock size"
    );
    assert_eq!(
        size_of::<GpuMaterial>(),
        (offset_of!(GpuMaterial, shininess) + 4).div_ceil(16) * 16
    );
    assert_eq!(
        size_of::<ObjectBlock>(),
        offset_of!(ObjectBlock, padding) + 5 * 16
    );
    assert_eq!(size_of::<ObjectBlock>(), 512);
}

#[test]
fn rust_uniform_structs_match_the_glsl_blocks_in_every_lit_shader() {
    check_module(shaders::VERTEX_LIT_VERT, "vertex_lit.vert");
    check_module(
        shaders::VERTEX_LIT_VERT_TWO_SIDED_FLAT,
        "vertex_lit.vert (two-sided, flat)",
    );
    check_module(shaders::PIXEL_LIT_FRAG, "pixel_lit.frag");
    check_module(
        shaders::PIXEL_LIT_FRAG_VERTEX_COLOUR,
        "pixel_lit.frag (vertex colour)",
    );
    // The textured variants read the transforms and coordinate sets.
    check_module(
        shaders::VERTEX_LIT_VERT_FLAT_BASE_TEXTURE_EMISSIVE_TEXTURE,
        "vertex_lit.vert (flat, both textures)",
    );
    check_module(
        shaders::PIXEL_LIT_VERT_BASE_TEXTURE,
        "pixel_lit.vert (base-colour texture)",
    );
    check_module(
        shaders::PIXEL_LIT_FRAG_VERTEX_COLOUR_EMISSIVE_TEXTURE,
        "pixel_lit.frag (vertex colour, emissive texture)",
    );
    // Instanced: the shaders read the storage buffer.
    check_module(
        shaders::VERTEX_LIT_VERT_TWO_SIDED_INSTANCED,
        "vertex_lit.vert (two-sided, instanced)",
    );
    check_module(
        shaders::PIXEL_LIT_FRAG_INSTANCED,
        "pixel_lit.frag (instanced)",
    );
    check_module(
        shaders::PIXEL_LIT_VERT_INSTANCED,
        "pixel_lit.vert (instanced)",
    );
    // The overlay reads the same blocks to place its lines on the edges.
    check_module(shaders::OVERLAY_VERT, "overlay.vert");
    // The normals read the object blocks to draw the normals the lighting used.
    check_module(shaders::OVERLAY_NORMALS_VERT, "overlay_normals.vert");
    check_module(
        shaders::OVERLAY_NORMALS_VERT_FACES,
        "overlay_normals.vert (faces)",
    );
}
