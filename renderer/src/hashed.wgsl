// The hashed method (after common.wgsl): every pixel of the eye's proxy traces its camera ray through
// the baked lens hash (never through UVs), refracts through the glass spheres it meets and shades the
// pigment layer behind them.

@group(0) @binding(1) var<storage, read> lenses: array<Lens>;
@group(0) @binding(2) var<storage, read> slots: array<CellSlot>;
@group(0) @binding(3) var<storage, read> lens_ids: array<u32>;

const EMPTY_KEY: u32 = 0xffffffffu;

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    // View-space depth of the proxy: every sphere lies behind the proxy's first crossing, so the
    // walk may start there instead of at the grid's bounding box.
    @location(0) depth: f32,
}

@vertex
fn vs_main(@location(0) position: vec3<f32>, @location(1) normal: vec3<f32>) -> VertexOut {
    // The proxy: the envelope pushed out by the largest radius, so it covers every sphere.
    var out: VertexOut;
    out.clip = project(position + normal * globals.proxy_offset, globals.grid.cell_size);
    out.depth = out.clip.w;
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

// Nearest entry of the ray into `lens` from outside, beyond `t_min`.
fn sphere_hit(origin: vec3<f32>, dir: vec3<f32>, lens: Lens, t_min: f32) -> f32 {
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

// A camera ray that enters no sphere but passes between them sees the pigment layer: the plane
// of the tested lens whose axis point it crosses nearest (in lens spacings), if within this.
const FLOOR_REACH: f32 = 1.0;

// With shortcuts, a ray leaving a lens is not walked to its neighbours when it stays within this
// many lens spacings (less a radius) of the lens's axis all the way to the pigment plane: the
// neighbouring spheres lie outside that cylinder (their centres are about a spacing away).
const NEIGHBOUR_CLEARANCE: f32 = 0.9;

struct Hit {
    t: f32,
    lens: u32,
    tests: u32,
    // The lens whose pigment plane the ray crosses nearest its axis point (tracked on request).
    floor: u32,
    floor_distance: f32,
}

// First sphere entered along the ray in (t_min, t_max), skipping `skip`: a 3D DDA over the grid's
// cells. A sphere entered at t contains the point at t, so it is listed in the cell visited at t:
// once the best hit lies within the current cell, no later cell can beat it.
fn first_hit(origin: vec3<f32>, dir: vec3<f32>, t_min: f32, t_max: f32, skip: u32, track_floor: bool) -> Hit {
    let g = globals.grid;
    var best = Hit(INFINITY, NO_LENS, 0u, NO_LENS, FLOOR_REACH);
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
    // A sphere is listed in every cell it touches: remember the last four tested (in registers,
    // not an indexed array, which SIMD rasterisers spill), so that a ray walking through
    // neighbouring cells tests each sphere once.
    var m0 = NO_LENS;
    var m1 = NO_LENS;
    var m2 = NO_LENS;
    var m3 = NO_LENS;
    for (var n = 0u; n < max_cells; n = n + 1u) {
        let slot = find_slot(vec3<u32>(cell));
        for (var k = 0u; k < slot.count; k = k + 1u) {
            let id = lens_ids[slot.start + k];
            if (id == skip) {
                continue;
            }
            if (id == m0 || id == m1 || id == m2 || id == m3) {
                continue;
            }
            m3 = m2;
            m2 = m1;
            m1 = m0;
            m0 = id;
            best.tests = best.tests + 1u;
            let lens = lenses[id];
            let t = sphere_hit(origin, dir, lens, t_min);
            if (t < best.t && t < t_max) {
                best.t = t;
                best.lens = id;
            }
            if (track_floor) {
                let t_plane = plane_t(origin, dir, lens);
                let foot = lens.center - lens.axis * (globals.depth * lens.radius);
                let d = distance(origin + dir * t_plane, foot) / lens.spacing;
                if (t_plane < INFINITY && d < best.floor_distance) {
                    best.floor = id;
                    best.floor_distance = d;
                }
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

// Whether a ray leaving `lens` at `origin` stays clear of its neighbours down to its pigment plane,
// `t_plane` along the ray (lateral distance from the axis is convex along a segment).
fn stays_in_own_column(origin: vec3<f32>, dir: vec3<f32>, t_plane: f32, lens: Lens) -> bool {
    let e = origin - lens.center;
    let p = e + dir * t_plane;
    let lateral = max(length(e - lens.axis * dot(e, lens.axis)), length(p - lens.axis * dot(p, lens.axis)));
    return lateral < NEIGHBOUR_CLEARANCE * lens.spacing - lens.radius;
}

struct Traced {
    color: vec3<f32>,
    tests: u32,
    // The first lens the camera ray entered (NO_LENS if none), and where.
    first: u32,
    t_first: f32,
    // Whether the ray met the eye (a lens or the pigment between lenses).
    on_eye: bool,
}

fn trace(origin_in: vec3<f32>, dir_in: vec3<f32>, t_start: f32) -> Traced {
    var origin = origin_in;
    var dir = dir_in;
    var weight = 1.0;
    var color = vec3<f32>(0.0);
    var tests = 0u;
    var last = NO_LENS;
    var shaded_lens = NO_LENS;
    var first = NO_LENS;
    var t_first = INFINITY;
    var floor = NO_LENS;
    let eps = 1e-5 * globals.grid.cell_size;
    for (var event = 0u; event < globals.max_events; event = event + 1u) {
        // After a lens, only spheres before its pigment plane can intercept the ray.
        var t_max = INFINITY;
        if (shaded_lens != NO_LENS) {
            let lens = lenses[shaded_lens];
            t_max = plane_t(origin, dir, lens);
            if (globals.shortcuts != 0u && t_max < INFINITY && stays_in_own_column(origin, dir, t_max, lens)) {
                break;
            }
        }
        // The camera ray starts a little before the proxy (which lies a largest radius outside the
        // lens centres, so a margin of two radii keeps every sphere entry ahead of it).
        let t_from = select(eps, max(eps, t_start), event == 0u);
        let hit = first_hit(origin, dir, t_from, t_max, last, event == 0u);
        tests = tests + hit.tests;
        if (hit.lens == NO_LENS) {
            floor = hit.floor;
            break;
        }
        if (first == NO_LENS) {
            first = hit.lens;
            t_first = hit.t;
        }
        let passage = through_lens(lenses[hit.lens], origin + dir * hit.t, dir);
        if (globals.reflections != 0u) {
            color = color + weight * passage.reflected * environment(passage.reflected_dir);
        }
        weight = weight * passage.transmitted;
        if (!passage.escaped) {
            break;
        }
        origin = passage.origin;
        dir = passage.dir;
        last = hit.lens;
        shaded_lens = hit.lens;
    }
    if (shaded_lens == NO_LENS) {
        if (floor == NO_LENS) {
            return Traced(globals.background, tests, NO_LENS, INFINITY, false);
        }
        // Between the lenses: the pigment layer directly.
        return Traced(pigment_at(origin, dir, lenses[floor]), tests, NO_LENS, INFINITY, true);
    }
    return Traced(color + weight * pigment_at(origin, dir, lenses[shaded_lens]), tests, first, t_first, true);
}

@fragment
fn fs_main(in: VertexOut) -> FragmentOut {
    let corner = floor(in.clip.xy);
    let first_dir = camera_ray(corner + sample_offset(0u, globals.spp));
    // Every sample starts from the proxy depth at the pixel centre: the margin covers the rest.
    let t_start = in.depth / dot(first_dir, globals.forward) - 3.0 * globals.proxy_offset;
    let first = trace(globals.eye, first_dir, t_start);
    var spp = max(globals.spp, 1u);
    if (globals.shortcuts != 0u && first.first != NO_LENS) {
        // A facet many pixels wide is smooth inside; sampling it more only sharpens its rim.
        let pixel = 2.0 * globals.tan_half_fov / globals.height * first.t_first;
        if (2.0 * lenses[first.first].radius > globals.facet_pixels * pixel) {
            spp = 1u;
        }
    }
    var color = first.color;
    var tests = first.tests;
    var on_eye = first.on_eye;
    for (var i = 1u; i < spp; i = i + 1u) {
        let s = trace(globals.eye, camera_ray(corner + sample_offset(i, spp)), t_start);
        color = color + s.color;
        tests = tests + s.tests;
        on_eye = on_eye || s.on_eye;
    }
    if (!on_eye) {
        discard;
    }
    return FragmentOut(vec4<f32>(color / f32(spp), 1.0), vec2<u32>(first.first, tests));
}
