// The hashed method's shading pass (after common.wgsl): every pixel of the eye's proxy starts its
// camera ray at the lens the facet pass found, refracts through the glass spheres it meets — the
// neighbours of each lens it leaves, found through the baked hash, never through UVs — and shades
// the pigment layer behind them. Camera samples off the pixel centre walk the hash itself.
// (Past 500 lines: WGSL has no modules, and the pass's parts — hash lookup, walk, neighbours,
// landing, the traced path — call each other; the optics they share are in common.wgsl.)

@group(0) @binding(1) var<storage, read> lenses: array<Lens>;
@group(0) @binding(2) var<storage, read> slots: array<CellSlot>;
@group(0) @binding(3) var<storage, read> lens_ids: array<u32>;
// The facet pass (facets.wgsl): each pixel's first lens or pigment disk at its centre (layer 0)
// and at its next FACET_LAYERS - 1 samples (a layer each), and the sphere tests made finding them
// and (binding 12) the disk tests.
@group(0) @binding(4) var<storage, read> facet_tests: array<u32>;
@group(0) @binding(12) var disk_tests: texture_2d<f32>;
@group(0) @binding(6) var facets: texture_2d_array<u32>;
// Per lens, its rhabdomere pattern's x axis and mirror (the layout's orientations section).
@group(0) @binding(7) var<storage, read> orientations: array<vec4<f32>>;
// Per lens, NEIGHBOUR_SLOTS neighbours within NEIGHBOUR_REACH of its spacing, nearest first,
// padded with NO_LENS (`neighbours.rs`).
@group(0) @binding(5) var<storage, read> neighbours: array<u32>;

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
    out.clip = project(position + normal * globals.proxy_offset);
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

struct Hit {
    t: f32,
    lens: u32,
    tests: u32,
    // The floor, on request (see FLOOR_NEAREST and FLOOR_FIRST), and its key.
    floor: u32,
    floor_key: f32,
}

// What first_hit tracks besides the hit. FLOOR_NEAREST: the tested lens whose centre the ray's
// line passes nearest (key: the approach over the radius, squared), whose pigment plane a ray that
// meets no lens lands on. FLOOR_FIRST: the tested lens whose pigment plane the ray crosses first,
// from either side, within FLOOR_REACH spacings of its axis (key: how far along); the hit counts
// only before it. (A hit lens's plane lies behind its sphere from the front, so only a ray from
// behind the layer crosses it first.)
const FLOOR_NEAREST: u32 = 1u;
const FLOOR_FIRST: u32 = 2u;

// First sphere entered along the ray in (t_min, t_max), skipping `skip`: a 3D DDA over the grid's
// cells. A sphere entered at t contains the point at t, so it is listed in the cell visited at t:
// once the best hit lies within the current cell, no later cell can beat it.
fn first_hit(origin: vec3<f32>, dir: vec3<f32>, t_min: f32, t_max: f32, skip: u32, floor_mode: u32) -> Hit {
    let g = globals.grid;
    var best = Hit(INFINITY, NO_LENS, 0u, NO_LENS, INFINITY);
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
            let hit = sphere_hit(origin, dir, lens, t_min);
            if (hit.x < best.t && hit.x < t_max) {
                best.t = hit.x;
                best.lens = id;
            }
            if (floor_mode == FLOOR_NEAREST && hit.y < best.floor_key) {
                best.floor = id;
                best.floor_key = hit.y;
            }
            if (floor_mode == FLOOR_FIRST) {
                let t_floor = floor_t(origin, dir, lens);
                if (t_floor < best.floor_key) {
                    best.floor = id;
                    best.floor_key = t_floor;
                }
            }
        }
        let t_cell_exit = min(min(t_next.x, t_next.y), t_next.z);
        if (min(best.t, select(INFINITY, best.floor_key, floor_mode == FLOOR_FIRST)) <= t_cell_exit || t_cell_exit > t_exit) {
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

// Of lens `id` and its neighbours, the one whose centre is nearest `p`.
fn nearest_around(p: vec3<f32>, id: u32) -> u32 {
    var best = id;
    var best_d = distance(p, lenses[id].center);
    for (var k = 0u; k < NEIGHBOUR_SLOTS; k = k + 1u) {
        let n = neighbours[id * NEIGHBOUR_SLOTS + k];
        if (n == NO_LENS) {
            break;
        }
        let d = distance(p, lenses[n].center);
        if (d < best_d) {
            best = n;
            best_d = d;
        }
    }
    return best;
}

// Whether lens `id` is on the neighbour list of `lens` (every lens within NEIGHBOUR_REACH of its
// spacing, as `neighbours.rs` lists them).
fn listed_around(id: Lens, lens: Lens) -> bool {
    return distance(id.center, lens.center) < NEIGHBOUR_REACH * lens.spacing;
}

// The first of lens `around`'s neighbours the ray enters in (t_min, t_max), leaving out lens
// `left` and the neighbours of `left` and of `tested` (already tested).
fn neighbour_hit(origin: vec3<f32>, dir: vec3<f32>, t_min: f32, t_max: f32, around: u32, left: u32, tested: u32) -> Hit {
    var best = Hit(INFINITY, NO_LENS, 0u, NO_LENS, INFINITY);
    let start = lenses[left];
    let before = lenses[tested];
    let first_hop = around == left;
    for (var k = 0u; k < NEIGHBOUR_SLOTS; k = k + 1u) {
        let id = neighbours[around * NEIGHBOUR_SLOTS + k];
        if (id == NO_LENS) {
            break;
        }
        let lens = lenses[id];
        if (id == left || (!first_hop && (listed_around(lens, start) || listed_around(lens, before)))) {
            continue;
        }
        best.tests = best.tests + 1u;
        let t = sphere_hit(origin, dir, lens, t_min).x;
        if (t < best.t && t < t_max) {
            best.t = t;
            best.lens = id;
        }
    }
    return best;
}

// A ray leaving lens `left` is followed from neighbourhood to neighbourhood: when it enters none
// of a lens's neighbours, the walk moves to the neighbour nearest the far end of the ray's reach
// (no farther than SECONDARY_REACH spacings) and tests its neighbours not yet tested, at most
// WALK_HOPS times. Where the far end lies nearest the lens itself, the ray cannot meet any other.
const WALK_HOPS: u32 = 3u;

fn neighbour_walk(origin: vec3<f32>, dir: vec3<f32>, t_min: f32, t_max: f32, left: u32) -> Hit {
    let far = origin + dir * min(t_max, SECONDARY_REACH * lenses[left].spacing);
    var around = left;
    var tested = left;
    var found = Hit(INFINITY, NO_LENS, 0u, NO_LENS, INFINITY);
    for (var hop = 0u; hop < WALK_HOPS; hop = hop + 1u) {
        let hit = neighbour_hit(origin, dir, t_min, t_max, around, left, tested);
        found.tests = found.tests + hit.tests;
        if (hit.lens != NO_LENS) {
            found.t = hit.t;
            found.lens = hit.lens;
            break;
        }
        let next = nearest_around(far, around);
        if (next == around) {
            break;
        }
        tested = around;
        around = next;
    }
    return found;
}

// With neighbour rhabdoms, a ray landing farther than CROSSTALK_REACH from its lens's axis is
// followed onto the pigment plane of the lens nearest the landing point at most this many times.
const LANDING_HOPS: u32 = 3u;

// Where a ray that last passed lens `id` meets the pigment layer: distance, the lens whose plane
// it lands on, and whether it left the eye (no lens around the landing point). A ray through the
// lenses lands on the layer's front; a camera ray on the floor (`floor`) may meet its back.
struct Landing {
    t: f32,
    lens: u32,
    off_eye: bool,
}

// The lens whose centre is nearest `p` among those the hash lists in p's cell, or NO_LENS.
fn lens_near(p: vec3<f32>) -> u32 {
    let g = globals.grid;
    let at = (p - g.origin) / g.cell_size;
    if (any(at < vec3<f32>(0.0)) || any(at >= vec3<f32>(g.dims))) {
        return NO_LENS;
    }
    let slot = find_slot(vec3<u32>(at));
    var best = NO_LENS;
    var best_d = INFINITY;
    for (var k = 0u; k < slot.count; k = k + 1u) {
        let id = lens_ids[slot.start + k];
        let d = distance(p, lenses[id].center);
        if (d < best_d) {
            best = id;
            best_d = d;
        }
    }
    return best;
}

// The plane of `lens` a ray lands on: from its front, or with `floor` from either side.
fn landing_t(origin: vec3<f32>, dir: vec3<f32>, lens: Lens, floor: bool) -> f32 {
    return select(plane_t(origin, dir, lens), layer_t(origin, dir, lens), floor);
}

fn landing(origin: vec3<f32>, dir: vec3<f32>, id: u32, floor: bool) -> Landing {
    var lens_id = id;
    var t = landing_t(origin, dir, lenses[id], floor);
    for (var hop = 0u; hop < LANDING_HOPS; hop = hop + 1u) {
        let lens = lenses[lens_id];
        if (t == INFINITY || !NEIGHBOUR_RHABDOMS) {
            break;
        }
        let q = origin + dir * t;
        let lift = lens.axis * (globals.depth * lens.radius);
        if (distance(q + lift, lens.center) < CROSSTALK_REACH * lens.spacing) {
            break;
        }
        // Lift the landing point back to the lens layer, where the hash lists the lenses around it.
        let near = lens_near(q + lift);
        if (near == NO_LENS) {
            // A camera ray on the floor met the layer where the facet pass drew its disk (beyond
            // the eye's last lenses, which the exact tracer's layer reaches too: leaving the eye
            // there, the default eye seen from (3, 0, 0.5) measured 0.0171 against 0.0134,
            // `high` at 256², and from behind a line of sky lay along its rim).
            if (floor) {
                break;
            }
            return Landing(t, lens_id, true);
        }
        if (near == lens_id) {
            break;
        }
        lens_id = near;
        t = landing_t(origin, dir, lenses[near], floor);
    }
    return Landing(t, lens_id, false);
}

// Whether the camera lies behind the pigment plane of `lens`: the lens is across the eye, just
// past its limb, or on an open eye seen from behind.
fn camera_behind(lens: Lens) -> bool {
    return dot(globals.eye - pigment_foot(lens), lens.axis) < 0.0;
}

// The camera ray's first hit at a pixel centre, from its facet: the entry into the facet's sphere,
// or, for a pigment disk, that lens as the floor.
fn facet_hit(dir: vec3<f32>, facet: u32, tests: u32) -> Hit {
    var hit = Hit(INFINITY, NO_LENS, tests, NO_LENS, INFINITY);
    let id = facet & ~FLOOR_FACET;
    if (facet == NO_LENS) {
        return hit;
    }
    if ((facet & FLOOR_FACET) != 0u) {
        hit.floor = id;
        return hit;
    }
    // The facet pass found the entry with the same ray: where rounding now puts the ray a hair
    // outside, it grazes the sphere.
    let lens = lenses[id];
    let oc = globals.eye - lens.center;
    let b = dot(oc, dir);
    let closest = oc - b * dir;
    hit.t = -b - sqrt(max(lens.radius * lens.radius - dot(closest, closest), 0.0));
    hit.lens = id;
    return hit;
}

struct Traced {
    color: vec3<f32>,
    // Sphere tests along the path (its first lens's facet tests included), and of its traced
    // reflections.
    tests: u32,
    reflection_tests: u32,
    // The first lens the camera ray entered (NO_LENS if none).
    first: u32,
    // Whether the ray met the eye (a lens or the pigment between lenses).
    on_eye: bool,
    // The light reflected inside the first lens at its exit, to be traced on: where it leaves
    // the lens, its direction and weight (0 when not followed), and that lens.
    split_origin: vec3<f32>,
    split_dir: vec3<f32>,
    split_weight: f32,
    split_lens: u32,
    // The same for the reflection at its surface, and for the light reflected inside it twice
    // or more.
    entry_origin: vec3<f32>,
    entry_dir: vec3<f32>,
    entry_weight: f32,
    multiple_origin: vec3<f32>,
    multiple_dir: vec3<f32>,
    multiple_weight: f32,
    // The light reflected inside the second lens at its exit, and that lens.
    second_origin: vec3<f32>,
    second_dir: vec3<f32>,
    second_weight: f32,
    second_lens: u32,
    // With sampled reflections, the one the sample follows: where it starts, its direction, the
    // lens it leaves, and the weight of every traced reflection (see `pool`).
    chosen_origin: vec3<f32>,
    chosen_dir: vec3<f32>,
    chosen_weight: f32,
    chosen_lens: u32,
}

// Reflection `weight` from `origin` along `dir`, leaving lens `lens`, joins the pool of a camera
// path's traced reflections, of which the sample follows one carrying the weight of all (weighted
// reservoir sampling of one: each is kept with probability its weight over the total so far, so
// the pool's choice is the one-sample estimator of their sum). One uniform `choice` decides each
// step and is rescaled to [0, 1) after it, so the stratification of a pixel's choices carries
// through to the last.
fn pool(path: ptr<function, Traced>, choice: ptr<function, f32>, weight: f32, origin: vec3<f32>, dir: vec3<f32>, lens: u32) {
    if (weight <= 0.0) {
        return;
    }
    (*path).chosen_weight = (*path).chosen_weight + weight;
    let p = weight / (*path).chosen_weight;
    if (*choice < p) {
        *choice = *choice / p;
        (*path).chosen_origin = origin;
        (*path).chosen_dir = dir;
        (*path).chosen_lens = lens;
    } else {
        *choice = min((*choice - p) / (1.0 - p), ONE_BELOW);
    }
}

// The largest f32 below 1.
const ONE_BELOW: f32 = 0.99999994;

// A path before it is traced: no light, no lens met, no reflection to follow.
fn untraced() -> Traced {
    return Traced(vec3<f32>(0.0), 0u, 0u, NO_LENS, false, vec3<f32>(0.0), vec3<f32>(0.0), 0.0, NO_LENS, vec3<f32>(0.0), vec3<f32>(0.0), 0.0, vec3<f32>(0.0), vec3<f32>(0.0), 0.0, vec3<f32>(0.0), vec3<f32>(0.0), 0.0, NO_LENS, vec3<f32>(0.0), vec3<f32>(0.0), 0.0, NO_LENS);
}

// One path: a camera ray (from t_start, met by the proxy) or a secondary ray leaving lens `skip`.
// A camera sample the facet pass drew (`faceted`) starts at its facet (`facet`, with `tests`)
// instead of walking the hash to it. With sampled reflections, `choice` in [0, 1) picks the
// reflection the sample follows.
fn trace_path(origin_in: vec3<f32>, dir_in: vec3<f32>, t_start: f32, skip: u32, camera: bool, faceted: bool, facet: u32, tests: u32, choice_in: f32) -> Traced {
    var choice = choice_in;
    var out = untraced();
    var origin = origin_in;
    var dir = dir_in;
    var weight = 1.0;
    var last = skip;
    var shaded_lens = NO_LENS;
    var floor = NO_LENS;
    let eps = 1e-5 * globals.grid.cell_size;
    for (var event = 0u; event < MAX_EVENTS; event = event + 1u) {
        // After a lens, only spheres before the pigment layer can intercept the ray.
        // A secondary ray that meets no lens within a few spacings of where it left has left the
        // eye's lens layer.
        var t_max = select(INFINITY, SECONDARY_REACH * lenses[skip].spacing, !camera && event == 0u);
        // (The constant tests on MAX_EVENTS and the rest say to the compiler what the loops'
        // bounds imply: llvmpipe does not unroll them, so without it a stage a preset leaves out
        // would still be compiled, and run.)
        if (MAX_EVENTS > 1u && shaded_lens != NO_LENS) {
            let lens = lenses[shaded_lens];
            let t_plane = plane_t(origin, dir, lens);
            if (SHORTCUTS && t_plane < INFINITY && stays_in_own_column(origin, dir, t_plane, lens)) {
                break;
            }
            // Only spheres before the pigment layer can intercept the ray, and its own lens's
            // plane bounds the search. (The plane it lands on after crossing into a neighbour's
            // ommatidium, found through the hash, differs only where the eye curves sharply:
            // bounded by it at every event, `high` took 4.1–5.3 s a frame against 3.3–4.0 s on
            // 20,000 lenses at 512², alternating, the same error to five digits; 16 pixels of
            // 65,536 changed on 2,133 lenses, and with 133 the eye's bias went from −0.0079 to
            // −0.0067. The landing waits for the path's end.)
            t_max = t_plane;
        }
        // The camera ray starts a little before the proxy (which lies a largest radius outside the
        // lens centres): fs_main's margin of three radii keeps every sphere entry ahead of it, for
        // the samples away from the pixel centre too, which start from the centre's depth.
        let t_from = select(eps, max(eps, t_start), event == 0u);
        let first = camera && event == 0u;
        var hit = Hit(INFINITY, NO_LENS, 0u, NO_LENS, INFINITY);
        if (first && (SPP == 1u || faceted)) {
            hit = facet_hit(dir, facet, tests);
        } else if (!first && (MAX_EVENTS > 1u || TRACED_REFLECTIONS > 0u)) {
            // A ray leaving a lens, or reflected off it: that lens's neighbours.
            hit = neighbour_walk(origin, dir, t_from, t_max, last);
        } else if (SPP > FACET_LAYERS) {
            // A camera sample the facet pass did not draw walks the hash.
            hit = first_hit(origin, dir, t_from, t_max, last, FLOOR_NEAREST);
            // One that finds a lens with the camera behind its pigment layer may have passed
            // between the near lenses and crossed the layer first (on a closed eye), or met the
            // layer's back (behind an open eye): walk it again to the hit, stopping at the layer.
            // Rare (the limb, the gaps and the back), so the common walk stays cheap.
            if (hit.lens != NO_LENS && camera_behind(lenses[hit.lens])) {
                let stop = first_hit(origin, dir, t_from, hit.t, last, FLOOR_FIRST);
                hit.tests = hit.tests + stop.tests;
                if (stop.floor_key < hit.t) {
                    hit = Hit(INFINITY, NO_LENS, hit.tests, stop.floor, stop.floor_key);
                }
            }
        }
        out.tests = out.tests + hit.tests;
        if (hit.lens == NO_LENS) {
            floor = hit.floor;
            break;
        }
        if (out.first == NO_LENS) {
            out.first = hit.lens;
        }
        let entry = origin + dir * hit.t;
        let passage = through_lens(lenses[hit.lens], entry, dir);
        // The reflections traced on as second paths (`Quality::traced_reflections`): with one, the
        // light reflected back inside the first lens at its exit; with two, also the reflection at
        // its surface; with three, also the light reflected inside it twice or more, from where it
        // first leaves; with four, also the light reflected back inside the second lens; with
        // five (sampled only: traced one path each they would be three a lens), every one of the
        // three at every lens the camera ray enters.
        let first_lens = camera && event == 0u;
        let every = camera && SAMPLED_REFLECTIONS && TRACED_REFLECTIONS >= 5u;
        let trace_internal = (first_lens && TRACED_REFLECTIONS >= 1u) || (camera && event == 1u && TRACED_REFLECTIONS >= 4u) || every;
        let trace_surface = (first_lens && TRACED_REFLECTIONS >= 2u) || every;
        let trace_multiple = (first_lens && TRACED_REFLECTIONS >= 3u) || every;
        // Untraced, the surface reflection is taken to see the environment. (At the lenses after
        // the first that is too bright where the camera ray crosses lens after lens: near the limb
        // of 20,000 lenses on the hemisphere, with lenses 4 pixels across, `high` with four traced
        // measured 0.024 too bright against the exact tracer; the same reflections sent to the
        // pigment instead, 0.027 too dark.)
        if (REFLECTIONS && !trace_surface) {
            out.color = out.color + weight * passage.reflected * environment(passage.reflected_dir);
        }
        // Untraced, the light reflected back inside the first lens sees the environment too: it
        // leaves through the lens's front, mostly back out of the eye. (Measured against tracing
        // it, `balanced`'s error was the same within 0.001 with lenses 6, 12 and 24 pixels across,
        // for half the cost of a sample; lost instead, the eye measured 0.03–0.05 too dark.)
        // Untraced past the first lens it heads back up the way it came, into lenses already
        // crossed, and is dropped.
        if (REFLECTIONS && first_lens && !trace_internal) {
            out.color = out.color + weight * passage.internal * environment(passage.internal_dir);
        }
        // The light reflected inside twice or more leaves the lens sideways, mostly into the eye:
        // untraced past the first lens it lands on that lens's own pigment plane (or, heading out,
        // sees the environment). (Its fate depends on how the eye curves under a few lenses: sent
        // to the environment or landed on the lens's plane it measured 0.016 too bright with
        // 2,133 lenses on the hemisphere, dropped 0.013 too dark with 133, traced from the second
        // lens within 0.004 at both.) Untraced at the first lens it is dropped.
        if (FRESNEL && !first_lens && !trace_multiple) {
            let lens = lenses[hit.lens];
            let t_layer = plane_t(passage.multiple_origin, passage.multiple_dir, lens);
            var seen = globals.pigment;
            if (t_layer == INFINITY) {
                seen = select(vec3<f32>(0.0), environment(passage.multiple_dir), REFLECTIONS);
            } else if (on_rhabdom(passage.multiple_origin + passage.multiple_dir * t_layer, lens, orientations[hit.lens])) {
                seen = globals.rhabdom_color;
            }
            out.color = out.color + weight * passage.multiple * seen;
        }
        if (SAMPLED_REFLECTIONS) {
            // Each traced reflection joins the sample's pool: it keeps one, chosen by weight.
            if (trace_internal) {
                pool(&out, &choice, weight * passage.internal, passage.internal_origin, passage.internal_dir, hit.lens);
            }
            if (trace_surface) {
                pool(&out, &choice, weight * passage.reflected, entry, passage.reflected_dir, hit.lens);
            }
            if (trace_multiple) {
                pool(&out, &choice, weight * passage.multiple, passage.multiple_origin, passage.multiple_dir, hit.lens);
            }
        } else {
            if (first_lens && trace_internal) {
                out.split_origin = passage.internal_origin;
                out.split_dir = passage.internal_dir;
                out.split_weight = passage.internal;
                out.split_lens = hit.lens;
            }
            if (trace_surface) {
                out.entry_origin = entry;
                out.entry_dir = passage.reflected_dir;
                out.entry_weight = passage.reflected;
            }
            if (trace_multiple) {
                out.multiple_origin = passage.multiple_origin;
                out.multiple_dir = passage.multiple_dir;
                out.multiple_weight = passage.multiple;
            }
            if (!first_lens && trace_internal) {
                out.second_origin = passage.internal_origin;
                out.second_dir = passage.internal_dir;
                out.second_weight = weight * passage.internal;
                out.second_lens = hit.lens;
            }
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
    // One landing and one environment lookup for every way a path ends: a SIMD rasteriser runs
    // each copy of them for every pixel.
    let floor_seen = camera && shaded_lens == NO_LENS && floor != NO_LENS && floor_t(origin, dir, lenses[floor]) < INFINITY;
    var lands_on = select(shaded_lens, floor, floor_seen);
    // A secondary ray that met no lens but heads into the eye lands on the pigment layer below
    // the lens it left (it passed between the lenses), rather than seeing the environment.
    if (!camera && lands_on == NO_LENS && skip != NO_LENS && plane_t(origin, dir, lenses[skip]) < INFINITY) {
        lands_on = skip;
    }
    if (camera && lands_on == NO_LENS) {
        out.color = globals.background;
        return out;
    }
    out.on_eye = true;
    // A secondary ray that meets no lens leaves the eye; so does a ray that never reaches the
    // pigment layer or lands beyond the eye's edge. Otherwise the layer is dark on the rhabdom.
    var seen = Seen(globals.pigment, true);
    if (lands_on != NO_LENS) {
        seen = layer_seen(origin, dir, lands_on, floor_seen);
    }
    out.color = out.color + weight * select(seen.color, environment(dir), seen.environment);
    return out;
}

// What a ray that last passed lens `id` (or a camera ray on its `floor`) sees of the pigment
// layer where it lands: the rhabdom or the pigment, or whether it sees the environment instead,
// having never reached the layer or landed beyond the eye's edge.
struct Seen {
    color: vec3<f32>,
    environment: bool,
}

fn layer_seen(origin: vec3<f32>, dir: vec3<f32>, id: u32, floor: bool) -> Seen {
    let at = landing(origin, dir, id, floor);
    let environment = at.t == INFINITY || at.off_eye;
    let on = !environment && on_rhabdom(origin + dir * at.t, lenses[at.lens], orientations[at.lens]);
    return Seen(select(globals.pigment, globals.rhabdom_color, on), environment);
}

// With facet lenses: the first facet lens the ray enters among lens `around` and its neighbours
// (the facets tile the eye, so a sample within a pixel of the centre's facet lies in it or next
// to it), and the tests made.
// `skip` is left out (the lens a reflected ray leaves: a convex surface is not met again).
fn facet_lens_hit(origin: vec3<f32>, dir: vec3<f32>, around: u32, skip: u32) -> Hit {
    var best = Hit(INFINITY, NO_LENS, 0u, NO_LENS, INFINITY);
    for (var k = 0u; k <= NEIGHBOUR_SLOTS; k = k + 1u) {
        let id = select(neighbours[around * NEIGHBOUR_SLOTS + k - 1u], around, k == 0u);
        if (id == NO_LENS) {
            break;
        }
        if (id == skip) {
            continue;
        }
        best.tests = best.tests + 1u;
        let t = facet_entry(origin, dir, lenses[id], id, 0.0);
        if (t < best.t) {
            best.t = t;
            best.lens = id;
        }
    }
    return best;
}

// What a camera sample sees through facet lens `id` entered `t` along the ray: the environment
// reflected at its surface (or, with traced reflections, the neighbouring facet lens the
// reflection meets, seen the same way once more), the rhabdom or the pigment where the light
// through the lens and the cone lands on the rhabdom plane of the ommatidium it leaves the lens
// into, and the environment in the light the inner surface reflects back out.
fn facet_lens_color(origin: vec3<f32>, dir: vec3<f32>, t: f32, id: u32) -> vec3<f32> {
    var color = vec3<f32>(0.0);
    var weight = 1.0;
    var o = origin;
    var d = dir;
    var hit_t = t;
    var lens_id = id;
    // Loops bounded by the pipeline constants, so that untraced reflections compile away. With
    // Fresnel the surface reflection is followed into the neighbouring facet lens it meets (the
    // facets tile the eye, so an oblique view's reflections mostly meet one), whatever spheres'
    // `traced_reflections` says.
    let traced = select(0u, 1u, FRESNEL);
    for (var bounce = 0u; bounce <= traced; bounce = bounce + 1u) {
        let seen = facet_lens_seen(o, d, hit_t, lens_id);
        color = color + weight * seen.color;
        let entry = o + d * hit_t;
        if (REFLECTIONS && bounce < traced) {
            let next = facet_lens_hit(entry, seen.reflected_dir, lens_id, lens_id);
            if (next.lens != NO_LENS) {
                weight = weight * seen.reflected;
                o = entry;
                d = seen.reflected_dir;
                hit_t = next.t;
                lens_id = next.lens;
                continue;
            }
        }
        if (REFLECTIONS) {
            color = color + weight * seen.reflected * environment(seen.reflected_dir);
        }
        break;
    }
    return color;
}

// What facet_lens_color sees through one lens besides its surface reflection: that reflection's
// direction and weight, for the caller to follow.
struct FacetSeen {
    color: vec3<f32>,
    reflected_dir: vec3<f32>,
    reflected: f32,
}

// A ray leaving the lens under a neighbouring facet (the lenses are one sheet of glass) leaves
// through that neighbour's inner surface.
fn facet_lens_seen(origin: vec3<f32>, dir: vec3<f32>, t: f32, id: u32) -> FacetSeen {
    let lens = lenses[id];
    let reach = facet_ranges[id].reach;
    let entry = origin + dir * t;
    var passage = through_facet_lens(lens, reach, lens, reach, entry, dir);
    var out = id;
    if (!in_facet(passage.origin, lens, id)) {
        for (var k = 0u; k < NEIGHBOUR_SLOTS; k = k + 1u) {
            let n = neighbours[id * NEIGHBOUR_SLOTS + k];
            if (n == NO_LENS) {
                break;
            }
            if (in_facet(passage.origin, lenses[n], n)) {
                out = n;
                break;
            }
        }
        if (out != id) {
            passage = through_facet_lens(lens, reach, lenses[out], facet_ranges[out].reach, entry, dir);
        }
    }
    let exit = lenses[out];
    let t_plane = plane_t(passage.origin, passage.dir, exit);
    let on = t_plane < INFINITY && on_rhabdom(passage.origin + passage.dir * t_plane, exit, orientations[out]);
    var color = passage.transmitted * select(globals.pigment, globals.rhabdom_color, on);
    if (REFLECTIONS) {
        color = color + passage.internal * environment(passage.internal_dir);
    }
    return FacetSeen(color, passage.reflected_dir, passage.reflected);
}

// The facet-lens shading pass: each sample finds its facet lens around the centre's (sample 0
// takes the facet pass's), or where it meets none the pigment disk the centre's ray met, or the
// background.
fn shade_facet_lens(in: VertexOut) -> FragmentOut {
    let corner = floor(in.clip.xy);
    let pixel = vec2<u32>(corner);
    let facet = textureLoad(facets, pixel, 0, 0).x;
    let centre_tests = facet_tests[pixel.x + pixel.y * u32(globals.width)];
    let around = facet & ~FLOOR_FACET;
    var spp = pixel_samples(pixel, facet);
    if (SPP > 1u && SHORTCUTS && !APERTURE && facet != NO_LENS && (facet & FLOOR_FACET) == 0u) {
        // As for spheres: a facet many pixels wide is sampled once.
        let centre = camera_sample(camera_ray(corner + sample_offset(0u, spp)), 0u);
        let t = facet_entry(centre.origin, centre.dir, lenses[facet], facet, 0.0);
        let size = 2.0 * globals.tan_half_fov / globals.height * t;
        if (t < INFINITY && lenses[facet].spacing > globals.facet_pixels * size) {
            spp = 1u;
        }
    }
    let to = min(spp, globals.sample_to);
    var color = vec3<f32>(0.0);
    var tests = 0u;
    var on_eye = false;
    var first = NO_LENS;
    for (var i = globals.sample_from; i < SPP; i = i + 1u) {
        if (i >= to) {
            break;
        }
        let ray = camera_sample(camera_ray(corner + sample_offset(i, spp)), i);
        var hit = Hit(INFINITY, NO_LENS, 0u, NO_LENS, INFINITY);
        if (facet != NO_LENS && (facet & FLOOR_FACET) == 0u && i == 0u && !APERTURE) {
            hit.t = facet_entry(ray.origin, ray.dir, lenses[facet], facet, 0.0);
            hit.lens = select(NO_LENS, facet, hit.t < INFINITY);
        } else if (facet != NO_LENS) {
            hit = facet_lens_hit(ray.origin, ray.dir, around, NO_LENS);
        }
        tests = tests + hit.tests;
        // The floor of the centre's lens: where the sample meets no facet lens, or from behind
        // (an open eye's back) before the one it meets.
        var floored = false;
        if (facet != NO_LENS) {
            let t_floor = floor_t(ray.origin, ray.dir, lenses[around]);
            let behind = dot(ray.dir, lenses[around].axis) > 0.0;
            floored = t_floor < INFINITY && (hit.lens == NO_LENS || (behind && t_floor < hit.t));
        }
        if (floored) {
            on_eye = true;
            let seen = layer_seen(ray.origin, ray.dir, around, true);
            color = color + select(seen.color, environment(ray.dir), seen.environment);
        } else if (hit.lens != NO_LENS) {
            on_eye = true;
            color = color + facet_lens_color(ray.origin, ray.dir, hit.t, hit.lens);
        } else {
            color = color + globals.background;
        }
        if (i == 0u) {
            first = select(hit.lens, NO_LENS, floored);
        }
    }
    if (!on_eye) {
        discard;
    }
    let taken = f32(to - min(globals.sample_from, to));
    return fragment_out(color / taken, first, tests + centre_tests, 0u, pixel, spp);
}

// A pixel's colour (the mean of the samples this pass took) and info: its first lens, its walk
// tests, reflection tests (each saturating) and whether the colour is not finite (exponent bits
// all ones: NaN or infinity), packed as `wgsl.rs` says, the facet pass's disk tests, and the
// samples the pixel takes in all with whether the driver's loop limit cut this pass short.
fn fragment_out(rgb: vec3<f32>, first: u32, tests: u32, reflection_tests: u32, pixel: vec2<u32>, spp: u32) -> FragmentOut {
    let bits = bitcast<vec3<u32>>(rgb) & vec3<u32>(0x7f800000u);
    let non_finite = select(0u, NON_FINITE_BIT, any(bits == vec3<u32>(0x7f800000u)));
    let packed = min(tests, WALK_TESTS_MASK) | (min(reflection_tests, REFLECTION_TESTS_MASK) << REFLECTION_TESTS_SHIFT) | non_finite;
    let samples = min(spp, SAMPLES_MASK) | select(0u, LOOP_LIMIT_BIT, loops_cut_short());
    let disks = u32(textureLoad(disk_tests, pixel, 0).x);
    return FragmentOut(vec4<f32>(rgb, 1.0), vec4<u32>(first, packed, disks, samples));
}

// Whether the driver's loop limit ended this invocation's loops early. llvmpipe counts every
// iteration of every loop of an invocation against one budget of 65,535 (its
// LP_MAX_TGSI_LOOP_ITERATIONS) and, once that is spent, ends each loop after its current
// iteration: a pixel of many heavy samples (`high` at a few hundred samples) comes out
// incomplete, and darker. This loop of two iterations, whose count the compiler cannot know, runs
// its second only while the budget lasts.
fn loops_cut_short() -> bool {
    let two = select(2u, 3u, globals.width < 0.0);
    var runs = 0u;
    for (var k = 0u; k < two; k = k + 1u) {
        runs = runs + 1u;
    }
    return runs < two;
}

// The samples a pixel takes: SPP, or with OUTLINE_SAMPLES one off the lens outlines (a pinhole
// camera's; a focusing camera samples its aperture everywhere). The first of two passes
// (`sample_pass.rs`) takes one everywhere; the second none where one is all a pixel takes (the
// pixel is discarded, keeping the first pass's colour).
fn pixel_samples(pixel: vec2<u32>, facet: u32) -> u32 {
    let spp = select(SPP, 1u, SPP > 1u && OUTLINE_SAMPLES && !APERTURE && !on_outline(pixel, facet));
    if (globals.sample_pass == SAMPLE_PASS_FIRST) {
        return 1u;
    }
    return select(spp, select(0u, spp, spp > 1u), globals.sample_pass == SAMPLE_PASS_SUPERSAMPLED);
}

// Whether the facet pass met another lens (or none) at one of the pixel's four neighbours: the
// pixel lies on a lens outline, where one sample aliases.
fn on_outline(pixel: vec2<u32>, facet: u32) -> bool {
    let last = vec2<u32>(u32(globals.width), u32(globals.height)) - 1u;
    let left = textureLoad(facets, vec2<u32>(max(pixel.x, 1u) - 1u, pixel.y), 0, 0).x;
    let right = textureLoad(facets, vec2<u32>(min(pixel.x + 1u, last.x), pixel.y), 0, 0).x;
    let above = textureLoad(facets, vec2<u32>(pixel.x, max(pixel.y, 1u) - 1u), 0, 0).x;
    let below = textureLoad(facets, vec2<u32>(pixel.x, min(pixel.y + 1u, last.y)), 0, 0).x;
    return any(vec4<u32>(left, right, above, below) != vec4<u32>(facet));
}

// One camera sample of the pixel: the camera ray's path and then, where traced, its reflections.
// One loop runs every path, so the shader holds one copy of the walk (SIMD rasterisers such as
// llvmpipe run every branch of divergent code).
struct Shaded {
    color: vec3<f32>,
    // Sphere tests along the camera path, and along its reflections.
    tests: u32,
    reflection_tests: u32,
    on_eye: bool,
    // The first lens the camera ray entered (NO_LENS if none).
    first: u32,
}

// Sample i of spp of the pixel at `corner`: its first lens from the facet pass (`sample_facet`,
// with `sample_tests`) where it has a layer; `choice` picks its reflection where they are sampled.
fn shade_sample(corner: vec2<f32>, i: u32, spp: u32, sample_facet: u32, sample_tests: u32, t_start: f32, choice: f32) -> Shaded {
    var out = Shaded(vec3<f32>(0.0), 0u, 0u, false, NO_LENS);
    let paths = select(TRACED_REFLECTIONS, min(TRACED_REFLECTIONS, 1u), SAMPLED_REFLECTIONS);
    let ray = camera_sample(camera_ray(corner + sample_offset(i, spp)), i);
    let faceted = i < FACET_LAYERS;
    var origin = ray.origin;
    var dir = ray.dir;
    var weight = 1.0;
    var skip = NO_LENS;
    var camera = true;
    var entry = untraced();
    for (var k = 0u; k <= paths; k = k + 1u) {
        let path = trace_path(origin, dir, select(0.0, t_start, camera && (i == 0u || !APERTURE)), skip, camera, faceted, sample_facet, sample_tests, choice);
        out.color = out.color + weight * path.color;
        if (TRACED_REFLECTIONS > 0u && !camera) {
            out.reflection_tests = out.reflection_tests + path.tests;
            if (k == paths) {
                break;
            }
            // Then the reflection at the first lens's surface, the light reflected inside it
            // twice or more, and the light reflected back inside the second lens.
            let second = k == 3u;
            origin = select(select(entry.multiple_origin, entry.second_origin, second), entry.entry_origin, k == 1u);
            dir = select(select(entry.multiple_dir, entry.second_dir, second), entry.entry_dir, k == 1u);
            weight = select(select(entry.multiple_weight, entry.second_weight, second), entry.entry_weight, k == 1u);
            skip = select(skip, entry.second_lens, second);
            continue;
        }
        out.tests = path.tests;
        out.on_eye = path.on_eye;
        out.first = path.first;
        camera = false;
        if (SAMPLED_REFLECTIONS) {
            // The one reflection the pool kept, carrying the weight of all.
            if (path.chosen_weight == 0.0) {
                break;
            }
            origin = path.chosen_origin;
            dir = path.chosen_dir;
            weight = path.chosen_weight;
            skip = path.chosen_lens;
            continue;
        }
        if (path.split_weight == 0.0 && path.entry_weight == 0.0 && path.multiple_weight == 0.0 && path.second_weight == 0.0) {
            break;
        }
        // First the light reflected inside the first lens (a zero weight adds nothing).
        entry = path;
        origin = path.split_origin;
        dir = path.split_dir;
        weight = path.split_weight;
        skip = path.split_lens;
    }
    return out;
}

// Sample i's first lens, where the facet pass drew it (`facet` is the pixel centre's).
fn sample_facet(pixel: vec2<u32>, i: u32, facet: u32) -> u32 {
    var f = facet;
    if (i > 0u && i < FACET_LAYERS) {
        f = textureLoad(facets, pixel, i, 0).x;
    }
    return f;
}

// Every sample of the pixel.
@fragment
fn fs_main(in: VertexOut) -> FragmentOut {
    if (FACET_LENS) {
        return shade_facet_lens(in);
    }
    let corner = floor(in.clip.xy);
    let centre_dir = camera_ray(corner + sample_offset(0u, SPP));
    // Every sample starts from the proxy depth at the pixel centre: the margin covers the rest.
    let t_start = in.depth / dot(centre_dir, globals.forward) - 3.0 * globals.proxy_offset;
    let pixel = vec2<u32>(corner);
    let facet = textureLoad(facets, pixel, 0, 0).x;
    let centre_tests = facet_tests[pixel.x + pixel.y * u32(globals.width)];
    var spp = pixel_samples(pixel, facet);
    if (SPP > 1u && SHORTCUTS && !APERTURE) {
        // A facet many pixels wide is smooth inside; sampling it more only sharpens its rim.
        // (The centre sample's first lens is its facet's: decided before any sample, every part
        // of a frame drawn in parts decides alike.)
        let centre = facet_hit(centre_dir, facet, 0u);
        let size = 2.0 * globals.tan_half_fov / globals.height * centre.t;
        if (centre.lens != NO_LENS && 2.0 * lenses[centre.lens].radius > globals.facet_pixels * size) {
            spp = 1u;
        }
    }
    let to = min(spp, globals.sample_to);
    var color = vec3<f32>(0.0);
    var tests = 0u;
    var reflection_tests = 0u;
    var on_eye = false;
    var first = NO_LENS;
    // With sampled reflections a sample follows one of its reflections: the choices of a pixel's
    // samples are a radical inverse in base 7 (the sequence's dimensions 1 to 4 are the pixel
    // and the aperture) under a shift hashed from the pixel.
    let choice_shift = f32(cell_hash(pixel.x | (pixel.y << 16u)) >> 8u) / 16777216.0;
    // Loops bounded by the pipeline constants, so that a stage a preset leaves out compiles away.
    for (var i = globals.sample_from; i < SPP; i = i + 1u) {
        if (i >= to) {
            break;
        }
        let choice = fract(radical_inverse(i, 7u) + choice_shift);
        let s = shade_sample(corner, i, spp, sample_facet(pixel, i, facet), select(0u, centre_tests, i == 0u), t_start, choice);
        color = color + s.color;
        tests = tests + s.tests;
        reflection_tests = reflection_tests + s.reflection_tests;
        on_eye = on_eye || s.on_eye;
        if (i == 0u) {
            first = s.first;
        }
    }
    if (!on_eye) {
        discard;
    }
    let taken = f32(to - min(globals.sample_from, to));
    return fragment_out(color / taken, first, tests, reflection_tests, pixel, spp);
}
