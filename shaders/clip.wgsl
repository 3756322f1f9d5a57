// clip.wgsl: antimatter at trace time (m_clip.c), the rules of the CPU engine's
// src/trace/clip.rs: the clip set a ray carries and the crossing counts that decide whether an
// antimatter face is a cut face.
//
// A set is a mask over at most 16 slots, one per material that some antimatter lists
// (`materials[m].clip.x` is material m's slot bit). A path keeps, per slot, the front-minus-back
// crossings of that material's surfaces where it went straight on (never reset, as RADIANCE
// counts them over the ray ancestry). The counts are signed bytes, four to a word; the CPU's
// are i16, and a count past ±127 would take 128 nested surfaces of one material.

struct ClipState {
    mask: u32,
    counts: vec4<u32>,
}

// What a surface is to a ray (ClipHit): an ordinary surface, invisible (go straight on), or an
// antimatter cut face shaded with another material.
const CLIP_SURFACE: u32 = 0u;
const CLIP_PASS: u32 = 1u;
const CLIP_CUT: u32 = 2u;

// `shade` and `next` only for a cut face: its material, and the state a ray going straight on
// through it takes (reflected and shadow rays from the face keep the ray's own).
struct ClipMeet {
    kind: u32,
    shade: u32,
    next: ClipState,
}

fn clip_on() -> bool {
    return (params.flags & FLAG_CLIP) != 0u;
}

fn no_clip() -> ClipState {
    return ClipState(0u, vec4<u32>(0u));
}

fn clip_count(c: ClipState, k: u32) -> i32 {
    return extractBits(bitcast<i32>(c.counts[k >> 2u]), (k & 3u) * 8u, 8u);
}

// ClipTable::crossed: a ray went straight on through a surface of material `m`.
fn clip_crossed(c: ptr<function, ClipState>, m: u32, front: bool) {
    let bit = materials[m].clip.x;
    if (bit == 0u) {
        return;
    }
    let k = firstTrailingBit(bit);
    let w = k >> 2u;
    let off = (k & 3u) * 8u;
    let word = (*c).counts[w];
    let n = extractBits(bitcast<i32>(word), off, 8u) + select(-1, 1, front);
    (*c).counts[w] = insertBits(word, bitcast<u32>(n), off, 8u);
}

// ClipTable::meet: a ray in state `c` meets a surface of material `m` from its front or back;
// `c` is updated as m_clip and raycont do (on a pass the crossing is already counted).
fn clip_meet(c: ptr<function, ClipState>, m: u32, front: bool) -> ClipMeet {
    let rec = materials[m].clip;
    if (((*c).mask & rec.x) != 0u) {
        clip_crossed(c, m, front);
        return ClipMeet(CLIP_PASS, 0u, *c);
    }
    if (mat_kind(m) != M_ANTIMATTER) {
        return ClipMeet(CLIP_SURFACE, 0u, *c);
    }
    // The cut-face test counts the crossings before this face (the ray's ancestry).
    var inside = 0;
    for (var k = 0u; k < 16u; k++) {
        if ((rec.y & (1u << k)) != 0u) {
            inside += clip_count(*c, k);
        }
    }
    var next = *c;
    if (front) {
        next.mask |= rec.y;
    } else {
        next.mask &= ~rec.y;
    }
    clip_crossed(&next, m, front);
    if (rec.z != 0u && inside > 0) {
        return ClipMeet(CLIP_CUT, rec.z - 1u, next);
    }
    *c = next;
    return ClipMeet(CLIP_PASS, 0u, next);
}

// Returned by `clip_surface` for a surface the ray passes invisibly.
const CLIP_PASSES: u32 = 0xffffffffu;

// A walk along a ray (state `c`) meets a surface of material `m`: the material to treat it as
// (`m`, or a cut face's shading material), or CLIP_PASSES to go straight on; `straight_on` gets
// the state a ray that goes on through the surface continues with.
fn clip_surface(c: ptr<function, ClipState>, m: u32, front: bool, straight_on: ptr<function, ClipState>) -> u32 {
    *straight_on = *c;
    let meet = clip_meet(c, m, front);
    if (meet.kind == CLIP_PASS) {
        return CLIP_PASSES;
    }
    if (meet.kind == CLIP_CUT) {
        *straight_on = meet.next;
        return meet.shade;
    }
    clip_crossed(straight_on, m, front);
    return m;
}
