// Shared by every method: the structs mirrored by `raw.rs` and `placement::layout` (a test checks
// them), the uniforms, and the optics of one glass sphere over its pigment layer. Each pipeline
// compiles this file followed by its own method's file.

struct Lens {
    center: vec3<f32>,
    radius: f32,
    axis: vec3<f32>,
    spacing: f32,
}

struct CellSlot {
    key: u32,
    start: u32,
    count: u32,
}

struct Grid {
    origin: vec3<f32>,
    cell_size: f32,
    dims: vec3<u32>,
    mode: u32,
    slot_mask: u32,
    max_probe: u32,
    max_cell_count: u32,
    pad: u32,
}

struct Globals {
    // Camera, relative to the layout origin.
    eye: vec3<f32>,
    tan_half_fov: f32,
    forward: vec3<f32>,
    aspect: f32,
    right: vec3<f32>,
    width: f32,
    up: vec3<f32>,
    height: f32,
    // Optics.
    pigment: vec3<f32>,
    ior: f32,
    environment: vec3<f32>,
    // Rhabdom radius as a fraction of each lens's local spacing.
    rhabdom: f32,
    rhabdom_color: vec3<f32>,
    // Pigment depth from the lens centre as a multiple of the lens radius (focal by default).
    depth: f32,
    // How far the proxy is pushed out along the normals: the largest lens radius.
    proxy_offset: f32,
    // With shortcuts, no supersampling where the first lens spans more pixels than this.
    facet_pixels: f32,
    // View-space depth range of the projection: it holds the whole eye.
    near: f32,
    far: f32,
    // Colour of camera samples that miss the eye.
    background: vec3<f32>,
    // A focusing camera: its aperture radius (0 for a pinhole) and the distance of the plane in
    // focus along `forward` (`camera.rs` has the model).
    aperture: f32,
    grid: Grid,
    focus: f32,
    // Facet lenses (FACET_LENS): the outer and inner radii of curvature and the thickness, in
    // lens spacings; the cone's index (the lens's is `ior`); the rhabdom plane's depth behind the
    // outer apex, in spacings.
    facet_r1: f32,
    facet_r2: f32,
    facet_thickness: f32,
    cone_ior: f32,
    facet_depth: f32,
    // Which of each pixel's samples the shading pass takes (`SamplePass` in `hashed.rs`).
    sample_pass: u32,
    // Samples a pixel takes (SPP), for the facet pass's layers.
    spp: u32,
    // The pixel's samples this pass takes: from `sample_from` up to, not including, `sample_to`
    // (a frame whose pixels ran past the driver's loop limit is drawn again in parts; see
    // `loops_cut_short`).
    sample_from: u32,
    sample_to: u32,
}

// The quality knobs that decide which stages run are pipeline constants (`quality::Stages`), not
// uniforms, so that each set compiles only the stages it uses: a SIMD rasteriser such as llvmpipe
// runs both sides of every branch, and pays for the code of a stage even where no pixel takes it.

// Most refraction/reflection events a ray may go through before it is shaded.
override MAX_EVENTS: u32 = 4u;
override FRESNEL: bool = true;
// Camera samples per pixel.
override SPP: u32 = 1u;
// Whether the samples past the first are taken only on lens outlines (Quality::outline_samples).
override OUTLINE_SAMPLES: bool = false;
// Whether stages the scene does not need are skipped (Quality::shortcuts).
override SHORTCUTS: bool = true;
// Whether reflections are looked up (not when the environment is black).
override REFLECTIONS: bool = true;
// Whether a ray landing far from its lens's axis is checked against the neighbours' rhabdoms.
override NEIGHBOUR_RHABDOMS: bool = true;
// How many reflections are traced as second paths (Quality::traced_reflections: 0 to 4).
override TRACED_REFLECTIONS: u32 = 1u;
// Whether each sample follows one of them, chosen by weight (Quality::sampled_reflections).
override SAMPLED_REFLECTIONS: bool = false;
// Whether the camera is a thin lens (`globals.aperture`, `globals.focus`) rather than a pinhole.
override APERTURE: bool = false;
// The rhabdom: 0, one disk of `globals.rhabdom` spacings; 1, the fly's rhabdomere tips
// (FLY_RHABDOMERES, generated from `optics::rhabdom`).
override RHABDOM_PATTERN: u32 = 0u;
// Whether each lens is a facet lens (`optics::facet_lens`) rather than a sphere.
override FACET_LENS: bool = false;
// How many of each pixel's samples take their first lens from the facet pass's layers
// (`Stages::facet_layers`); the rest walk the hash.
override FACET_LAYERS: u32 = 1u;
// Whether the environment is a map (`Optics::environment_map`); without one it is the uniform
// colour `globals.environment`, and a lookup needs no direction.
override ENVIRONMENT_MAP: bool = true;

// NO_LENS, FLOOR_FACET, FLOOR_REACH and the other constants shared with Rust come before this
// file, generated from `wgsl.rs`.
const INFINITY: f32 = 3.0e38;

// Unpolarised Fresnel reflectance for a ray meeting a surface at cos_i, from index n1 into n2.
fn fresnel(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let sin_t = n1 / n2 * sqrt(max(0.0, 1.0 - cos_i * cos_i));
    if (sin_t >= 1.0) {
        return 1.0;
    }
    let cos_t = sqrt(1.0 - sin_t * sin_t);
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    return 0.5 * (rs * rs + rp * rp);
}

// How far behind its centre the pigment layer of `lens` lies: `depth` radii behind a sphere's
// centre, a facet lens's back focal plane behind its apex.
fn layer_depth(lens: Lens) -> f32 {
    return select(globals.depth * lens.radius, globals.facet_depth * lens.spacing, FACET_LENS);
}

// The foot of the axis of `lens` on its pigment layer.
fn pigment_foot(lens: Lens) -> vec3<f32> {
    return lens.center - lens.axis * layer_depth(lens);
}

// Distance along the ray to the pigment plane of `lens` from either side, or INFINITY when the
// ray runs along it or the plane lies behind the origin (the layer is opaque both ways: a camera
// behind an open eye sees its back).
fn layer_t(origin: vec3<f32>, dir: vec3<f32>, lens: Lens) -> f32 {
    let facing = dot(dir, lens.axis);
    let t = dot(pigment_foot(lens) - origin, lens.axis) / facing;
    return select(INFINITY, t, abs(facing) > 1e-6 && t >= 0.0);
}

// Distance along the ray to the pigment plane of `lens` from its front (light heading into the
// eye), or INFINITY when the ray moves away from it.
fn plane_t(origin: vec3<f32>, dir: vec3<f32>, lens: Lens) -> f32 {
    return select(INFINITY, layer_t(origin, dir, lens), dot(dir, lens.axis) < 0.0);
}

// Nearest entry of the ray into `lens` from outside beyond `t_min` (INFINITY if none), and how
// near the ray's line passes the centre, as (distance / radius)^2.
// The half-chord comes from the ray's closest approach to the centre, not b^2 - c: from a camera
// thousands of radii away, b^2 - c cancels every bit of f32 that r^2 needs.
fn sphere_hit(origin: vec3<f32>, dir: vec3<f32>, lens: Lens, t_min: f32) -> vec2<f32> {
    let oc = origin - lens.center;
    let b = dot(oc, dir);
    let r2 = lens.radius * lens.radius;
    let closest = oc - b * dir;
    let approach = dot(closest, closest) / r2;
    let h = r2 - dot(closest, closest);
    if (h < 0.0) {
        return vec2<f32>(INFINITY, approach);
    }
    let s = sqrt(h);
    return vec2<f32>(select(INFINITY, -b - s, -b - s > t_min), approach);
}

// Where the ray crosses the pigment plane of `lens`, from either side, within FLOOR_REACH
// spacings of its axis (INFINITY if it does not: it passed outside the eye there).
fn floor_t(origin: vec3<f32>, dir: vec3<f32>, lens: Lens) -> f32 {
    let t = layer_t(origin, dir, lens);
    return select(INFINITY, t, t < INFINITY && distance(origin + dir * t, pigment_foot(lens)) < FLOOR_REACH * lens.spacing);
}

// Whether point `q` of a pigment layer lies on the rhabdom of `lens`: within a lens radius of the
// axis's foot along the axis, and on its pattern there: the disk, or the fly's tips turned to
// `orientation.xyz` (the pattern's x axis) and mirrored by `orientation.w`.
fn on_rhabdom(q: vec3<f32>, lens: Lens, orientation: vec4<f32>) -> bool {
    let v = q - pigment_foot(lens);
    let along = dot(v, lens.axis);
    let lateral = v - lens.axis * along;
    if (RHABDOM_PATTERN == 0u) {
        return abs(along) <= lens.radius && length(lateral) < globals.rhabdom * lens.spacing;
    }
    let y = cross(lens.axis, orientation.xyz) * orientation.w;
    let p = vec2<f32>(dot(lateral, orientation.xyz), dot(lateral, y)) / lens.spacing;
    var on = false;
    for (var k = 0u; k < 7u; k = k + 1u) {
        let tip = FLY_RHABDOMERES[k];
        on = on || distance(p, tip.xy) < tip.z;
    }
    return abs(along) <= lens.radius && on;
}

// Colour of the pigment layer of `lens` where the ray (origin, dir) meets it: the rhabdom disk on
// the axis is dark, the rest has the pigment colour. A ray that never reaches the layer (it leaves
// the eye) sees the environment.
fn pigment_at(origin: vec3<f32>, dir: vec3<f32>, lens: Lens, orientation: vec4<f32>) -> vec3<f32> {
    let t = plane_t(origin, dir, lens);
    if (t == INFINITY) {
        return environment(dir);
    }
    return select(globals.pigment, globals.rhabdom_color, on_rhabdom(origin + dir * t, lens, orientation));
}

// A ray's passage through one lens it entered at `p`: refraction in (Snell), then out through the
// far wall or, past the critical angle, total internal reflection and another try. With Fresnel,
// the part reflected back inside at the exit is followed one chord to where it leaves the lens
// (mostly back toward the viewer: the ball lens's retro-reflection), for the caller to trace on.
struct Passage {
    origin: vec3<f32>,
    dir: vec3<f32>,
    // Where the light reflected at entry comes from (it shows the environment).
    reflected_dir: vec3<f32>,
    // Where the light reflected inside at the exit leaves the lens, and its direction.
    internal_origin: vec3<f32>,
    internal_dir: vec3<f32>,
    // Fractions of the incoming ray reflected at entry, transmitted through both walls, and
    // reflected once inside before leaving.
    reflected: f32,
    transmitted: f32,
    internal: f32,
    escaped: bool,
    // The light reflected inside at least twice, the direction it first leaves in and where
    // (`optics::Passage::multiple`).
    multiple: f32,
    multiple_dir: vec3<f32>,
    multiple_origin: vec3<f32>,
}

fn through_lens(lens: Lens, p: vec3<f32>, dir: vec3<f32>) -> Passage {
    let n = normalize(p - lens.center);
    var reflected = 0.0;
    var transmitted = 1.0;
    if (FRESNEL) {
        reflected = fresnel(-dot(dir, n), 1.0, globals.ior);
        transmitted = 1.0 - reflected;
    }
    var d = refract(dir, n, 1.0 / globals.ior);
    var q = p;
    for (var bounce = 0u; bounce < LENS_BOUNCES; bounce = bounce + 1u) {
        let chord = -2.0 * dot(q - lens.center, d);
        q = q + d * max(chord, 0.0);
        let m = normalize(q - lens.center);
        let out = refract(d, -m, globals.ior);
        if (dot(out, out) > 0.0) {
            var internal = 0.0;
            var q2 = q;
            var out2 = out;
            var multiple = 0.0;
            var out3 = out;
            var q3v = q;
            if (FRESNEL) {
                let r_exit = fresnel(dot(d, m), globals.ior, 1.0);
                let back = reflect(d, m);
                q2 = q + back * max(-2.0 * dot(q - lens.center, back), 0.0);
                let m2 = normalize(q2 - lens.center);
                out2 = refract(back, -m2, globals.ior);
                if (dot(out2, out2) > 0.0) {
                    let r2 = fresnel(dot(back, m2), globals.ior, 1.0);
                    internal = transmitted * r_exit * (1.0 - r2);
                    let back2 = reflect(back, m2);
                    let q3 = q2 + back2 * max(-2.0 * dot(q2 - lens.center, back2), 0.0);
                    let o3 = refract(back2, -normalize(q3 - lens.center), globals.ior);
                    if (dot(o3, o3) > 0.0) {
                        out3 = o3;
                        q3v = q3;
                        multiple = transmitted * r_exit * r2;
                    }
                }
                transmitted = transmitted * (1.0 - r_exit);
            }
            return Passage(q, out, reflect(dir, n), q2, out2, reflected, transmitted, internal, true, multiple, out3, q3v);
        }
        d = reflect(d, -m);
    }
    return Passage(q, d, reflect(dir, n), q, d, reflected, transmitted, 0.0, false, 0.0, d, q);
}

// Clip position of world point `p` (relative to the layout origin), by a perspective projection
// built from the same basis the fragment rays use, over the depth range [near, far] that holds the
// eye (set per view), its depth reversed: near is 1 and far 0, the depth test keeps the greater
// (`pipeline::nearest_kept`). A float's precision then follows the distance's, wherever near lies:
// the other way round (near 0, far 1), a camera close to the eye (near then a small fraction of
// its distance) resolved depth only to a tenth of the eye's radius, and the facet pass chose
// between a sphere and a neighbour's pigment disk at random there.
fn project(p: vec3<f32>) -> vec4<f32> {
    let d = p - globals.eye;
    let view = vec3<f32>(dot(d, globals.right), dot(d, globals.up), dot(d, globals.forward));
    let near = globals.near;
    let far = globals.far;
    return vec4<f32>(
        view.x / (globals.tan_half_fov * globals.aspect),
        view.y / globals.tan_half_fov,
        near * far / (far - near) - view.z * near / (far - near),
        view.z,
    );
}

fn camera_ray(pixel: vec2<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(pixel.x / globals.width * 2.0 - 1.0, 1.0 - pixel.y / globals.height * 2.0);
    return normalize(
        globals.forward
            + globals.right * (ndc.x * globals.tan_half_fov * globals.aspect)
            + globals.up * (ndc.y * globals.tan_half_fov),
    );
}

// Offset in [0, 1)^2 of sample i of spp from the pixel corner, as `sampling::sample_offset`:
// Hammersley points shifted so that sample 0 is the pixel centre.
fn sample_offset(i: u32, spp: u32) -> vec2<f32> {
    return fract(vec2<f32>(f32(i) / f32(max(spp, 1u)), f32(reverseBits(i)) / 4294967296.0) + 0.5);
}

// The radical inverse of i in `base`, as `sampling::radical_inverse`.
fn radical_inverse(index: u32, base: u32) -> f32 {
    var i = index;
    var inverse = 0.0;
    var scale = 1.0 / f32(base);
    while (i > 0u) {
        inverse = inverse + f32(i % base) * scale;
        i = i / base;
        scale = scale / f32(base);
    }
    return inverse;
}

// Position of sample i on the unit aperture disk, as `sampling::aperture_offset`: the sample
// sequence's dimensions 3 and 4 (radical inverses in bases 3 and 5), shifted so that sample 0 is
// the centre, through Shirley and Chiu's concentric map.
fn aperture_offset(i: u32) -> vec2<f32> {
    let a = 2.0 * fract(radical_inverse(i, 3u) + 0.5) - 1.0;
    let b = 2.0 * fract(radical_inverse(i, 5u) + 0.5) - 1.0;
    if (a == 0.0 && b == 0.0) {
        return vec2<f32>(0.0);
    }
    let quarter = 0.78539816;
    var r = b;
    var phi = 2.0 * quarter - quarter * (a / b);
    if (abs(a) > abs(b)) {
        r = a;
        phi = quarter * (b / a);
    }
    return r * vec2<f32>(cos(phi), sin(phi));
}

// A camera ray: its start, relative to the layout origin, and unit direction.
struct Ray {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

// Sample i of the pixel whose pinhole ray is `dir`: with a thin lens, from the aperture at
// `aperture_offset(i)` toward where that ray meets the focus plane (`PixelRays::sample`).
fn camera_sample(dir: vec3<f32>, i: u32) -> Ray {
    if (!APERTURE) {
        return Ray(globals.eye, dir);
    }
    let disk = aperture_offset(i) * globals.aperture;
    let start = globals.right * disk.x + globals.up * disk.y;
    let focused = dir * (globals.focus / dot(dir, globals.forward));
    return Ray(globals.eye + start, normalize(focused - start));
}

struct FragmentOut {
    @location(0) color: vec4<f32>,
    // First lens entered (NO_LENS if none), sphere tests made and disk tests made, for lens
    // statistics and cost.
    @location(1) info: vec4<u32>,
}


@group(0) @binding(0) var<uniform> globals: Globals;

// The environment: an equirectangular image (z up; 1x1 white when none is given) tinted by the
// environment colour.
@group(0) @binding(8) var environment_map: texture_2d<f32>;
@group(0) @binding(9) var environment_sampler: sampler;

fn environment(dir: vec3<f32>) -> vec3<f32> {
    if (!ENVIRONMENT_MAP) {
        return globals.environment;
    }
    let d = normalize(dir);
    let uv = vec2<f32>(atan2(d.y, d.x) / 6.2831853 + 0.5, acos(clamp(d.z, -1.0, 1.0)) / 3.1415927);
    return globals.environment * textureSampleLevel(environment_map, environment_sampler, uv, 0.0).rgb;
}

// Each lens's facet polygon (`placement::Facets`): where its vertices start and how many, and the
// vertices, counter-clockwise in the lens's facet frame relative to its centre.
struct FacetRange {
    start: u32,
    count: u32,
    // The farthest vertex's distance from the centre.
    reach: f32,
    pad: u32,
}

@group(0) @binding(10) var<storage, read> facet_ranges: array<FacetRange>;
@group(0) @binding(11) var<storage, read> facet_vertices: array<vec2<f32>>;

// Whether `p`, projected along the axis of lens `id`, lies in its facet or within FACET_SEAM
// spacings of it (`optics::in_facet`); the frame is `placement::facet_frame`'s.
fn in_facet(p: vec3<f32>, lens: Lens, id: u32) -> bool {
    let h = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(lens.axis.x) > 0.7);
    let t1 = normalize(cross(lens.axis, h));
    let t2 = cross(lens.axis, t1);
    let d = p - lens.center;
    let q = vec2<f32>(dot(d, t1), dot(d, t2));
    let range = facet_ranges[id];
    var inside = range.count >= 3u;
    for (var k = 0u; k < range.count; k = k + 1u) {
        let a = facet_vertices[range.start + k];
        let b = facet_vertices[range.start + select(k + 1u, 0u, k + 1u == range.count)];
        let e = b - a;
        inside = inside && e.x * (q.y - a.y) - e.y * (q.x - a.x) >= -FACET_SEAM * lens.spacing * length(e);
    }
    return inside;
}

// One lens's facet lens in the layout's units (`optics::FacetCaps`): its outer surface as a
// sphere, its inner one as another. A facet reaching past the outer surface's radius gets the
// flattest surface that covers it (FACET_COVER times its reach).
struct FacetCaps {
    outer: Lens,
    inner: Lens,
}

fn facet_caps(lens: Lens, reach: f32) -> FacetCaps {
    let r1 = max(globals.facet_r1 * lens.spacing, FACET_COVER * reach);
    let r2 = globals.facet_r2 * lens.spacing;
    let t = globals.facet_thickness * lens.spacing;
    return FacetCaps(
        Lens(lens.center - lens.axis * r1, r1, lens.axis, lens.spacing),
        Lens(lens.center - lens.axis * (t - r2), r2, lens.axis, lens.spacing),
    );
}

// Distance along the ray to where it enters the outer surface of `lens` (whose id is `id`) within
// its facet, beyond t_min; INFINITY if it does not.
fn facet_entry(origin: vec3<f32>, dir: vec3<f32>, lens: Lens, id: u32, t_min: f32) -> f32 {
    let t = sphere_hit(origin, dir, facet_caps(lens, facet_ranges[id].reach).outer, t_min).x;
    return select(INFINITY, t, t < INFINITY && in_facet(origin + dir * t, lens, id));
}

// Distance along the ray from a point inside (or on) a sphere to where it leaves it.
fn sphere_exit(origin: vec3<f32>, dir: vec3<f32>, sphere: Lens) -> f32 {
    let oc = origin - sphere.center;
    let b = dot(oc, dir);
    let closest = oc - b * dir;
    let h = max(sphere.radius * sphere.radius - dot(closest, closest), 0.0);
    return max(-b + sqrt(h), 0.0);
}

// A ray's passage through a facet lens it met at `p` (`optics::through_facet_lens`): Snell in,
// out of the inner surface of `exit` (the same lens, or the neighbour under whose facet the ray
// leaves) into the cone, Fresnel at both, and the light the inner surface reflects followed out
// through `exit`'s outer surface; the reaches are the facets' (FacetRange). The Passage's
// `escaped` is unused.
fn through_facet_lens(lens: Lens, reach: f32, exit_lens: Lens, exit_reach: f32, p: vec3<f32>, dir: vec3<f32>) -> Passage {
    let caps = facet_caps(lens, reach);
    let exit = facet_caps(exit_lens, exit_reach);
    let n = globals.ior;
    let outward = normalize(p - caps.outer.center);
    var reflected = 0.0;
    if (FRESNEL) {
        reflected = fresnel(-dot(dir, outward), 1.0, n);
    }
    var d = refract(dir, outward, 1.0 / n);
    d = select(d, dir, dot(d, d) == 0.0);
    // Where the surfaces cross the lens has no thickness: one surface, with the outer normal.
    let inside = dot(p - exit.inner.center, p - exit.inner.center) < exit.inner.radius * exit.inner.radius;
    let q = select(p, p + d * sphere_exit(p, d, exit.inner), inside);
    let m0 = select(-outward, normalize(q - exit.inner.center), inside);
    let m = select(m0, -m0, dot(d, m0) < 0.0);
    let out = refract(d, -m, n / globals.cone_ior);
    let tir = dot(out, out) == 0.0;
    var r_inner = select(0.0, 1.0, tir);
    if (FRESNEL && !tir) {
        r_inner = fresnel(dot(d, m), n, globals.cone_ior);
    }
    let back = reflect(d, m);
    let q2 = q + back * sphere_exit(q, back, exit.outer);
    let m2 = normalize(q2 - exit.outer.center);
    let out2 = refract(back, -m2, n);
    let leaves = dot(out2, out2) > 0.0 && r_inner > 0.0;
    var internal = 0.0;
    if (leaves) {
        internal = (1.0 - reflected) * r_inner * (1.0 - fresnel(dot(back, m2), n, 1.0));
    }
    let internal_dir = select(back, out2, leaves);
    return Passage(
        q,
        select(out, back, tir),
        reflect(dir, outward),
        q2,
        internal_dir,
        reflected,
        (1.0 - reflected) * (1.0 - r_inner),
        internal,
        true,
        0.0,
        internal_dir,
        q2,
    );
}
