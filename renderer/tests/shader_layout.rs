//! The WGSL mirrors the Rust: naga reflects each shader, every struct's size and field offsets are
//! compared with the Rust `#[repr(C)]` type, and every constant shared with Rust has its value.

use placement::{CellSlot, GridRaw, LensRaw};
use renderer::raw::GlobalsRaw;
use std::mem::{offset_of, size_of};

fn reflect_source(source: &str) -> (naga::Module, naga::proc::Layouter) {
    let module = naga::front::wgsl::parse_str(source).expect("the shader parses");
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(&module)
    .expect("the shader validates");
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).expect("layouts compute");
    (module, layouter)
}

/// (size, [(field, offset)]) of the WGSL struct `name` in `source`.
fn wgsl_struct_in(source: &str, name: &str) -> (u32, Vec<(String, u32)>) {
    let (module, layouter) = reflect_source(source);
    let (handle, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no struct {name}"));
    match &ty.inner {
        naga::TypeInner::Struct { members, span } => {
            assert_eq!(*span, layouter[handle].size);
            (
                *span,
                members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect(),
            )
        }
        other => panic!("{name} is not a struct: {other:?}"),
    }
}

macro_rules! assert_mirrors {
    ($wgsl:literal, $rust:ty, [$(($field:literal, $rust_field:ident)),* $(,)?]) => {
        assert_mirrors!(&renderer::HASHED_WGSL, $wgsl, $rust, [$(($field, $rust_field)),*])
    };
    ($source:expr, $wgsl:literal, $rust:ty, [$(($field:literal, $rust_field:ident)),* $(,)?]) => {{
        let (size, members) = wgsl_struct_in($source, $wgsl);
        assert_eq!(size as usize, size_of::<$rust>(), "size of {}", $wgsl);
        let expected: Vec<(String, u32)> = vec![$(($field.to_string(), offset_of!($rust, $rust_field) as u32)),*];
        assert_eq!(members, expected, "fields and offsets of {}", $wgsl);
    }};
}

#[test]
fn lens_struct_mirrors_the_layout_file() {
    assert_mirrors!(
        "Lens",
        LensRaw,
        [
            ("center", center),
            ("radius", radius),
            ("axis", axis),
            ("spacing", spacing)
        ]
    );
}

#[test]
fn hash_structs_mirror_the_layout_file() {
    assert_mirrors!(
        "CellSlot",
        CellSlot,
        [("key", key), ("start", start), ("count", count)]
    );
    assert_mirrors!(
        "Grid",
        GridRaw,
        [
            ("origin", origin),
            ("cell_size", cell_size),
            ("dims", dims),
            ("mode", mode),
            ("slot_mask", slot_mask),
            ("max_probe", max_probe),
            ("max_cell_count", max_cell_count),
            ("pad", _pad)
        ]
    );
}

#[test]
fn globals_uniform_mirrors_its_rust_struct() {
    assert_mirrors!(
        "Globals",
        GlobalsRaw,
        [
            ("eye", eye),
            ("tan_half_fov", tan_half_fov),
            ("forward", forward),
            ("aspect", aspect),
            ("right", right),
            ("width", width),
            ("up", up),
            ("height", height),
            ("pigment", pigment),
            ("ior", ior),
            ("environment", environment),
            ("rhabdom", rhabdom),
            ("rhabdom_color", rhabdom_color),
            ("depth", depth),
            ("proxy_offset", proxy_offset),
            ("facet_pixels", facet_pixels),
            ("near", near),
            ("far", far),
            ("background", background),
            ("aperture", aperture),
            ("grid", grid),
            ("focus", focus),
            ("facet_r1", facet_r1),
            ("facet_r2", facet_r2),
            ("facet_thickness", facet_thickness),
            ("cone_ior", cone_ior),
            ("facet_depth", facet_depth),
            ("sample_pass", sample_pass),
            ("spp", spp),
            ("sample_from", sample_from),
            ("sample_to", sample_to),
        ]
    );
}

#[test]
fn facet_ranges_mirror_the_layout_file() {
    assert_mirrors!(
        "FacetRange",
        placement::FacetRaw,
        [
            ("start", start),
            ("count", count),
            ("reach", reach),
            ("pad", _pad)
        ]
    );
}

#[test]
fn wgsl_cell_hash_is_the_cpu_hash() {
    // The shader's finaliser must match placement::cell_hash, or sparse lookups would miss.
    let text = renderer::HASHED_WGSL.as_str();
    for constant in ["0x85ebca6bu", "0xc2b2ae35u", "(h >> 16u)", "(h >> 13u)"] {
        assert!(text.contains(constant), "cell_hash uses {constant}");
    }
    assert_eq!(placement::cell_hash(1), 0x514e_28b7);
}

#[test]
fn uv_grid_shader_validates_and_mirrors_its_structs() {
    use renderer::raw::UvGridRaw;
    assert_mirrors!(
        &renderer::UV_GRID_WGSL,
        "UvGrid",
        UvGridRaw,
        [
            ("cells", cells),
            ("radius", radius),
            ("spacing", spacing),
            ("steps", steps),
            ("pad0", _pad0),
            ("pad1", _pad1),
            ("pad2", _pad2)
        ]
    );
    let (size, _) = wgsl_struct_in(&renderer::UV_GRID_WGSL, "Globals");
    assert_eq!(
        size as usize,
        size_of::<GlobalsRaw>(),
        "both methods share Globals"
    );
}

#[test]
fn facet_shader_validates_and_shares_the_structs() {
    for name in ["Globals", "Lens", "FacetRange"] {
        assert_eq!(
            wgsl_struct_in(&renderer::FACETS_WGSL, name),
            wgsl_struct_in(&renderer::HASHED_WGSL, name),
            "the facet pass and the shading pass read the same {name}"
        );
    }
}

#[test]
fn every_presets_stage_constants_are_overrides_of_both_shaders() {
    use renderer::{Optics, Preset, Stages};
    for source in [&*renderer::HASHED_WGSL, &*renderer::UV_GRID_WGSL] {
        let (module, _) = reflect_source(source);
        let overrides: Vec<String> = module
            .overrides
            .iter()
            .filter_map(|(_, o)| o.name.clone())
            .collect();
        for preset in Preset::ALL {
            let stages = Stages::of(
                &preset.quality(),
                &Optics::DEFAULT,
                &renderer::Camera::toward(glam::DVec3::ZERO, glam::DVec3::Z, 3.0, 30.0),
            );
            let constants = stages.constants();
            let names: Vec<&str> = constants.iter().map(|(name, _)| *name).collect();
            assert_eq!(
                names.len(),
                overrides.len(),
                "{} sets every override",
                preset.name()
            );
            for name in names {
                assert!(overrides.iter().any(|o| o == name), "{name} is an override");
            }
            // The constants specialise the module into one that still validates.
            let values: naga::back::PipelineConstants = constants
                .iter()
                .map(|(name, value)| (name.to_string(), *value))
                .collect();
            let info = naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::all(),
            )
            .validate(&module)
            .unwrap();
            naga::back::pipeline_constants::process_overrides(&module, &info, None, &values)
                .unwrap_or_else(|e| panic!("{} specialises: {e}", preset.name()));
        }
    }
}

#[test]
fn every_shader_holds_the_rust_value_of_each_shared_constant_and_uses_it() {
    use renderer::{ShaderValue, SHADER_CONSTANTS};
    let sources = [
        ("hashed", &*renderer::HASHED_WGSL),
        ("facets", &*renderer::FACETS_WGSL),
        ("uv-grid", &*renderer::UV_GRID_WGSL),
    ];
    for (name, source) in sources {
        // A shader that defined one of them again would not parse: WGSL refuses a second
        // declaration of a name.
        let (module, _) = reflect_source(source);
        for (constant, value) in SHADER_CONSTANTS {
            let (_, declared) = module
                .constants
                .iter()
                .find(|(_, c)| c.name.as_deref() == Some(constant))
                .unwrap_or_else(|| panic!("the {name} shader declares {constant}"));
            let literal = &module.global_expressions[declared.init];
            let holds = match (literal, value) {
                (naga::Expression::Literal(naga::Literal::U32(v)), ShaderValue::U32(r)) => v == r,
                (naga::Expression::Literal(naga::Literal::F32(v)), ShaderValue::F32(r)) => v == r,
                _ => false,
            };
            assert!(
                holds,
                "{name}: {constant} is {literal:?}, Rust says {value:?}"
            );
        }
    }
    // Each is used by the hand-written WGSL (the code after the generated prelude, comments
    // left out).
    let written: String = sources
        .iter()
        .flat_map(|(_, s)| {
            s[s.find("// Shared by every method")
                .expect("common.wgsl follows")..]
                .lines()
        })
        .map(|line| line.split("//").next().unwrap_or_default().to_owned() + "\n")
        .collect();
    for (constant, _) in SHADER_CONSTANTS {
        let used = written.match_indices(constant).any(|(at, _)| {
            let after = written[at + constant.len()..].chars().next();
            !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
        });
        assert!(used, "no shader uses {constant}");
    }
}
