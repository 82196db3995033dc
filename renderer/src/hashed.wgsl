// Hashed pseudopupil shader: every pixel of the eye's proxy traces its camera ray through the baked
// lens hash (never through UVs), refracts through the glass spheres it meets and shades the pigment
// layer behind them. Struct layouts mirror `raw.rs` and `placement::layout`; a test checks them.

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
    // Most refraction/reflection events a ray may go through before it is shaded.
    max_events: u32,
    // How far the proxy is pushed out along the normals: the largest lens radius.
    proxy_offset: f32,
    fresnel: u32,
    pad: u32,
    grid: Grid,
}

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var<storage, read> lenses: array<Lens>;
@group(0) @binding(2) var<storage, read> slots: array<CellSlot>;
@group(0) @binding(3) var<storage, read> lens_ids: array<u32>;

const EMPTY_KEY: u32 = 0xffffffffu;
const NO_LENS: u32 = 0xffffffffu;
const INFINITY: f32 = 3.0e38;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> VertexOut {
    // The proxy: the envelope pushed out by the largest radius, so it covers every sphere.
    let p = position + normal * globals.proxy_offset - globals.eye;
    let view = vec3<f32>(dot(p, globals.right), dot(p, globals.up), dot(p, globals.forward));
    let near = 1e-4 * globals.grid.cell_size;
    let far = 1e6 * globals.grid.cell_size;
    var out: VertexOut;
    // A perspective projection built from the same basis the fragment rays use.
    out.clip = vec4<f32>(
        view.x / (globals.tan_half_fov * globals.aspect),
        view.y / globals.tan_half_fov,
        (view.z * far / (far - near)) - near * far / (far - near),
        view.z,
    );
    return out;
}

// murmur3's 32-bit finaliser, as `placement::cell_hash`.
fn cell_hash(key: u32) -> u32 {
    var h = key;
    h = h ^ (h >> 16u);
    h = h * 0x85ebca6bu;
    h = h ^ (h >> 13u);
    h = h * 0xc2b2ae35u;
    return h ^ (h >> 16u);
}

// The slot of an occupied cell, or the count-0 empty slot.
fn find_slot(cell: vec3<u32>) -> CellSlot {
    let g = globals.grid;
    let key = cell.x + g.dims.x * (cell.y + g.dims.y * cell.z);
    if (g.mode == 0u) {
        return slots[key];
    }
    var at = cell_hash(key) & g.slot_mask;
    for (var probe = 0u; probe <= g.max_probe; probe = probe + 1u) {
        let s = slots[at];
        if (s.key == key) {
            return s;
        }
        if (s.key == EMPTY_KEY) {
            break;
        }
        at = (at + 1u) & g.slot_mask;
    }
    return CellSlot(EMPTY_KEY, 0u, 0u);
}

// Nearest entry (or, from inside, exit) of the ray with sphere `id`, beyond `t_min`.
fn sphere_hit(origin: vec3<f32>, dir: vec3<f32>, id: u32, t_min: f32) -> f32 {
    let lens = lenses[id];
    let oc = origin - lens.center;
    let b = dot(oc, dir);
    let c = dot(oc, oc) - lens.radius * lens.radius;
    let h = b * b - c;
    if (h < 0.0) {
        return INFINITY;
    }
    let s = sqrt(h);
    if (-b - s > t_min) {
        return -b - s;
    }
    return INFINITY;
}

struct Hit {
    t: f32,
    lens: u32,
    tests: u32,
}

// First sphere entered along the ray in (t_min, t_max), skipping `skip`: a 3D DDA over the grid's
// cells. A sphere entered at t contains the point at t, so it is listed in the cell visited at t:
// once the best hit lies within the current cell, no later cell can beat it.
fn first_hit(origin: vec3<f32>, dir: vec3<f32>, t_min: f32, t_max: f32, skip: u32) -> Hit {
    let g = globals.grid;
    var best = Hit(INFINITY, NO_LENS, 0u);
    let lo = g.origin;
    let hi = g.origin + vec3<f32>(g.dims) * g.cell_size;
    // A zero component would divide to NaN in the slab test; a tiny one gives the same traversal.
    let inv = 1.0 / select(dir, vec3<f32>(1e-30), dir == vec3<f32>(0.0));
    let t0 = (lo - origin) * inv;
    let t1 = (hi - origin) * inv;
    let t_enter = max(max(max(min(t0.x, t1.x), min(t0.y, t1.y)), min(t0.z, t1.z)), t_min);
    let t_exit = min(min(min(max(t0.x, t1.x), max(t0.y, t1.y)), max(t0.z, t1.z)), t_max);
    if (t_enter > t_exit) {
        return best;
    }
    let start = (origin + dir * t_enter - lo) / g.cell_size;
    var cell = vec3<i32>(clamp(floor(start), vec3<f32>(0.0), vec3<f32>(g.dims) - 1.0));
    let step = vec3<i32>(sign(dir));
    let next = vec3<f32>(cell) + max(vec3<f32>(step), vec3<f32>(0.0));
    var t_next = select(vec3<f32>(INFINITY), (lo + next * g.cell_size - origin) * inv, dir != vec3<f32>(0.0));
    let t_delta = select(vec3<f32>(INFINITY), abs(g.cell_size * inv), dir != vec3<f32>(0.0));
    let dims = vec3<i32>(g.dims);
    let max_cells = g.dims.x + g.dims.y + g.dims.z;
    for (var n = 0u; n < max_cells; n = n + 1u) {
        let slot = find_slot(vec3<u32>(cell));
        for (var k = 0u; k < slot.count; k = k + 1u) {
            let id = lens_ids[slot.start + k];
            if (id == skip) {
                continue;
            }
            best.tests = best.tests + 1u;
            let t = sphere_hit(origin, dir, id, t_min);
            if (t < best.t && t < t_max) {
                best.t = t;
                best.lens = id;
            }
        }
        let t_cell_exit = min(min(t_next.x, t_next.y), t_next.z);
        if (best.t <= t_cell_exit || t_cell_exit > t_exit) {
            break;
        }
        if (t_next.x <= t_next.y && t_next.x <= t_next.z) {
            cell.x = cell.x + step.x;
            t_next.x = t_next.x + t_delta.x;
        } else if (t_next.y <= t_next.z) {
            cell.y = cell.y + step.y;
            t_next.y = t_next.y + t_delta.y;
        } else {
            cell.z = cell.z + step.z;
            t_next.z = t_next.z + t_delta.z;
        }
        if (any(cell < vec3<i32>(0)) || any(cell >= dims)) {
            break;
        }
    }
    return best;
}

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

// Distance along the ray to the pigment plane of `lens`, or INFINITY when the ray moves away from it.
fn plane_t(origin: vec3<f32>, dir: vec3<f32>, lens: Lens) -> f32 {
    let facing = dot(dir, lens.axis);
    let t = dot(lens.center - lens.axis * (globals.depth * lens.radius) - origin, lens.axis) / facing;
    return select(INFINITY, t, facing < -1e-6 && t >= 0.0);
}

// Colour of the pigment layer of `lens` where the ray (origin, dir) meets it: the rhabdom disk on
// the axis is dark, the rest has the pigment colour. A ray that never reaches the layer (it leaves
// the eye) sees the environment.
fn pigment_at(origin: vec3<f32>, dir: vec3<f32>, lens: Lens) -> vec3<f32> {
    let t = plane_t(origin, dir, lens);
    if (t == INFINITY) {
        return globals.environment;
    }
    let q = origin + dir * t - lens.center;
    let off_axis = length(q - lens.axis * dot(q, lens.axis));
    if (off_axis < globals.rhabdom * lens.spacing) {
        return globals.rhabdom_color;
    }
    return globals.pigment;
}

struct Traced {
    color: vec3<f32>,
    tests: u32,
    // The first lens the camera ray entered, or NO_LENS.
    first: u32,
}

fn trace(origin_in: vec3<f32>, dir_in: vec3<f32>) -> Traced {
    var origin = origin_in;
    var dir = dir_in;
    var weight = 1.0;
    var color = vec3<f32>(0.0);
    var tests = 0u;
    var last = NO_LENS;
    var shaded_lens = NO_LENS;
    var first = NO_LENS;
    let eps = 1e-5 * globals.grid.cell_size;
    for (var event = 0u; event < globals.max_events; event = event + 1u) {
        // After a lens, only spheres before its pigment plane can intercept the ray.
        var t_max = INFINITY;
        if (shaded_lens != NO_LENS) {
            t_max = plane_t(origin, dir, lenses[shaded_lens]);
        }
        let hit = first_hit(origin, dir, eps, t_max, last);
        tests = tests + hit.tests;
        if (hit.lens == NO_LENS) {
            break;
        }
        if (first == NO_LENS) {
            first = hit.lens;
        }
        let lens = lenses[hit.lens];
        let p = origin + dir * hit.t;
        let n = normalize(p - lens.center);
        let cos_i = -dot(dir, n);
        if (globals.fresnel != 0u) {
            let f = fresnel(cos_i, 1.0, globals.ior);
            color = color + weight * f * globals.environment;
            weight = weight * (1.0 - f);
        }
        // Into the glass.
        var d = refract(dir, n, 1.0 / globals.ior);
        var q = p;
        // Inside: leave through the far wall, or bounce by total internal reflection.
        var escaped = false;
        for (var bounce = 0u; bounce < 4u; bounce = bounce + 1u) {
            let chord = -2.0 * dot(q - lens.center, d);
            q = q + d * max(chord, 0.0);
            let m = normalize(q - lens.center);
            let out = refract(d, -m, globals.ior);
            if (dot(out, out) > 0.0) {
                if (globals.fresnel != 0u) {
                    weight = weight * (1.0 - fresnel(dot(d, m), globals.ior, 1.0));
                }
                d = out;
                escaped = true;
                break;
            }
            d = reflect(d, -m);
        }
        if (!escaped) {
            break;
        }
        origin = q;
        dir = d;
        last = hit.lens;
        shaded_lens = hit.lens;
    }
    if (shaded_lens == NO_LENS) {
        // The ray misses every sphere but crosses the envelope: it sees the pigment layer directly.
        return Traced(color + weight * globals.pigment, tests, first);
    }
    return Traced(color + weight * pigment_at(origin, dir, lenses[shaded_lens]), tests, first);
}

fn camera_ray(pixel: vec2<f32>) -> vec3<f32> {
    let ndc = vec2<f32>(pixel.x / globals.width * 2.0 - 1.0, 1.0 - pixel.y / globals.height * 2.0);
    return normalize(
        globals.forward
            + globals.right * (ndc.x * globals.tan_half_fov * globals.aspect)
            + globals.up * (ndc.y * globals.tan_half_fov),
    );
}

struct FragmentOut {
    @location(0) color: vec4<f32>,
    // First lens entered (NO_LENS if none) and sphere tests made, for lens statistics and cost.
    @location(1) info: vec2<u32>,
}

@fragment
fn fs_main(@builtin(position) frag: vec4<f32>) -> FragmentOut {
    let traced = trace(globals.eye, camera_ray(frag.xy));
    return FragmentOut(vec4<f32>(traced.color, 1.0), vec2<u32>(traced.first, traced.tests));
}
