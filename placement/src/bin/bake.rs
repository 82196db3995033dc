//! `bake`: place lenses on a mesh and write a `.lens` layout. A thin command line over
//! [`placement::bake`].

use anyhow::Context;
use clap::{Parser, ValueEnum};
use placement::{
    BakeError, BakeOptions, EyeChoice, HexOptions, Placement, PoissonOptions, Progress, RadiusMode,
    Target, Units,
};
use std::path::PathBuf;
use std::process::ExitCode;

/// Place compound-eye lenses on a mesh from its geometry alone (never its UVs) and bake them,
/// with a spatial hash and the mesh, into a .lens layout for the renderer.
///
/// Examples:
///   bake assets/hemisphere.obj -o eye.lens                    (5000 lenses, hexagonal packing)
///   bake assets/hemisphere.obj -o eye.lens --count 20000 --report eye.json
///   bake head.glb --select left_eye -o left.lens --spacing 0.02
///   bake LEye.stl -o fly.lens --count 750 --units m
///   bake eye.obj -o measured.lens --method import --lenses ommatidia.csv
///   bake --lenses AM_60185-real.eye --eye left -o bee.lens     (no mesh: the surface is rebuilt)
///   bake LEye.stl --directions left_axes.csv -o fly.lens --units m (measured axes on a mesh)
///   bake --lenses AM_60185-real.eye --eye left -o bee.lens --export-gltf bee.glb  (for Blender)
#[derive(Parser, Debug)]
#[command(name = "bake", version, verbatim_doc_comment)]
struct Args {
    /// The eye mesh: .obj, .gltf, .glb or .stl (binary or ASCII). Leave it out with --lenses to
    /// rebuild the corneal surface from the lens centres themselves.
    #[arg(required_unless_present = "lenses")]
    mesh: Option<PathBuf>,
    /// The layout file to write.
    #[arg(short, long, value_name = "OUT.lens")]
    output: PathBuf,
    /// How lens centres are made: `hex` relaxes a Poisson set into near-hexagonal packing like a real
    /// eye; `poisson` is Poisson-disk sampling; `import` reads measured lenses from --lenses
    /// [default: import with --lenses, else hex].
    #[arg(long, value_enum)]
    method: Option<MethodArg>,
    /// Exactly this many lenses [default: 5000 unless --spacing is given].
    #[arg(long, conflicts_with = "spacing")]
    count: Option<usize>,
    /// Lens spacing (hexagonal-lattice distance between neighbouring centres); the count follows
    /// from the surface area.
    #[arg(long)]
    spacing: Option<f64>,
    /// Random seed; the same inputs and seed give a byte-identical layout.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Place lenses only on the faces of this object, group, node or material.
    #[arg(long, value_name = "NAME")]
    select: Option<String>,
    /// Keep only the faces that face this way (within 90 degrees, or acos(COS) with a fourth value).
    /// A closed mesh (a micro-CT eye) keeps its outer side without it: the faces seen from outside
    /// on the eye's side (rays from each face toward the cap of directions the eye looks into, the
    /// way from its fitted sphere's centre to its centroid); this chooses the side instead.
    /// Example: --facing 0,1,0
    #[arg(long, value_name = "X,Y,Z[,COS]", value_parser = parse_facing)]
    facing: Option<(glam::DVec3, f64)>,
    /// The normal of the eye's equator: the plane through the lenses' centroid across which each
    /// lens's rhabdomere pattern (render --rhabdom fly) is mirrored, pointing to the dorsal half
    /// [default: +z, or +y where the eye looks within about 25 degrees of z].
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_direction)]
    equator: Option<glam::DVec3>,
    /// Bake every face of a closed mesh, both sides, instead of its outer side.
    #[arg(long, conflicts_with = "facing")]
    whole_mesh: bool,
    /// Measured lenses: CSV x,y,z[,nx,ny,nz[,r]] (header optional or named columns) or a
    /// CompoundRay .eye file (x y z dx dy dz acceptance focal_offset, mm). Their axes are used as
    /// the optical axes, as given. Without a mesh the corneal surface is rebuilt from the centres:
    /// triangulated in a chart of the eye's best-fit sphere, triangles longer than 2 spacings left
    /// open.
    #[arg(long, value_name = "FILE", required_if_eq("method", "import"))]
    lenses: Option<PathBuf>,
    /// Which eye of a --lenses file that holds several (a bee .eye holds both). The file is split
    /// into its connected eyes (lenses within 3 spacings of each other); of two, the one at
    /// smaller x is the left: CompoundRay's head frame has -z forward and +y up, so +x is the
    /// animal's right. `all` bakes every eye into one layout. [default: the file's only eye]
    #[arg(long, value_enum)]
    eye: Option<EyeArg>,
    /// Measured optical axes only (CSV x,y,z directions, one per ommatidium, e.g. Buchner's
    /// Drosophila map): one lens per direction, placed where the mesh's normal equals it (the
    /// inverse of its Gauss map; on a closed shell, the outermost such point), with that direction
    /// as its axis. Directions the mesh's normals do not reach are refused.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with = "lenses",
        requires = "mesh"
    )]
    directions: Option<PathBuf>,
    /// Largest angle (degrees) --directions accepts between a direction and the nearest surface normal
    /// (with --direction-map exact).
    #[arg(long, default_value_t = BakeOptions::DEFAULT.direction_tolerance, requires = "directions")]
    direction_tolerance: f64,
    /// How --directions places its lenses: `exact`, where the mesh's own normal equals each
    /// direction (for smooth meshes whose normals reach every direction), or `stretched`, for
    /// scans: the map's field of view laid over the eye's rim to rim through an ellipsoid fitted to
    /// the mesh (where the eye reaches a direction, where the ellipsoid's normal equals it; beyond,
    /// drawn in toward the centre so the outermost lenses sit half a spacing inside the rim). The
    /// axes are the directions as given either way.
    #[arg(long, value_enum, default_value = "exact", requires = "directions")]
    direction_map: DirectionMapArg,
    /// One radius for every lens [default: half the distance to the nearest neighbour, so that
    /// neighbouring spheres touch].
    #[arg(long, conflicts_with = "cover")]
    radius: Option<f64>,
    /// Grow each radius until every surface point lies under a sphere.
    #[arg(long)]
    cover: bool,
    /// Length unit recorded in the layout [default: m for glTF, unspecified otherwise].
    #[arg(long, value_parser = ["unspecified", "m", "mm", "um"])]
    units: Option<String>,
    /// Poisson candidates per lens.
    #[arg(long, default_value_t = PoissonOptions::DEFAULT.oversampling)]
    oversampling: f64,
    /// Hex relaxation stops when no lens moves more than this fraction of the spacing.
    #[arg(long, default_value_t = HexOptions::DEFAULT.tolerance)]
    hex_tolerance: f64,
    /// Hex relaxation stops after this many iterations regardless.
    #[arg(long, default_value_t = HexOptions::DEFAULT.max_iterations)]
    hex_iterations: usize,
    /// Hash cell side as a multiple of the largest lens diameter (smaller: fewer lenses a cell to test,
    /// more cells to walk).
    #[arg(long, default_value_t = placement::HashOptions::DEFAULT.cell_scale)]
    hash_cell_scale: f32,
    /// Write the packing report (JSON) here.
    #[arg(long, value_name = "JSON")]
    report: Option<PathBuf>,
    /// Write the lenses as CSV id,x,y,z,nx,ny,nz,r,spacing,ox,oy,oz,mirror (world coordinates;
    /// ox,oy,oz and mirror the rhabdomere pattern's orientation, which --lenses reads back) here.
    #[arg(long, value_name = "CSV")]
    export_csv: Option<PathBuf>,
    /// Write the lenses as a CompoundRay .eye file here (what the insect sees): one ommatidium a line,
    /// `px py pz dx dy dz acceptance focal_offset`, mm. The acceptance angle is the rhabdom's
    /// angular diameter d/f (d = 2 x 0.25 x the lens spacing, f = the pigment depth 1.518 r behind
    /// the centre), the focal offset is f; lenses imported from a .eye keep the file's own values.
    #[arg(long, value_name = "FILE.eye")]
    export_eye: Option<PathBuf>,
    /// One acceptance angle (radians) for every lens of --export-eye.
    #[arg(long, value_name = "RADIANS", requires = "export_eye")]
    acceptance: Option<f64>,
    /// Write the eye as binary glTF here, for Blender, three.js and path tracers: the lenses as
    /// glass spheres (KHR_materials_transmission, _ior 1.491, _volume), the pigment shell with a
    /// dark rhabdom disk a lens, and the cornea envelope (clear, index 1: for reference only), in
    /// metres (the layout's unit converted; an unspecified unit is taken as metres).
    #[arg(long, value_name = "FILE.glb")]
    export_gltf: Option<PathBuf>,
    /// How --export-gltf writes the per-lens spheres and disks: `gpu` as EXT_mesh_gpu_instancing
    /// (marked required), `nodes` as one plain node each, for tools without the extension.
    #[arg(long, value_enum, default_value = "gpu", requires = "export_gltf")]
    gltf_instances: InstancesArg,
    /// How --export-gltf shades the pigment shell and rhabdoms: `emissive` in their colours, as the
    /// renderers see them whatever lights them (a path tracer then draws the same model), or
    /// `diffuse`, lit by the scene through the lenses.
    #[arg(long, value_enum, default_value = "emissive", requires = "export_gltf")]
    gltf_layers: LayersArg,
    /// --export-gltf writes facet lenses instead of spheres: the corneal lens over each lens's
    /// facet and its crystalline cone, as closed glass solids, from the named preset (render
    /// --lens facet --optics draws the same): `drosophila` (Stavenga 2003) or `apis`.
    #[arg(long, value_name = "PRESET", value_parser = ["drosophila", "apis"], requires = "export_gltf")]
    gltf_facet_lens: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum LayersArg {
    Emissive,
    Diffuse,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum DirectionMapArg {
    Exact,
    Stretched,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum InstancesArg {
    Gpu,
    Nodes,
}

/// Comma-separated numbers.
fn parse_numbers(text: &str) -> Result<Vec<f64>, String> {
    text.split(',')
        .map(|t| t.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("'{text}': {e}"))
}

fn parse_facing(text: &str) -> Result<(glam::DVec3, f64), String> {
    match parse_numbers(text)?[..] {
        [x, y, z] => Ok((glam::DVec3::new(x, y, z), 0.0)),
        [x, y, z, c] if (-1.0..=1.0).contains(&c) => Ok((glam::DVec3::new(x, y, z), c)),
        _ => Err(format!(
            "'{text}': expected X,Y,Z or X,Y,Z,COS with COS in [-1, 1]"
        )),
    }
}

fn parse_direction(text: &str) -> Result<glam::DVec3, String> {
    match parse_numbers(text)?[..] {
        [x, y, z] if glam::DVec3::new(x, y, z).length() > 0.0 => Ok(glam::DVec3::new(x, y, z)),
        _ => Err(format!("'{text}': expected a nonzero direction X,Y,Z")),
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum EyeArg {
    Left,
    Right,
    All,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum MethodArg {
    Poisson,
    Hex,
    Import,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // The flag that answers the library's question is the command line's to name.
            let hint = match error.downcast_ref::<BakeError>() {
                Some(BakeError::WhichEye { .. }) => " (--eye left|right|all)",
                _ => "",
            };
            eprintln!("error: {error:#}{hint}");
            // Bad input is 2; anything else (an internal failure) is 1.
            let input = error.downcast_ref::<BakeError>().is_some()
                || error.downcast_ref::<OutputError>().is_some();
            ExitCode::from(if input { 2 } else { 1 })
        }
    }
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct OutputError(String);

fn options(args: &Args) -> BakeOptions {
    let method = args.method.unwrap_or(if args.lenses.is_some() {
        MethodArg::Import
    } else {
        MethodArg::Hex
    });
    let placement = match (method, &args.directions) {
        (_, Some(path)) => Placement::Directions(path.clone()),
        (method, None) => match method {
            MethodArg::Poisson => Placement::Poisson,
            MethodArg::Hex => Placement::Hex,
            MethodArg::Import => Placement::Import(args.lenses.clone().unwrap_or_default()),
        },
    };
    let target = match (args.count, args.spacing) {
        (_, Some(s)) => Target::Spacing(s),
        (Some(n), None) => Target::Count(n),
        (None, None) => BakeOptions::DEFAULT.target,
    };
    let radius = match (args.radius, args.cover) {
        (Some(r), _) => RadiusMode::Fixed(r),
        (None, true) => RadiusMode::Cover,
        (None, false) => RadiusMode::HalfNearest,
    };
    let mut options = BakeOptions::DEFAULT
        .with_placement(placement)
        .with_target(target)
        .with_seed(args.seed)
        .with_select(args.select.clone())
        .with_radius(radius)
        .with_hex(
            HexOptions::DEFAULT
                .with_tolerance(args.hex_tolerance)
                .with_max_iterations(args.hex_iterations),
        );
    options.poisson = PoissonOptions::DEFAULT.with_oversampling(args.oversampling);
    options.facing = args.facing;
    options.equator = args.equator;
    if args.whole_mesh {
        options.outer_side = None;
    }
    options.hash = placement::HashOptions::DEFAULT.with_cell_scale(args.hash_cell_scale);
    options.units = args.units.as_deref().and_then(Units::from_name);
    options.direction_tolerance = args.direction_tolerance;
    options.direction_map = match args.direction_map {
        DirectionMapArg::Exact => placement::DirectionMap::Exact,
        DirectionMapArg::Stretched => placement::DirectionMap::Stretched,
    };
    options.eye = match args.eye {
        None => EyeChoice::Only,
        Some(EyeArg::Left) => EyeChoice::Left,
        Some(EyeArg::Right) => EyeChoice::Right,
        Some(EyeArg::All) => EyeChoice::All,
    };
    options
}

/// Refuses an output path that cannot be written before spending time on the bake.
fn check_writable(path: &std::path::Path, what: &str) -> Result<(), OutputError> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    if path.is_dir() {
        return Err(OutputError(format!(
            "{}: the {what} path is a directory",
            path.display()
        )));
    }
    if !dir.is_dir() {
        return Err(OutputError(format!(
            "{}: cannot write the {what}: directory {} does not exist",
            path.display(),
            dir.display()
        )));
    }
    let probe = dir.join(format!(".bake-write-test-{}", std::process::id()));
    std::fs::write(&probe, b"")
        .map_err(|e| OutputError(format!("{}: cannot write the {what}: {e}", path.display())))?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

fn run(args: &Args) -> anyhow::Result<()> {
    check_writable(&args.output, "layout")?;
    if let (Some(a), Some(path)) = (args.acceptance, &args.export_eye) {
        if !(a.is_finite() && a > 0.0) {
            return Err(OutputError(format!(
                "{}: the acceptance angle must be a positive number of radians, not {a}",
                path.display()
            ))
            .into());
        }
    }
    if let (None, Some(lenses), Some(method @ (MethodArg::Hex | MethodArg::Poisson))) =
        (&args.mesh, &args.lenses, args.method)
    {
        return Err(OutputError(format!(
            "{}: --method {} places lenses on a mesh; give one, or leave --method out to import these lenses",
            lenses.display(),
            if method == MethodArg::Hex { "hex" } else { "poisson" }
        ))
        .into());
    }
    for (path, what) in [
        (&args.report, "report"),
        (&args.export_csv, "CSV"),
        (&args.export_eye, ".eye file"),
        (&args.export_gltf, "glTF file"),
    ] {
        if let Some(path) = path {
            check_writable(path, what)?;
        }
    }
    let bar = indicatif::ProgressBar::new(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} {msg} {wide_bar} {pos}/{len}")
            .expect("valid template"),
    );
    let mut on_progress = |p| match p {
        Progress::Stage(stage) => {
            bar.set_length(0);
            bar.set_message(stage);
            bar.tick();
        }
        Progress::Relax {
            iteration,
            max,
            rms,
        } => {
            bar.set_length(max as u64);
            bar.set_position(iteration as u64);
            bar.set_message(format!("relaxing (centroids {rms:.1e} a away)"));
        }
    };
    let options = options(args);
    if let (Some(mesh), Some(lenses), Placement::Poisson | Placement::Hex) =
        (&args.mesh, &args.lenses, &options.placement)
    {
        return Err(OutputError(format!(
            "{}: --lenses {} is read only by --method import",
            mesh.display(),
            lenses.display()
        ))
        .into());
    }
    let baked = match (&args.mesh, &args.lenses) {
        (Some(mesh), _) => placement::bake(mesh, &options, &mut on_progress)?,
        (None, Some(lenses)) => placement::bake_points(lenses, &options, &mut on_progress)?,
        (None, None) => unreachable!("clap requires a mesh or --lenses"),
    };
    bar.finish_and_clear();
    let input = args
        .mesh
        .as_ref()
        .or(args.lenses.as_ref())
        .expect("an input");
    for warning in baked.report.warnings() {
        eprintln!("warning: {}: {warning}", input.display());
    }
    if baked.report.outer_side.is_some() {
        eprintln!("  (--facing X,Y,Z chooses the side instead, --whole-mesh keeps every face)");
    } else if baked.report.packing.open_cells > 0 {
        eprintln!(
            "  (for a closed eye mesh, --facing X,Y,Z keeps only the side that faces that way)"
        );
    }
    // Built before anything is written, so a refused export leaves no layout behind.
    let gltf = match &args.export_gltf {
        Some(path) => {
            if baked.layout.units() == Units::Unspecified {
                eprintln!(
                    "warning: {}: the layout's unit is unspecified; written as metres, glTF's unit (--units says otherwise)",
                    path.display()
                );
            }
            let options = placement::GltfOptions {
                instancing: match args.gltf_instances {
                    InstancesArg::Gpu => placement::Instancing::Gpu,
                    InstancesArg::Nodes => placement::Instancing::Nodes,
                },
                layers: match args.gltf_layers {
                    LayersArg::Emissive => placement::Layers::Emissive,
                    LayersArg::Diffuse => placement::Layers::Diffuse,
                },
                facet_lens: args
                    .gltf_facet_lens
                    .as_deref()
                    .and_then(placement::FacetLens::from_name),
                ..placement::GltfOptions::DEFAULT
            };
            let bytes = placement::gltf_eye(&baked.layout, &options)
                .map_err(|e| OutputError(format!("{}: {e}", path.display())))?;
            Some((path, bytes))
        }
        None => None,
    };
    baked
        .layout
        .write(&args.output)
        .map_err(|e| OutputError(e.to_string()))?;
    if let Some(path) = &args.report {
        let text = serde_json::to_string_pretty(&baked.report.to_json())
            .context("serialising the report")?;
        placement::write_atomically(path, text.as_bytes())
            .map_err(|e| OutputError(format!("{}: {e}", path.display())))?;
    }
    if let Some(path) = &args.export_csv {
        let layout = &baked.layout;
        let mut csv = String::from("id,x,y,z,nx,ny,nz,r,spacing,ox,oy,oz,mirror\n");
        for (i, (l, o)) in layout
            .lenses()
            .iter()
            .zip(layout.orientations())
            .enumerate()
        {
            let c = layout.world_center(i);
            csv += &format!(
                "{i},{},{},{},{},{},{},{},{},{},{},{},{}\n",
                c.x,
                c.y,
                c.z,
                l.axis[0],
                l.axis[1],
                l.axis[2],
                l.radius,
                l.spacing,
                o.x[0],
                o.x[1],
                o.x[2],
                o.mirror
            );
        }
        placement::write_atomically(path, csv.as_bytes())
            .map_err(|e| OutputError(format!("{}: {e}", path.display())))?;
    }
    if let Some(path) = &args.export_eye {
        if baked.layout.units() == Units::Unspecified {
            eprintln!(
                "warning: {}: the layout's unit is unspecified; written as millimetres (--units says otherwise)",
                path.display()
            );
        }
        let options = placement::EyeExportOptions {
            acceptance: args.acceptance,
            ..placement::EyeExportOptions::DEFAULT
        };
        let text = placement::compound_ray_eye(&baked.layout, &baked.imported, &options);
        placement::write_atomically(path, text.as_bytes())
            .map_err(|e| OutputError(format!("{}: {e}", path.display())))?;
    }
    if let Some((path, bytes)) = &gltf {
        placement::write_atomically(path, bytes)
            .map_err(|e| OutputError(format!("{}: {e}", path.display())))?;
    }
    eprintln!("{}", baked.report.summary());
    eprintln!("wrote {}", args.output.display());
    Ok(())
}
