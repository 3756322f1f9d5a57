//! The path tracer. At every surface that has a diffuse part it samples the sources explicitly:
//! suns (distant `light` sources) and `light` surfaces with RADIANCE's dirnorm coefficients, and the
//! sky and ground glows with a mixture of sky-brightness and window-portal sampling, combined with
//! the cosine-sampled indirect ray by multiple importance sampling (balance heuristic). Glass and
//! pure-specular trans pass shadow rays with their transmittance, as RADIANCE's direct calculation
//! does. Indirect rays see black where a `light` source is (it is counted by source sampling).
//! An `illum` (mkillum's secondary source) is sampled with the `light`s; other rays see its
//! alternate material, except that indirect rays and sky samples meeting its front see black
//! (see `material::illum` for RADIANCE's rules and [`Aim`]).
//! Paths end by Russian roulette on their weight (RADIANCE's -lw) or at a depth cap (-lr).
//!
//! Light from the sky and ground glows goes through a [`SkyResponse`]: the scene's own sky
//! ([`SceneSky`]) for irradiance and radiance, or a daylight-coefficient tally that bins the path
//! weight by direction instead (`annual::coefficients`). The tracer is generic over it, so the
//! ordinary estimators are monomorphised and pay nothing for the choice.

use super::clip::{ClipHit, ClipState, ClipTable};
use super::rng::{Sampler, hash_combine};
use super::sampling::cosine_hemisphere;
use super::sources::{
    Distant, Environment, MAX_MIRROR_PLANES, MirrorPlane, Portals, SkyDistribution, SurfaceLights, mirror_planes,
};
use crate::accel::{Accel, offset_point};
use crate::color::bright_f32;
use crate::material::normal::{NormalHit, sample_glossy_reflect, sample_glossy_transmit};
use crate::material::{Illum, IllumAlternate, Lobes, Material, MirrorAlternate, Normal, NormalKind};
use crate::scene::{PatternContext, Scene, SceneMaterial};
use glam::Vec3;
use std::f32::consts::PI;

/// Settings with RADIANCE's names where they mean the same thing.
#[derive(Clone, Debug)]
pub struct TraceSettings {
    /// -st: rough specular at or below this is treated as diffuse for indirect light.
    pub specular_threshold: f32,
    /// -lw: path weight (relative to its start) below which Russian roulette applies.
    pub min_weight: f32,
    /// -lr: hard cap on the number of scattering events in a path.
    pub max_depth: u32,
    /// -ab: maximum number of diffuse (ambient) bounces; u32::MAX for unlimited.
    pub max_diffuse_bounces: u32,
    /// Sample glazing as portals for sky light (the largest variance reduction indoors).
    pub use_portals: bool,
    /// Direct and specular light only: sources (sun, sky, lights) are sampled at each diffuse
    /// vertex with full weight and no diffuse path continues (a progressive session's frame 0).
    pub direct_only: bool,
    /// Paths that have made `deep_bounces` or more diffuse bounces continue at each further
    /// diffuse event with probability `deep_survival` (their weight divided by it): unbiased
    /// Russian roulette that spends less on the deep, smooth part of interreflection.
    /// `deep_survival` 1 turns it off.
    pub deep_bounces: u32,
    pub deep_survival: f32,
    /// Last diffuse depth at which the sunlit-patch strategy runs (0 = primary surfaces only).
    pub sunlit_patch_depth: u32,
}

impl Default for TraceSettings {
    fn default() -> Self {
        TraceSettings {
            specular_threshold: 0.15,
            min_weight: 0.1,
            max_depth: 64,
            max_diffuse_bounces: u32::MAX,
            use_portals: true,
            direct_only: false,
            deep_bounces: u32::MAX,
            deep_survival: 1.0,
            sunlit_patch_depth: 2,
        }
    }
}

/// A scene made ready for tracing: acceleration structure plus source samplers.
pub struct PreparedScene {
    pub accel: Accel,
    pub materials: Vec<SceneMaterial>,
    pub env: Environment,
    pub sky: Option<SkyDistribution>,
    pub portals: Option<Portals>,
    pub lights: Option<SurfaceLights>,
    /// Antimatter's clip slots; None without antimatter (then no ray carries a clip set).
    pub clip: Option<ClipTable>,
    /// Planes of flat mirrors, each the aperture of a virtual image of every sun (rtrace -dr 1).
    pub mirrors: Vec<MirrorPlane>,
}

impl PreparedScene {
    pub fn new(scene: &Scene) -> PreparedScene {
        Self::from_accel(scene, Accel::build(scene))
    }

    pub fn from_accel(scene: &Scene, accel: Accel) -> PreparedScene {
        let env = Environment::new(scene);
        let sky = SkyDistribution::new(&env);
        let portals = Portals::new(&accel, &scene.materials);
        let lights = SurfaceLights::new(&accel, &scene.materials);
        let clip = ClipTable::new(&scene.materials);
        let mut mirrors = mirror_planes(&accel, &scene.materials);
        mirrors.truncate(MAX_MIRROR_PLANES);
        PreparedScene { accel, materials: scene.materials.clone(), env, sky, portals, lights, clip, mirrors }
    }

    /// The first of [`PreparedScene::mirrors`] that a mirror triangle with geometric normal `ng`
    /// through `p` lies in (the one whose virtual sources it belongs to).
    #[inline]
    pub fn mirror_plane_of(&self, ng: Vec3, p: Vec3) -> Option<usize> {
        self.mirrors.iter().position(|plane| plane.contains(ng, p))
    }
}

/// What a path does with light from the distant environment (sky and ground glows).
///
/// The integrator asks for the radiance arriving from a direction and reports what each sky term
/// (a ray escaping the scene, or an explicit sky sample) added to the estimate, so that the same
/// paths can either weight the scene's sky or tally their weights per sky patch.
pub trait SkyResponse {
    /// Whether the scene's own emitters take part: distant `light` sources (suns), `light` and
    /// `glow` surfaces. Daylight coefficients leave them out: there the sky basis is the only
    /// source, and it replaces the scene's sky.
    const SCENE_SOURCES: bool;

    /// Radiance seen along `dir` by a ray that escaped the scene; `indirect` as for
    /// [`Environment::escaped`].
    fn radiance(&self, dir: Vec3, indirect: bool) -> Vec3;

    /// One sky term: `contribution` is what it adds to the estimate, i.e. path weight × MIS weight ×
    /// [`SkyResponse::radiance`] (so the path weight itself where that radiance is 1). `direct` is
    /// true when the sky is seen from a sensor's own surface through glass only, with no reflection
    /// or scattering on the way: the part that the five-phase method replaces by an exact sun.
    fn record(&mut self, dir: Vec3, contribution: Vec3, direct: bool);
}

/// The scene's own sky and ground: radiance from [`Environment::escaped`], nothing recorded.
pub struct SceneSky<'a>(pub &'a Environment);

impl SkyResponse for SceneSky<'_> {
    const SCENE_SOURCES: bool = true;

    #[inline]
    fn radiance(&self, dir: Vec3, indirect: bool) -> Vec3 {
        self.0.escaped(dir, indirect)
    }

    #[inline]
    fn record(&mut self, _dir: Vec3, _contribution: Vec3, _direct: bool) {}
}

/// Indirect irradiance read from an irradiance cache (`cache`): a path that reaches a diffuse
/// surface after its first diffuse bounce takes that surface's direct light plus ρ/π × this
/// value instead of continuing, or continues as usual where it returns None (a miss).
pub trait IndirectLookup: Sync {
    /// Indirect irradiance (W/m² RGB) at `p` with normal `n` (scene frame), None on a miss.
    fn indirect(&self, p: Vec3, n: Vec3) -> Option<Vec3>;
}

/// No light from escaped rays: a cache's gather ray leaves sky seen straight from its origin to
/// the explicit sky sampling of that origin's direct part (see [`Tracer::gather_first`]).
struct DarkSky;

impl SkyResponse for DarkSky {
    const SCENE_SOURCES: bool = true;

    #[inline]
    fn radiance(&self, _dir: Vec3, _indirect: bool) -> Vec3 {
        Vec3::ZERO
    }

    #[inline]
    fn record(&mut self, _dir: Vec3, _contribution: Vec3, _direct: bool) {}
}

/// The first diffusely scattering surface met by an irradiance cache's gather ray (through glass
/// and specular events), with the path's throughput to it.
pub struct GatherVertex {
    v: Vertex,
    throughput: Vec3,
    depth: u32,
    /// Distance from the gather origin to the first surface met (glass included).
    pub first_distance: f32,
}

impl GatherVertex {
    /// Where the surface is (scene frame).
    pub fn position(&self) -> Vec3 {
        self.v.p
    }

    /// Its normal, turned toward the side the ray came from.
    pub fn normal(&self) -> Vec3 {
        self.v.n
    }

    /// A cached image frame reads the cache here (see [`Tracer::with_cache_at_primary`]).
    pub fn reads_cache_at_primary(&self) -> bool {
        self.v.lobes.is_diffuse_reflector()
    }

    /// Throughput × diffuse reflectance / π: what multiplies the surface's indirect irradiance to
    /// give the radiance it sends back along the gather ray (its diffuse indirect part).
    pub fn diffuse_factor(&self) -> Vec3 {
        self.throughput * self.v.lobes.diffuse_reflect / PI
    }
}

/// A surface point where a normal material scatters.
struct Vertex {
    p: Vec3,
    /// Normal turned toward the side the ray came from.
    n: Vec3,
    /// Incoming ray direction.
    d: Vec3,
    hit: NormalHit,
    lobes: Lobes,
    /// How this vertex was reached, when a cosine-sampled diffuse event chose the direction and
    /// only straight-through events followed: the sunlit-patch strategy competes with that path.
    prev: Option<PrevDiffuse>,
    /// The clip set and crossings of the ray that reached it (antimatter): its reflected and
    /// shadow rays inherit them.
    clip: ClipState,
}

/// The diffuse event that led to a vertex: its solid-angle pdf and the distance travelled.
#[derive(Clone, Copy)]
struct PrevDiffuse {
    bsdf_pdf: f32,
    dist: f32,
}

/// A shadow ray's result: transmittance and what it crossed of the portals.
#[derive(Clone, Copy)]
struct Transmission {
    t: Vec3,
    /// Σ 1/|cos| over portal crossings (for the sunlit-patch density).
    portal_inv_cos: f32,
    /// Only glass was crossed (no pure-specular trans): what counts as a direct view of the sky.
    only_glass: bool,
}

/// What the last direction-changing event lets source sampling compete with (MIS state).
#[derive(Clone, Copy)]
struct MisState {
    /// Solid-angle pdf of the diffuse event that chose this direction (event choice × direction).
    bsdf_pdf: f32,
    /// Portal-sampling pdf of this direction from the event's vertex.
    portal_pdf: f32,
    /// Distance travelled since that event.
    travelled: f32,
    /// Whether the sunlit-patch strategy ran at that event's vertex (so it competes with this path).
    patch: bool,
}

/// Where a tracer draws its explicit sky samples from.
#[derive(Clone, Copy)]
enum SkySampling<'a> {
    /// No sky to sample.
    None,
    /// A share `portal_fraction` through the portals, the rest by the sky's brightness.
    Mixture(&'a SkyDistribution),
    /// Through the portals only (stratified over their area); the cosine-sampled indirect ray
    /// covers every other direction.
    Portals,
}

pub struct Tracer<'a> {
    pub scene: &'a PreparedScene,
    pub settings: &'a TraceSettings,
    sky: SkySampling<'a>,
    /// Fraction of sky samples drawn through portals when there are any.
    portal_fraction: f32,
    /// Fraction of diffuse indirect directions drawn through portals instead of by the cosine
    /// distribution: what lies beyond the glazing (sky, lit ground, façades) is the bright part.
    indirect_portal_fraction: f32,
    /// Last diffuse depth at which the sunlit-patch strategy runs.
    patch_depth: u32,
    /// Pre-traced sun landings for the sunlit-patch strategy (a renderer's pass), if any.
    landings: Option<&'a SunLandings>,
    /// An irradiance cache that ends paths at a diffuse vertex, if any.
    cache: Option<&'a dyn IndirectLookup>,
    /// Diffuse bounces before the first vertex that reads `cache`: 1 for sensors (their own
    /// vertex keeps every strategy), 0 for cached image frames (the primary surface reads it).
    cache_from: u32,
}

/// Where sunlight through the portals lands, traced once per pass for every pixel of it: the
/// sunlit-patch strategy then draws one of these uniformly instead of tracing a portal point of
/// its own (the inward ray and the sun's shadow ray), which leaves it one connection ray. Each
/// set is a fresh uniform sample of portal points, so every pixel's estimate stays unbiased;
/// pixels of one pass share the set (their errors correlate slightly within that pass, not
/// across passes, so standard errors from pass-to-pass variance stay valid).
pub struct SunLandings {
    /// Per sun (in `Environment::suns` order): the landings whose sun was not blocked.
    per_sun: Vec<Vec<SunLanding>>,
    /// Portal points drawn per sun (blocked and escaping ones included).
    drawn: usize,
}

impl SunLandings {
    /// Portal point `k` (of the `drawn`) of sun `sun`: None for one that found no sunlit
    /// surface (the found ones come first).
    #[inline]
    fn get(&self, sun: usize, k: usize) -> Option<&SunLanding> {
        self.per_sun.get(sun)?.get(k)
    }

    /// The index that a uniform draw `u` picks.
    #[inline]
    fn index(&self, u: f32) -> usize {
        ((u * self.drawn as f32) as usize).min(self.drawn - 1)
    }

    /// Start fetching landing `k` of sun `sun` into the cache: a pass's set (about a megabyte)
    /// is drawn from at random, and waiting for the landing stalled its connection.
    #[inline]
    fn prefetch(&self, sun: usize, k: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(landing) = self.get(sun, k) {
            use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
            let p = landing as *const SunLanding as *const i8;
            // SAFETY: a prefetch is only a hint; `p` points into a live allocation.
            #[allow(unused_unsafe)]
            unsafe {
                _mm_prefetch(p, _MM_HINT_T0);
                _mm_prefetch(p.wrapping_add(std::mem::size_of::<SunLanding>() - 1), _MM_HINT_T0);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = (sun, k);
    }

    /// Landings found (summed over suns).
    pub fn len(&self) -> usize {
        self.per_sun.iter().map(Vec::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The set as the GPU engine's render stage reads it (render.wgsl `landings`), exact f32
    /// values where they are counts or indices: per sun (in `Environment::suns` order) a header
    /// (its first landing's index among all the set's landings, landings found, portal points
    /// drawn, the number of suns), then per landing four vec4: the point and its material, the
    /// geometric normal and the flat flag, the direction to the sun and Σ 1/|cos| over the
    /// portals its sun crossed, the sun's transmittance.
    pub fn gpu_records(&self) -> Vec<[f32; 4]> {
        let suns = self.per_sun.len() as f32;
        let mut out = Vec::with_capacity(self.per_sun.len() + 4 * self.len());
        let mut first = 0;
        for set in &self.per_sun {
            out.push([first as f32, set.len() as f32, self.drawn as f32, suns]);
            first += set.len();
        }
        for landing in self.per_sun.iter().flatten() {
            // Every landing of a set carries its sun (Tracer::trace_sun_landings keeps no other).
            let sun = landing.sun.unwrap_or(Transmission { t: Vec3::ZERO, portal_inv_cos: 0.0, only_glass: true });
            let (p, ng, l) = (landing.p, landing.ng, landing.l);
            out.push([p.x, p.y, p.z, landing.material as f32]);
            out.push([ng.x, ng.y, ng.z, landing.flat as u32 as f32]);
            out.push([l.x, l.y, l.z, sun.portal_inv_cos]);
            out.push([sun.t.x, sun.t.y, sun.t.z, 0.0]);
        }
        out
    }
}

/// Sampler key salt of the landing sets (kept apart from pixel keys).
const LANDING_KEY: u32 = 0x5a17_1a4d;

/// A surface point lit by the sun through a portal.
#[derive(Clone, Copy)]
struct SunLanding {
    /// Direction toward the sun (within its disc).
    l: Vec3,
    p: Vec3,
    /// Geometric normal (winding orientation).
    ng: Vec3,
    material: u32,
    flat: bool,
    /// The sun's transmittance to the point, once traced.
    sun: Option<Transmission>,
}

/// Result of following a ray until it scatters diffusely or ends. Made once per scattering
/// event and matched at once: boxing the vertex would cost an allocation per bounce.
#[allow(clippy::large_enum_variant)]
enum Next {
    Vertex(Vertex),
    Done,
}

impl<'a> Tracer<'a> {
    pub fn new(scene: &'a PreparedScene, settings: &'a TraceSettings) -> Tracer<'a> {
        let sky = match &scene.sky {
            Some(sky) => SkySampling::Mixture(sky),
            None => SkySampling::None,
        };
        Self::with_sky_sampling(scene, settings, sky)
    }

    /// A tracer for a sky of uniform radiance, such as the unit patches of daylight coefficients:
    /// explicit sky samples go through the window portals only (none without portals), since no
    /// particular sky's brightness may shape them and for a uniform sky the cosine-sampled
    /// indirect ray is already the ideal sampling of every other direction. The portal points are
    /// stratified over the portals' area by the sample sequence. (More than one portal sample per
    /// vertex was measured not to pay on the sample office: the error × time stayed the same or
    /// grew.)
    pub fn for_uniform_sky(scene: &'a PreparedScene, settings: &'a TraceSettings) -> Tracer<'a> {
        let portals = settings.use_portals && scene.portals.is_some();
        Self::with_sky_sampling(scene, settings, if portals { SkySampling::Portals } else { SkySampling::None })
    }

    fn with_sky_sampling(scene: &'a PreparedScene, settings: &'a TraceSettings, sky: SkySampling<'a>) -> Tracer<'a> {
        let portals = settings.use_portals && scene.portals.is_some();
        // Mixture fractions tuned on the sample office (variance × rays per sample, sensors at the
        // front, middle and back under clear and overcast skies): BENCHMARKS.md, "Sampling choices".
        let portal_fraction = if portals { 0.6 } else { 0.0 };
        let indirect_portal_fraction = if portals { 0.1 } else { 0.0 };
        let patch_depth = settings.sunlit_patch_depth;
        Tracer {
            scene,
            settings,
            sky,
            portal_fraction,
            indirect_portal_fraction,
            patch_depth,
            landings: None,
            cache: None,
            cache_from: 1,
        }
    }

    /// Irradiance (W/m² RGB) at `p` (scene frame) on a surface facing `n`, one sample: RADIANCE's
    /// `rtrace -I` virtual Lambertian surface with colour π.
    pub fn irradiance_sample(&self, p: Vec3, n: Vec3, sampler: &mut Sampler) -> Vec3 {
        self.irradiance_sample_with(p, n, sampler, &mut SceneSky(&self.scene.env))
    }

    /// [`Tracer::irradiance_sample`] with the sky terms going through `sky`; the value returned is
    /// the sum of everything the path found, the contributions given to `sky` included.
    pub fn irradiance_sample_with<R: SkyResponse>(&self, p: Vec3, n: Vec3, sampler: &mut Sampler, sky: &mut R) -> Vec3 {
        let lamb = Normal::new(NormalKind::Plastic, Vec3::splat(PI), 0.0, 0.0, 0.0, 0.0);
        let hit = lamb.at_hit(Vec3::ONE, 1.0, false);
        let lobes = hit.lobes(self.settings.specular_threshold);
        let v = Vertex { p: p + n * 1.1e-4, n, d: -n, hit, lobes, prev: None, clip: ClipState::default() };
        self.from_vertex_with(v, Vec3::ONE, sampler, 0, true, 0, true, sky)
    }

    /// Radiance along a primary ray (origin in the scene frame), one sample.
    pub fn radiance_sample(&self, origin: Vec3, dir: Vec3, sampler: &mut Sampler) -> Vec3 {
        self.primary(origin, dir, sampler, true)
    }

    /// Like [`Tracer::radiance_sample`], but a sun (distant `light`) reached straight through
    /// glass only is left out: the renderer adds that part exactly, by the sun's coverage of the
    /// pixel times [`Tracer::glass_transmittance`], because a jittered ray finds a sun of a
    /// few pixels too rarely for a stable image. So is a sun reached through glass only with one
    /// reflection in a plane mirror on the way (one of [`PreparedScene::mirrors`]; not with
    /// antimatter): the renderer adds its image by [`Tracer::mirror_sun_transmittance`].
    pub fn radiance_sample_without_visible_suns(&self, origin: Vec3, dir: Vec3, sampler: &mut Sampler) -> Vec3 {
        self.primary(origin, dir, sampler, false)
    }

    /// An irradiance cache's gather ray from `origin` along `dir`: emission met on the way (glow
    /// surfaces; sky and `light` sources are left to the explicit sampling of direct light), and the
    /// first diffusely scattering surface, if any.
    pub fn gather_first(&self, origin: Vec3, dir: Vec3, sampler: &mut Sampler) -> (Vec3, Option<GatherVertex>) {
        let mut l = Vec3::ZERO;
        let mut throughput = Vec3::ONE;
        let mut depth = 1;
        let first = self.scene.accel.intersect(origin, dir, f32::INFINITY).map_or(f32::INFINITY, |h| h.t);
        match self.follow(
            origin,
            dir,
            &mut throughput,
            &mut l,
            None,
            true,
            false,
            false,
            &mut depth,
            ClipState::default(), // a record is never inside antimatter (as sensors)
            sampler,
            &mut DarkSky,
        ) {
            Next::Vertex(v) => (l, Some(GatherVertex { v, throughput, depth, first_distance: first })),
            Next::Done => (l, None),
        }
    }

    /// Radiance a gather vertex sends back along its ray from the sources (sun, sky, lights) by
    /// explicit sampling at full weight, throughput applied. `self` must be a direct-only tracer.
    pub fn gather_direct(&self, g: &GatherVertex, sampler: &mut Sampler) -> Vec3 {
        debug_assert!(self.settings.direct_only, "gather_direct needs a direct-only tracer");
        let sky = &mut SceneSky(&self.scene.env);
        g.throughput * self.direct(&g.v, true, false, false, g.throughput, sampler, sky, false)
    }

    /// Everything a gather vertex sends back along its ray, by unbiased path tracing from it
    /// (the cache's fallback where no record covers the vertex). `self`: a full tracer.
    pub fn gather_path(&self, g: GatherVertex, sampler: &mut Sampler) -> Vec3 {
        let sky = &mut SceneSky(&self.scene.env);
        self.from_vertex_with(g.v, g.throughput, sampler, 1, true, g.depth, false, sky)
    }

    fn primary(&self, origin: Vec3, dir: Vec3, sampler: &mut Sampler, visible_suns: bool) -> Vec3 {
        let sky = &mut SceneSky(&self.scene.env);
        let mut l = Vec3::ZERO;
        let mut throughput = Vec3::ONE;
        let mut depth = 0;
        match self.follow(
            origin,
            dir,
            &mut throughput,
            &mut l,
            None,
            false,
            !visible_suns,
            false,
            &mut depth,
            ClipState::default(),
            sampler,
            sky,
        ) {
            Next::Vertex(v) => l + self.from_vertex_with(v, throughput, sampler, 0, false, depth, false, sky),
            Next::Done => l,
        }
    }

    /// Continue a path from vertex `v`. `sensor`: `v` is a sensor's virtual surface, so that sky
    /// seen from it through glass only is reported to `sky` as direct.
    // `from_vertex`: continuing from a vertex (not a conversion).
    #[allow(clippy::too_many_arguments, clippy::wrong_self_convention)]
    fn from_vertex_with<R: SkyResponse>(
        &self,
        mut v: Vertex,
        mut throughput: Vec3,
        sampler: &mut Sampler,
        mut diffuse: u32,
        mut indirect: bool,
        mut depth: u32,
        sensor: bool,
        sky: &mut R,
    ) -> Vec3 {
        let s = self.settings;
        let w0 = bright_f32(throughput).max(1e-30);
        let mut l = Vec3::ZERO;
        let mut at_sensor = sensor;
        loop {
            let ambient = diffuse < s.max_diffuse_bounces;
            if let Some(cache) = self.cache.filter(|_| diffuse >= self.cache_from && ambient && v.lobes.has_diffuse())
                && (diffuse >= 1 || v.lobes.is_diffuse_reflector())
                && let Some(e) = cache.indirect(v.p, v.n)
            {
                // The surface's direct light (sky at full weight: no diffuse ray of its own
                // competes) plus its cached indirect light; the path ends here.
                l += throughput * self.direct(&v, true, false, at_sensor, throughput, sampler, sky, true);
                return l + throughput * v.lobes.diffuse_reflect / PI * e;
            }
            let patch = self.patch_active(&v, diffuse);
            l += throughput
                * self.direct(&v, ambient || s.direct_only, patch, at_sensor, throughput, sampler, sky, false);
            // Choose one scattering event in proportion to its brightness.
            let w = event_weights(&v.lobes, ambient && !s.direct_only);
            let total: f32 = w.iter().sum();
            if total <= 0.0 {
                return l;
            }
            let mut pick = sampler.next_1d() * total;
            let mut event = 0;
            while event < 5 && pick >= w[event] {
                pick -= w[event];
                event += 1;
            }
            let p_event = w[event] / total;
            let (u1, u2) = sampler.next_2d();
            let mut mis = None;
            let dir = match event {
                0 | 1 => {
                    let side = if event == 0 { v.n } else { -v.n };
                    let dir = if sampler.next_1d() < self.indirect_portal_fraction {
                        let portals = self.scene.portals.as_ref().expect("portal fraction implies portals");
                        let u3 = sampler.next_1d();
                        let (q, _) = portals.sample_point(u1, u2, u3);
                        (q - v.p).normalize_or_zero()
                    } else {
                        cosine_hemisphere(side, u1, u2)
                    };
                    let cos = side.dot(dir);
                    if cos <= 0.0 {
                        return l; // a portal direction on the wrong side: this sample contributes nothing
                    }
                    let portal_pdf = self.portal_pdf(v.p, dir);
                    let pdf = p_event * self.diffuse_direction_pdf(cos, portal_pdf);
                    let coef = if event == 0 { v.lobes.diffuse_reflect } else { v.lobes.diffuse_transmit };
                    throughput *= coef * (cos / PI / pdf);
                    mis = Some(MisState {
                        bsdf_pdf: pdf,
                        portal_pdf,
                        travelled: 0.0,
                        patch: self.patch_active(&v, diffuse),
                    });
                    diffuse += 1;
                    indirect = true;
                    dir
                }
                2 => {
                    throughput *= v.lobes.specular_reflect / p_event;
                    reflect(v.d, v.n)
                }
                3 => {
                    throughput *= v.lobes.straight_transmit / p_event;
                    v.d
                }
                _ => {
                    let reflect_lobe = event == 4;
                    let mut out = None;
                    let (mut a, mut b) = (u1, u2);
                    for _ in 0..10 {
                        out = if reflect_lobe {
                            sample_glossy_reflect(v.n, v.d, v.lobes.alpha2, a, b)
                        } else {
                            sample_glossy_transmit(v.n, v.d, v.lobes.alpha2, a, b)
                        };
                        if out.is_some() {
                            break;
                        }
                        a = sampler.next_1d();
                        b = sampler.next_1d();
                    }
                    let Some(dir) = out else { return l };
                    let coef = if reflect_lobe { v.lobes.glossy_reflect } else { v.lobes.glossy_transmit };
                    throughput *= coef / p_event;
                    indirect = true;
                    dir
                }
            };
            depth += 1;
            if event <= 1 && diffuse > s.deep_bounces && s.deep_survival < 1.0 {
                if sampler.next_1d() >= s.deep_survival {
                    return l;
                }
                throughput /= s.deep_survival;
            }
            if depth > s.max_depth || !roulette(&mut throughput, w0, s.min_weight, sampler) {
                return l;
            }
            let origin = offset_point(v.p, if dir.dot(v.n) >= 0.0 { v.n } else { -v.n });
            match self.follow(
                origin,
                dir,
                &mut throughput,
                &mut l,
                mis,
                indirect,
                false,
                at_sensor,
                &mut depth,
                v.clip,
                sampler,
                sky,
            ) {
                Next::Vertex(next) => {
                    v = next;
                    at_sensor = false;
                }
                Next::Done => return l,
            }
        }
    }

    /// Trace from `origin` along `dir` through specular events until a normal material is hit
    /// (returned as a vertex) or the path ends; emission found on the way is added to `l`.
    /// `from_sensor`: the ray leaves a sensor's surface (sky reached through glass only is direct).
    #[allow(clippy::too_many_arguments)]
    fn follow<R: SkyResponse>(
        &self,
        mut origin: Vec3,
        mut dir: Vec3,
        throughput: &mut Vec3,
        l: &mut Vec3,
        mut mis: Option<MisState>,
        indirect: bool,
        hide_straight_suns: bool,
        from_sensor: bool,
        depth: &mut u32,
        mut clip: ClipState,
        sampler: &mut Sampler,
        sky: &mut R,
    ) -> Next {
        let scene = self.scene;
        let w0 = 1.0;
        // Surfaces passed invisibly (antimatter), bounded in case an offset fails to advance.
        let mut passes = 0u32;
        // Suns are hidden only until something other than glass transmission, or a first
        // reflection in a plane mirror, turns the path.
        let mut straight = hide_straight_suns;
        let mut mirrored = false;
        // Likewise the sky stays seen directly from the sensor.
        let mut direct = from_sensor;
        loop {
            let Some(hit) = scene.accel.intersect(origin, dir, f32::INFINITY) else {
                let le = sky.radiance(dir, indirect || straight);
                let weight = match mis {
                    Some(m) => {
                        let q = self.sky_pdf(dir, m.portal_pdf);
                        m.bsdf_pdf / (m.bsdf_pdf + q)
                    }
                    None => 1.0,
                };
                let c = *throughput * le * weight;
                sky.record(dir, c, direct);
                *l += c;
                return Next::Done;
            };
            let p = origin + dir * hit.t;
            let ng = scene.accel.normal(&hit);
            let cos_in = ng.dot(dir);
            let front = cos_in < 0.0;
            let n = if front { ng } else { -ng };
            if let Some(m) = mis.as_mut() {
                m.travelled += hit.t;
            }
            let mut material = hit.material;
            // The state a ray going straight on through this surface continues with.
            let mut straight_on = clip;
            if let Some(table) = &scene.clip {
                match table.meet(&mut clip, hit.material, front) {
                    ClipHit::Surface => table.crossed(&mut straight_on, material, front),
                    ClipHit::Pass => {
                        passes += 1;
                        if passes > MAX_CLIP_PASSES {
                            return Next::Done;
                        }
                        origin = offset_point(p, -n);
                        continue;
                    }
                    ClipHit::CutFace(shade, next) => {
                        material = shade;
                        straight_on = next;
                    }
                }
            }
            // An illum (m_light.c): its light is counted by source sampling, so an indirect ray
            // (after a diffuse or rough event) that meets its front sees black (badcomponent; this
            // is what keeps the sky behind an illum window from being counted a second time);
            // every other ray sees its alternate material (passillum).
            if let Material::Illum(il) = &scene.materials[material as usize].material {
                if front && indirect {
                    return Next::Done;
                }
                match il.alternate {
                    IllumAlternate::Material(alt) => material = alt,
                    IllumAlternate::Void => {
                        passes += 1;
                        if passes > MAX_CLIP_PASSES {
                            return Next::Done;
                        }
                        origin = offset_point(p, -n);
                        clip = straight_on;
                        continue;
                    }
                }
            }
            // A mirror's alternate material (m_mirror): seen from the back and by rays that made
            // no diffuse or rough event; later rays see the alternate only if it is transparent,
            // else the mirror (so the sun's image is not counted twice).
            if let Material::Mirror(m) = &scene.materials[material as usize].material {
                let pass_ok = !front || !indirect;
                match m.alternate {
                    MirrorAlternate::None => {}
                    MirrorAlternate::Material(alt) => {
                        let transparent = match &scene.materials[alt as usize].material {
                            Material::Glass(_) => true,
                            Material::Normal(nm) => nm.kind == NormalKind::Trans,
                            _ => false,
                        };
                        if pass_ok || transparent {
                            material = alt;
                        }
                    }
                    MirrorAlternate::Void if pass_ok => {
                        passes += 1;
                        if passes > MAX_CLIP_PASSES {
                            return Next::Done;
                        }
                        origin = offset_point(p, -n);
                        continue;
                    }
                    MirrorAlternate::Void => {}
                }
            }
            let mat = &scene.materials[material as usize];
            let pattern = mat.pattern_at(&PatternContext::hit(dir, p, ng, hit.t));
            match &mat.material {
                Material::Glow(g) => {
                    if R::SCENE_SOURCES && front {
                        *l += *throughput * g.radiance * pattern;
                    }
                    return Next::Done;
                }
                Material::Light(li) => {
                    if R::SCENE_SOURCES && front && !indirect {
                        *l += *throughput * li.radiance * pattern;
                    }
                    return Next::Done;
                }
                Material::Mirror(m) => {
                    if !front {
                        return Next::Done;
                    }
                    *throughput *= m.color * pattern;
                    // The sun's image in a plane mirror stays hidden: the renderer adds it
                    // exactly (mirror_sun_transmittance, whose conditions these are).
                    straight = straight
                        && !mirrored
                        && scene.clip.is_none()
                        && m.alternate == MirrorAlternate::None
                        && material == hit.material
                        && scene.mirror_plane_of(ng, p).is_some();
                    mirrored = true;
                    dir = reflect(dir, n);
                    mis = None;
                    direct = false;
                    origin = offset_point(p, n);
                }
                Material::Glass(g) => {
                    let (t, r) = g.coefficients(cos_in.abs());
                    let t = t * pattern;
                    let (bt, br) = (bright_f32(t), bright_f32(r));
                    if bt + br <= 0.0 {
                        return Next::Done;
                    }
                    if sampler.next_1d() * (bt + br) < bt {
                        *throughput *= t * ((bt + br) / bt);
                        origin = offset_point(p, -n);
                        clip = straight_on;
                    } else {
                        *throughput *= r * ((bt + br) / br);
                        dir = reflect(dir, n);
                        mis = None;
                        straight = false;
                        direct = false;
                        origin = offset_point(p, n);
                    }
                }
                Material::Normal(nm) => {
                    let hit = nm.at_hit(pattern, n.dot(-dir), hit.flat);
                    let lobes = hit.lobes(self.settings.specular_threshold);
                    let prev = mis.filter(|m| m.patch).map(|m| PrevDiffuse { bsdf_pdf: m.bsdf_pdf, dist: m.travelled });
                    return Next::Vertex(Vertex { p, n, d: dir, hit, lobes, prev, clip });
                }
                // Antimatter faces are resolved by the clip table above, illums just before.
                Material::Antimatter(_) | Material::Illum(_) => return Next::Done,
            }
            *depth += 1;
            if *depth > self.settings.max_depth || !roulette(throughput, w0, self.settings.min_weight, sampler) {
                return Next::Done;
            }
        }
    }

    #[inline]
    fn is_portal(&self, mesh: u32) -> bool {
        self.scene.portals.as_ref().is_some_and(|p| p.is_portal[mesh as usize])
    }

    /// Whether the sunlit-patch strategy runs at a vertex reached after `diffuse` diffuse events:
    /// it pays where sunlit areas dominate the indirect light, i.e. the first bounces.
    #[inline]
    fn patch_active(&self, v: &Vertex, diffuse: u32) -> bool {
        diffuse <= self.patch_depth
            && diffuse < self.settings.max_diffuse_bounces
            && self.patch_possible()
            && v.lobes.has_diffuse()
    }

    /// Whether the sunlit-patch strategy can run at all (at primary surfaces, the first it
    /// reaches): not in a direct-only tracer, not at -ab 0, not without portals.
    #[inline]
    fn patch_possible(&self) -> bool {
        // Not with antimatter: a landing's clip set would be unknown.
        !self.settings.direct_only
            && self.settings.max_diffuse_bounces > 0
            && self.scene.portals.is_some()
            && self.scene.clip.is_none()
    }

    /// Mixture pdf of sky sampling for `dir`, given the portal-sampling pdf of that direction.
    #[inline]
    fn sky_pdf(&self, dir: Vec3, portal_pdf: f32) -> f32 {
        match self.sky {
            SkySampling::None => 0.0,
            SkySampling::Mixture(sky) => {
                (1.0 - self.portal_fraction) * sky.pdf(dir) + self.portal_fraction * portal_pdf
            }
            SkySampling::Portals => portal_pdf,
        }
    }

    /// Portal-sampling pdf of direction `dir` from point `p` (0 without portals).
    #[inline]
    fn portal_pdf(&self, p: Vec3, dir: Vec3) -> f32 {
        match &self.scene.portals {
            Some(portals) if self.settings.use_portals => portals.pdf_along(p, dir),
            _ => 0.0,
        }
    }

    /// Direction pdf of a diffuse event (cosine/portal mixture) for a direction at cosine `cos`
    /// to the lobe's side, given the direction's portal pdf.
    #[inline]
    fn diffuse_direction_pdf(&self, cos: f32, portal_pdf: f32) -> f32 {
        let b = self.indirect_portal_fraction;
        (1.0 - b) * cos.max(0.0) / PI + b * portal_pdf
    }

    /// Solid-angle pdf with which the vertex's diffuse events produce `dir`.
    #[inline]
    fn diffuse_pdf(&self, v: &Vertex, dir: Vec3, portal_pdf: f32) -> f32 {
        let w = event_weights(&v.lobes, true);
        let total: f32 = w.iter().sum();
        if total <= 0.0 {
            return 0.0;
        }
        let cos = v.n.dot(dir);
        let event = if cos > 0.0 { 0 } else { 1 };
        w[event] / total * self.diffuse_direction_pdf(cos.abs(), portal_pdf)
    }

    /// Explicit source sampling at a vertex: suns, light surfaces, and (if `ambient`) sky glows.
    /// The caller multiplies the result by the path's `throughput`; sky terms are recorded with it
    /// applied. `at_sensor`: `v` is a sensor's surface.
    #[allow(clippy::too_many_arguments)]
    fn direct<R: SkyResponse>(
        &self,
        v: &Vertex,
        ambient: bool,
        patch: bool,
        at_sensor: bool,
        throughput: Vec3,
        sampler: &mut Sampler,
        sky_response: &mut R,
        full_sky: bool,
    ) -> Vec3 {
        let scene = self.scene;
        let mut sum = Vec3::ZERO;
        for (sun_index, (sun, radiance)) in scene.env.suns().filter(|_| R::SCENE_SOURCES).enumerate() {
            let (u1, u2) = sampler.next_2d();
            let l = Environment::sample_sun(sun, u1, u2);
            // With a pass's landing set, the sunlit patch draws its landing now, so that it is
            // fetched while the sun's shadow ray is traced (no other draw comes between, so the
            // numbers are those of drawing it afterwards).
            let landing = match (patch, self.landings) {
                (true, Some(set)) => {
                    let k = set.index(sampler.next_1d());
                    set.prefetch(sun_index, k);
                    Some(set.get(sun_index, k))
                }
                _ => None,
            };
            let coef = v.hit.direct(v.n, v.d, l, sun.solid_angle);
            if coef.max_element() > 0.0
                && let Some(tr) = self.transmit(v, l, f32::INFINITY, Aim::Source)
            {
                // Balance against the sunlit-patch strategy of the previous diffuse vertex.
                let w = match (v.prev, &scene.portals) {
                    (Some(prev), Some(portals)) if tr.portal_inv_cos > 0.0 => {
                        let p_area = v.n.dot(l).abs() * tr.portal_inv_cos / portals.total_area;
                        let p_patch = p_area * prev.dist * prev.dist / v.n.dot(v.d).abs().max(1e-6);
                        prev.bsdf_pdf / (prev.bsdf_pdf + p_patch)
                    }
                    _ => 1.0,
                };
                sum += radiance * coef * tr.t * w;
            }
            // The sun's images in the mirror planes (virtual sources, RADIANCE's -dr 1): the disc
            // sample reflected. Indirect paths that reach the sun by way of a mirror see it black
            // (it is a `light`), so this is the only estimate of that light and nothing is counted
            // twice.
            for plane in &scene.mirrors {
                let ln = l.dot(plane.normal);
                if ln <= 0.0 || plane.normal.dot(v.p) <= plane.offset {
                    continue; // the sun or the vertex behind the mirror
                }
                let lv = l - plane.normal * (2.0 * ln);
                let coef = v.hit.direct(v.n, v.d, lv, sun.solid_angle);
                if coef.max_element() > 0.0
                    && plane.aperture_hit(v.p, lv).is_some()
                    && let Some(t) = self.via_mirror(v, lv, l, plane)
                {
                    sum += radiance * coef * t;
                }
            }
            match landing {
                Some(Some(landing)) => sum += self.connect_landing(v, sun, radiance, landing),
                Some(None) => {}
                None if patch => sum += self.sunlit_patch(v, sun, radiance, sampler),
                None => {}
            }
        }
        if let Some(lights) = scene.lights.as_ref().filter(|_| R::SCENE_SOURCES) {
            let (u1, u2) = sampler.next_2d();
            let u3 = sampler.next_1d();
            let s = lights.sample(u1, u2, u3);
            let to = s.point - v.p;
            let dist2 = to.length_squared();
            let dist = dist2.sqrt();
            let l = to / dist;
            let cos_l = -s.normal.dot(l);
            if cos_l > 0.0 && dist > 0.0 {
                let omega = cos_l / (dist2 * s.pdf_area);
                let coef = v.hit.direct(v.n, v.d, l, omega);
                let aim = if s.illum { Aim::IllumOrAmbient } else { Aim::Source };
                if coef.max_element() > 0.0
                    && let Some(tr) = self.transmit_to(v, s.point, aim)
                {
                    // The pattern (mkillum's distribution) along the shadow ray, as m_light's
                    // raytexture evaluates it.
                    let pattern = scene.materials[s.material as usize]
                        .pattern_at(&PatternContext::hit(l, s.point, s.normal, dist));
                    sum += s.radiance * pattern * coef * tr.t;
                }
            }
        }
        if ambient && v.lobes.has_diffuse() {
            match self.sky {
                SkySampling::None => {}
                SkySampling::Mixture(sky) => {
                    let (u1, u2) = sampler.next_2d();
                    let choose = sampler.next_1d();
                    let dir = match (&scene.portals, choose < self.portal_fraction) {
                        (Some(portals), true) => {
                            let u3 = sampler.next_1d();
                            let (q, _) = portals.sample_point(u1, u2, u3);
                            (q - v.p).normalize_or_zero()
                        }
                        _ => sky.sample(u1, u2).0,
                    };
                    if let Some(c) = self.sky_sample(v, dir, at_sensor, throughput, sky_response, full_sky) {
                        sum += c;
                    }
                }
                SkySampling::Portals => {
                    let portals = scene.portals.as_ref().expect("portal sky sampling implies portals");
                    let (u1, u2) = sampler.next_2d();
                    let dir = (portals.sample_point_2d(u1, u2) - v.p).normalize_or_zero();
                    if let Some(c) = self.sky_sample(v, dir, at_sensor, throughput, sky_response, full_sky) {
                        sum += c;
                    }
                }
            }
        }
        sum
    }

    /// One explicit sky sample toward `dir` from vertex `v`, weighted by the balance heuristic
    /// against the vertex's diffuse continuation; recorded (with `throughput`) and returned, or
    /// None if it finds nothing.
    fn sky_sample<R: SkyResponse>(
        &self,
        v: &Vertex,
        dir: Vec3,
        at_sensor: bool,
        throughput: Vec3,
        sky_response: &mut R,
        full_sky: bool,
    ) -> Option<Vec3> {
        let f = diffuse_cos(v, dir);
        if !(f.max_element() > 0.0) {
            return None;
        }
        // A sky sample stands in for an ambient ray: an illum's front blocks it (badcomponent).
        let tr = self.transmit(v, dir, f32::INFINITY, Aim::IllumOrAmbient)?;
        let le = sky_response.radiance(dir, true);
        let t = tr.t;
        if !(le.max_element() > 0.0) {
            return None;
        }
        let portal_pdf = self.portal_pdf(v.p, dir);
        let q = self.sky_pdf(dir, portal_pdf);
        // No diffuse continuation competes in a direct-only frame.
        let p_b = if self.settings.direct_only || full_sky { 0.0 } else { self.diffuse_pdf(v, dir, portal_pdf) };
        if !(q + p_b > 0.0) {
            return None;
        }
        let c = le * t * f / (q + p_b);
        sky_response.record(dir, throughput * c, at_sensor && tr.only_glass);
        Some(c)
    }

    /// The sunlit-patch strategy: sample a point on the portals, follow the sun's ray inward to the
    /// surface it lights, and connect that point to `v`. It finds the small sunlit areas (floor
    /// patches, reveals) that a cosine-sampled indirect ray rarely hits, and is balanced against
    /// that ray (whose next vertex samples the sun) by the balance heuristic. With a per-pass
    /// [`SunLandings`] set the landing point is drawn from it (one connection ray instead of
    /// three, drawn in [`Tracer::direct`]); otherwise it is traced here.
    fn sunlit_patch(&self, v: &Vertex, sun: &Distant, radiance: Vec3, sampler: &mut Sampler) -> Vec3 {
        match self.land(sun, sampler) {
            Some(landing) => self.connect_landing(v, sun, radiance, &landing),
            None => Vec3::ZERO,
        }
    }

    /// Where a sun ray through a uniformly sampled portal point first meets a normal material,
    /// past any further glass (from `sampler`: two pairs, the direction within the disc and
    /// the portal point, then one value for the point). The sun's transmittance to that point
    /// is left for [`Tracer::connect_landing`] to trace.
    fn land(&self, sun: &Distant, sampler: &mut Sampler) -> Option<SunLanding> {
        let (u1, u2) = sampler.next_2d();
        let (u3, u4) = sampler.next_2d();
        let u5 = sampler.next_1d();
        let scene = self.scene;
        let portals = scene.portals.as_ref()?;
        let l = Environment::sample_sun(sun, u1, u2);
        let (q, nq) = portals.sample_point(u3, u4, u5);
        // Follow −l from the portal through any further glass to the first other surface.
        let mut origin = offset_point(q, if nq.dot(l) > 0.0 { -nq } else { nq });
        for _ in 0..8 {
            let hit = scene.accel.intersect(origin, -l, f32::INFINITY)?;
            let p = origin - l * hit.t;
            match &scene.materials[hit.material as usize].material {
                Material::Glass(_) => {
                    let ng = scene.accel.normal(&hit);
                    origin = offset_point(p, if ng.dot(l) > 0.0 { -ng } else { ng });
                }
                Material::Normal(_) => {
                    return Some(SunLanding {
                        l,
                        p,
                        ng: scene.accel.normal(&hit),
                        material: hit.material,
                        flat: hit.flat,
                        sun: None,
                    });
                }
                _ => return None,
            }
        }
        None
    }

    /// The sun's transmittance from a landing point back out through the portals: None when
    /// something opaque blocks it or it crosses no portal.
    fn landing_sun(&self, landing: &SunLanding) -> Option<Transmission> {
        self.transmit_from(landing.p, landing.ng, landing.l, f32::INFINITY, &ClipState::default(), Aim::Source)
            .filter(|t| t.portal_inv_cos > 0.0)
    }

    /// A landing point's sunlight reflected to `v` (weighted against `v`'s diffuse event).
    fn connect_landing(&self, v: &Vertex, sun: &Distant, radiance: Vec3, landing: &SunLanding) -> Vec3 {
        let scene = self.scene;
        let Some(portals) = &scene.portals else { return Vec3::ZERO };
        let Material::Normal(nm) = &scene.materials[landing.material as usize].material else { return Vec3::ZERO };
        let (py, ng, l) = (landing.p, landing.ng, landing.l);
        let to = py - v.p;
        let dist2 = to.length_squared();
        if dist2 <= 0.0 {
            return Vec3::ZERO;
        }
        let dist = dist2.sqrt();
        let d_xy = to / dist;
        let f = diffuse_cos(v, d_xy);
        if f.max_element() <= 0.0 {
            return Vec3::ZERO;
        }
        let ny = if ng.dot(d_xy) < 0.0 { ng } else { -ng };
        let mat = &scene.materials[landing.material as usize];
        let pattern = mat.pattern_at(&PatternContext::hit(d_xy, py, landing.ng, dist));
        let hit_y = nm.at_hit(pattern, ny.dot(-d_xy), landing.flat);
        let coef_y = hit_y.direct(ny, d_xy, l, sun.solid_angle);
        if coef_y.max_element() <= 0.0 {
            return Vec3::ZERO;
        }
        let sun_tr = match landing.sun {
            Some(t) => t,
            None => match self.landing_sun(landing) {
                Some(t) => t,
                None => return Vec3::ZERO,
            },
        };
        // The connection stands in for the diffuse ray from `v`: an ambient ray.
        let Some(conn) = self.transmit_to(v, py, Aim::IllumOrAmbient) else { return Vec3::ZERO };
        let p_area = ny.dot(l).abs() * sun_tr.portal_inv_cos / portals.total_area;
        let p_omega = p_area * dist2 / ny.dot(d_xy).abs().max(1e-6);
        let p_b = self.diffuse_pdf(v, d_xy, self.portal_pdf(v.p, d_xy));
        f * radiance * coef_y * sun_tr.t * conn.t / (p_omega + p_b)
    }

    /// Trace a pass's set of sun landings (see [`SunLandings`]): `count` per sun, stratified
    /// over the portals by the sample sequence of (`seed`, `pass`). None when the strategy
    /// never runs (no sun, see [`Tracer::patch_possible`]).
    pub fn trace_sun_landings(&self, count: usize, seed: u32, pass: u32) -> Option<SunLandings> {
        use rayon::prelude::*;
        if !self.patch_possible() || count == 0 {
            return None;
        }
        let suns: Vec<&Distant> = self.scene.env.suns().map(|(d, _)| d).collect();
        if suns.is_empty() {
            return None;
        }
        let per_sun = suns
            .iter()
            .enumerate()
            .map(|(k, sun)| {
                let key = hash_combine(LANDING_KEY ^ k as u32, pass);
                let found: Vec<SunLanding> = (0..count as u32)
                    .into_par_iter()
                    .filter_map(|i| {
                        let mut landing = self.land(sun, &mut Sampler::new(seed, key, i))?;
                        landing.sun = Some(self.landing_sun(&landing)?);
                        Some(landing)
                    })
                    .collect();
                found
            })
            .collect();
        Some(SunLandings { per_sun, drawn: count })
    }

    /// End paths at their second diffuse vertex with `cache`'s indirect irradiance there (see
    /// [`IndirectLookup`]); the sensor's own vertex keeps every strategy of the path tracer.
    pub fn with_cache(mut self, cache: Option<&'a dyn IndirectLookup>) -> Tracer<'a> {
        self.cache = cache;
        self.cache_from = 1;
        self
    }

    /// End paths at their first diffuse vertex with `cache`'s indirect irradiance there: a cached
    /// image frame (the primary surface's direct light plus ρ/π × E_ind, RADIANCE's ambient value
    /// at the first bounce). A primary surface that also reflects specularly, glossily or
    /// transmits keeps the full path (the cache holds only front-side diffuse light), and the
    /// next diffuse vertex reads the cache instead.
    pub fn with_cache_at_primary(mut self, cache: Option<&'a dyn IndirectLookup>) -> Tracer<'a> {
        self.cache = cache;
        self.cache_from = 0;
        self
    }

    /// Use `set` for the sunlit-patch strategy instead of tracing each landing.
    pub fn with_sun_landings(mut self, set: Option<&'a SunLandings>) -> Tracer<'a> {
        self.landings = set;
        self
    }

    /// A shadow ray from vertex `v` along `dir` up to `tmax`: passes glass and pure-specular trans
    /// with their transmittance. Returns the transmittance and Σ d²/|cos| over portal crossings, or
    /// None if something opaque is in the way.
    /// Transmittance from `origin` (scene frame) along `dir` to infinity through glass only:
    /// any other surface blocks. The straight-through part that
    /// [`Tracer::radiance_sample_without_visible_suns`] leaves out.
    pub fn glass_transmittance(&self, origin: Vec3, dir: Vec3) -> Vec3 {
        let scene = self.scene;
        if let Some(table) = &scene.clip {
            return self
                .transmit_clipped(table, origin, dir, f32::INFINITY, ClipState::default(), true, Aim::Source)
                .map_or(Vec3::ZERO, |t| t.t);
        }
        let mut t_total = Vec3::ONE;
        let clear = scene.accel.unoccluded(origin, dir, f32::INFINITY, |mesh, instance, slot, t| {
            let mat = &scene.materials[scene.accel.mesh_material[mesh as usize] as usize];
            match &mat.material {
                Material::Glass(g) => {
                    let ng = scene.accel.normal_of(instance, slot);
                    let cos = ng.dot(dir);
                    t_total *= g.coefficients(cos.abs()).0 * mat.pattern_at(&shadow_hit(origin, dir, t, ng));
                    false
                }
                Material::Mirror(m) if m.alternate != MirrorAlternate::None => {
                    self.alternate_blocks(m, origin, dir, t, instance, slot, &mut t_total)
                }
                // A primary ray sees an illum's alternate (passillum).
                Material::Illum(il) => {
                    let mut only_glass = true;
                    self.illum_blocks(
                        il,
                        Aim::Source,
                        mesh,
                        instance,
                        slot,
                        origin,
                        dir,
                        t,
                        &mut t_total,
                        &mut only_glass,
                    ) || !only_glass
                }
                _ => true,
            }
        });
        if clear { t_total } else { Vec3::ZERO }
    }

    /// The sun `sun` seen from `origin` (scene frame) along `dir` as its image in mirror plane
    /// `plane` (an index into [`PreparedScene::mirrors`]): through glass only, as
    /// [`Tracer::glass_transmittance`] passes it, to a front-facing mirror triangle (no alternate
    /// material) whose first plane is `plane`, reflected there into the sun's disc, then through
    /// glass only to the sky. Returns the transmittance times the mirror's reflectance, or zero.
    /// It is the part that [`Tracer::radiance_sample_without_visible_suns`] leaves out after a
    /// mirror reflection, so the two conditions must stay the same (zero with antimatter, where
    /// that sample hides nothing).
    pub fn mirror_sun_transmittance(&self, origin: Vec3, dir: Vec3, sun: &Distant, plane: usize) -> Vec3 {
        let scene = self.scene;
        if scene.clip.is_some() {
            return Vec3::ZERO;
        }
        let mut origin = origin;
        let mut t = Vec3::ONE;
        for _ in 0..MAX_CLIP_PASSES {
            let Some(hit) = scene.accel.intersect(origin, dir, f32::INFINITY) else { return Vec3::ZERO };
            let p = origin + dir * hit.t;
            let ng = scene.accel.normal(&hit);
            let cos = ng.dot(dir);
            let n = if cos < 0.0 { ng } else { -ng };
            let mat = &scene.materials[hit.material as usize];
            match &mat.material {
                Material::Glass(g) => {
                    t *= g.coefficients(cos.abs()).0 * mat.pattern_at(&shadow_hit(origin, dir, hit.t, ng))
                }
                Material::Mirror(m) if m.alternate == MirrorAlternate::None => {
                    if cos >= 0.0 || scene.mirror_plane_of(ng, p) != Some(plane) {
                        return Vec3::ZERO;
                    }
                    let r = reflect(dir, n);
                    if !sun.contains(r) {
                        return Vec3::ZERO;
                    }
                    let pattern = mat.pattern_at(&shadow_hit(origin, dir, hit.t, ng));
                    return t * m.color * pattern * self.glass_transmittance(offset_point(p, n), r);
                }
                Material::Mirror(m) => {
                    if self.alternate_blocks(m, origin, dir, hit.t, hit.instance, hit.slot, &mut t) {
                        return Vec3::ZERO;
                    }
                }
                _ => return Vec3::ZERO,
            }
            origin = offset_point(p, -n);
        }
        Vec3::ZERO
    }

    fn transmit(&self, v: &Vertex, dir: Vec3, tmax: f32, aim: Aim) -> Option<Transmission> {
        self.transmit_from(v.p, v.n, dir, tmax, &v.clip, aim)
    }

    /// [`Tracer::transmit`] toward a point `target` (a sample on a light, a sunlit landing),
    /// stopping just short of it. The ray leaves the offset origin aimed at the target itself:
    /// aimed along the direction from `v.p`, it runs parallel to that line, shifted by the offset
    /// (1.5e-5 m near the frame's axes), and at grazing incidence meets the target's own surface
    /// offset/cos earlier, far beyond any margin (a sensor 2 cm below a light panel read 0 lux).
    fn transmit_to(&self, v: &Vertex, target: Vec3, aim: Aim) -> Option<Transmission> {
        let origin = offset_point(v.p, if (target - v.p).dot(v.n) >= 0.0 { v.n } else { -v.n });
        let to = target - origin;
        let dist = to.length();
        if !(dist > 0.0) {
            return None;
        }
        self.transmit_along(origin, to / dist, dist * (1.0 - 1e-4) - 1e-6, &v.clip, aim)
    }

    /// [`Tracer::transmit`] from point `p` of a surface with normal `n` (either orientation: the
    /// ray leaves on the side `dir` points to).
    fn transmit_from(
        &self,
        p: Vec3,
        n: Vec3,
        dir: Vec3,
        tmax: f32,
        clip: &ClipState,
        aim: Aim,
    ) -> Option<Transmission> {
        let origin = offset_point(p, if dir.dot(n) >= 0.0 { n } else { -n });
        // `tmax` is measured from `p`; the offset origin is up to 256 ulps (6e-5 m at 2 m from
        // the frame's origin) nearer the target, more than a 1e-4·distance margin below 0.6 m,
        // which let a light or illum (or a sunlit-patch landing) block its own shadow ray.
        let tmax = tmax - (origin - p).dot(dir).max(0.0);
        self.transmit_along(origin, dir, tmax, clip, aim)
    }

    /// [`Tracer::transmit_from`] from an origin already offset from its surface.
    fn transmit_along(&self, origin: Vec3, dir: Vec3, tmax: f32, clip: &ClipState, aim: Aim) -> Option<Transmission> {
        let scene = self.scene;
        if let Some(table) = &scene.clip {
            return self.transmit_clipped(table, origin, dir, tmax, *clip, false, aim);
        }
        let mut t_total = Vec3::ONE;
        let mut portal_inv_cos = 0.0f32;
        let mut only_glass = true;
        let clear = scene.accel.unoccluded(origin, dir, tmax, |mesh, instance, slot, t| {
            let mat = &scene.materials[scene.accel.mesh_material[mesh as usize] as usize];
            // Normal and pattern only where the ray may pass: most surfaces met are opaque and
            // end the query.
            match &mat.material {
                Material::Glass(g) => {
                    let ng = scene.accel.normal_of(instance, slot);
                    let cos = ng.dot(dir);
                    t_total *= g.coefficients(cos.abs()).0 * mat.pattern_at(&shadow_hit(origin, dir, t, ng));
                    if self.is_portal(mesh) {
                        portal_inv_cos += 1.0 / cos.abs().max(1e-6);
                    }
                    false
                }
                Material::Normal(nm) if nm.kind == NormalKind::Trans => {
                    let ng = scene.accel.normal_of(instance, slot);
                    let cos = ng.dot(dir);
                    let pattern = mat.pattern_at(&shadow_hit(origin, dir, t, ng));
                    let n = if cos < 0.0 { ng } else { -ng };
                    let h = nm.at_hit(pattern, n.dot(-dir), scene.accel.mesh_flat[mesh as usize]);
                    if !h.pure || h.tspec <= crate::material::FTINY {
                        return true;
                    }
                    t_total *= h.color * h.tspec;
                    only_glass = false;
                    false
                }
                Material::Mirror(m) if m.alternate != MirrorAlternate::None => {
                    self.alternate_blocks(m, origin, dir, t, instance, slot, &mut t_total)
                }
                Material::Illum(il) => {
                    self.illum_blocks(il, aim, mesh, instance, slot, origin, dir, t, &mut t_total, &mut only_glass)
                }
                _ => true,
            }
        });
        if !clear || t_total.max_element() <= 0.0 {
            return None;
        }
        Some(Transmission { t: t_total, portal_inv_cos, only_glass })
    }

    /// A shadow ray from vertex `v` toward a sun's image `lv` in mirror `plane`: through glass and
    /// pure-specular trans to a front-facing mirror triangle of that plane, then, reflected there,
    /// along `l` to the sun. The transmittance including the mirror's reflectance, or None.
    fn via_mirror(&self, v: &Vertex, lv: Vec3, l: Vec3, plane: &MirrorPlane) -> Option<Vec3> {
        let scene = self.scene;
        let mut clip = v.clip;
        let mut origin = offset_point(v.p, if lv.dot(v.n) >= 0.0 { v.n } else { -v.n });
        let mut t_total = Vec3::ONE;
        for _ in 0..MAX_CLIP_PASSES {
            let hit = scene.accel.intersect(origin, lv, f32::INFINITY)?;
            let p = origin + lv * hit.t;
            let ng = scene.accel.normal(&hit);
            let cos = ng.dot(lv);
            let front = cos < 0.0;
            let n = if front { ng } else { -ng };
            let mut material = hit.material;
            let mut straight_on = clip;
            if let Some(table) = &scene.clip {
                match table.meet(&mut clip, material, front) {
                    ClipHit::Pass => {
                        origin = offset_point(p, -n);
                        continue;
                    }
                    ClipHit::Surface => table.crossed(&mut straight_on, material, front),
                    ClipHit::CutFace(shade, next) => {
                        material = shade;
                        straight_on = next;
                    }
                }
            }
            let mat = &scene.materials[material as usize];
            match &mat.material {
                Material::Mirror(m) if front && material == hit.material && plane.contains(ng, p) => {
                    // The reflected ray inherits the clip set of the ray that reached the mirror.
                    let tr = self.transmit_from(p, ng, l, f32::INFINITY, &clip, Aim::Source)?;
                    return Some(t_total * m.color * mat.pattern_at(&PatternContext::hit(lv, p, ng, hit.t)) * tr.t);
                }
                Material::Glass(g) => {
                    t_total *= g.coefficients(cos.abs()).0 * mat.pattern_at(&PatternContext::hit(lv, p, ng, hit.t))
                }
                Material::Normal(nm) if nm.kind == NormalKind::Trans => {
                    let h = nm.at_hit(mat.pattern_at(&PatternContext::hit(lv, p, ng, hit.t)), n.dot(-lv), hit.flat);
                    if !h.pure || h.tspec <= crate::material::FTINY {
                        return None;
                    }
                    t_total *= h.color * h.tspec;
                }
                // A ray toward a virtual source passes an illum as its alternate (passillum).
                Material::Illum(il) => {
                    let mut only_glass = true;
                    if self.illum_blocks(
                        il,
                        Aim::Source,
                        hit.mesh,
                        hit.instance,
                        hit.slot,
                        origin,
                        lv,
                        hit.t,
                        &mut t_total,
                        &mut only_glass,
                    ) {
                        return None;
                    }
                }
                _ => return None,
            }
            clip = straight_on;
            origin = offset_point(p, -n);
        }
        None
    }

    /// A shadow ray (not aimed at a virtual source) meets a mirror with an alternate material:
    /// `void` lets it pass, a glass alternate transmits, anything else blocks. (RADIANCE passes a
    /// `void` one only for shadow rays of points that primary rays reached; here every shadow ray.)
    #[allow(clippy::too_many_arguments)]
    fn alternate_blocks(
        &self,
        m: &crate::material::Mirror,
        origin: Vec3,
        dir: Vec3,
        dist: f32,
        instance: u32,
        slot: u32,
        t: &mut Vec3,
    ) -> bool {
        match m.alternate {
            MirrorAlternate::Void => false,
            MirrorAlternate::Material(alt) => match &self.scene.materials[alt as usize].material {
                Material::Glass(g) => {
                    let ng = self.scene.accel.normal_of(instance, slot);
                    let cos = ng.dot(dir);
                    let pattern = self.scene.materials[alt as usize].pattern_at(&shadow_hit(origin, dir, dist, ng));
                    *t *= g.coefficients(cos.abs()).0 * pattern;
                    false
                }
                _ => true,
            },
            MirrorAlternate::None => true,
        }
    }

    /// A shadow ray meets an illum (m_light.c, see [`Aim`]): whether it is blocked; if not,
    /// `t` takes the alternate material's transmittance (glass, or pure-specular trans, which
    /// clears `only_glass`), and a `void` alternate passes it unchanged.
    #[allow(clippy::too_many_arguments)]
    fn illum_blocks(
        &self,
        il: &Illum,
        aim: Aim,
        mesh: u32,
        instance: u32,
        slot: u32,
        origin: Vec3,
        dir: Vec3,
        dist: f32,
        t: &mut Vec3,
        only_glass: &mut bool,
    ) -> bool {
        let scene = self.scene;
        let ng = scene.accel.normal_of(instance, slot);
        let ctx = shadow_hit(origin, dir, dist, ng);
        let cos = ng.dot(dir);
        if cos < 0.0 && aim == Aim::IllumOrAmbient {
            return true;
        }
        let IllumAlternate::Material(alt) = il.alternate else { return false };
        let mat = &scene.materials[alt as usize];
        match &mat.material {
            Material::Glass(g) => {
                *t *= g.coefficients(cos.abs()).0 * mat.pattern_at(&ctx);
                false
            }
            Material::Normal(nm) if nm.kind == NormalKind::Trans => {
                let n = if cos < 0.0 { ng } else { -ng };
                let h = nm.at_hit(mat.pattern_at(&ctx), n.dot(-dir), scene.accel.mesh_flat[mesh as usize]);
                if !h.pure || h.tspec <= crate::material::FTINY {
                    return true;
                }
                *t *= h.color * h.tspec;
                *only_glass = false;
                false
            }
            _ => true,
        }
    }

    /// A shadow ray through a scene with antimatter: the surfaces along it in order of distance,
    /// each met with the ray's clip state (m_clip's rules), passing glass and pure-specular trans
    /// (`glass_only`: glass alone) and invisible surfaces. Two triangles of one mesh met at the
    /// same distance (a ray through their shared edge) count once.
    #[allow(clippy::too_many_arguments)]
    fn transmit_clipped(
        &self,
        table: &ClipTable,
        origin: Vec3,
        dir: Vec3,
        tmax: f32,
        mut clip: ClipState,
        glass_only: bool,
        aim: Aim,
    ) -> Option<Transmission> {
        let scene = self.scene;
        let mut hits: Vec<(f32, u32, u32, u32)> = Vec::new();
        scene.accel.unoccluded(origin, dir, tmax, |mesh, instance, slot, t| {
            hits.push((t, mesh, instance, slot));
            false
        });
        hits.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut t_total = Vec3::ONE;
        let mut portal_inv_cos = 0.0f32;
        let mut only_glass = true;
        let mut last: Option<(f32, u32)> = None;
        for &(t, mesh, instance, slot) in &hits {
            if let Some((lt, lm)) = last
                && lm == mesh
                && (t - lt).abs() <= 1e-5 * t.max(1.0)
            {
                continue;
            }
            last = Some((t, mesh));
            let ng = scene.accel.normal_of(instance, slot);
            let cos = ng.dot(dir);
            let front = cos < 0.0;
            let mut material = scene.accel.mesh_material[mesh as usize];
            let mut straight_on = clip;
            match table.meet(&mut clip, material, front) {
                ClipHit::Pass => continue,
                ClipHit::Surface => table.crossed(&mut straight_on, material, front),
                ClipHit::CutFace(shade, next) => {
                    material = shade;
                    straight_on = next;
                }
            }
            let mat = &scene.materials[material as usize];
            let at = shadow_hit(origin, dir, t, ng);
            match &mat.material {
                Material::Glass(g) => {
                    t_total *= g.coefficients(cos.abs()).0 * mat.pattern_at(&at);
                    if self.is_portal(mesh) {
                        portal_inv_cos += 1.0 / cos.abs().max(1e-6);
                    }
                }
                Material::Mirror(m) if m.alternate != MirrorAlternate::None => {
                    if self.alternate_blocks(m, origin, dir, t, instance, slot, &mut t_total) {
                        return None;
                    }
                }
                Material::Illum(il) => {
                    if self.illum_blocks(il, aim, mesh, instance, slot, origin, dir, t, &mut t_total, &mut only_glass)
                        || (glass_only && !only_glass)
                    {
                        return None;
                    }
                }
                Material::Normal(nm) if nm.kind == NormalKind::Trans && !glass_only => {
                    let n = if front { ng } else { -ng };
                    let h = nm.at_hit(mat.pattern_at(&at), n.dot(-dir), scene.accel.mesh_flat[mesh as usize]);
                    if !h.pure || h.tspec <= crate::material::FTINY {
                        return None;
                    }
                    t_total *= h.color * h.tspec;
                    only_glass = false;
                }
                _ => return None,
            }
            clip = straight_on;
        }
        if t_total.max_element() <= 0.0 {
            return None;
        }
        Some(Transmission { t: t_total, portal_inv_cos, only_glass })
    }
}

/// How a shadow ray treats the illum surfaces it crosses (m_light.c; see `material::illum`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Aim {
    /// Toward a sun, a `light` or a sun's mirror image, or a primary ray: every illum passes as
    /// its alternate material (wrongsource lets an illum pass unless the aimed source is itself
    /// an illum or a glow; passillum).
    Source,
    /// Toward an illum (illumblock: no relaying from illum to illum), or a sky sample or sunlit-
    /// patch connection, which stand in for an ambient ray (badcomponent): an illum met from its
    /// front blocks; one met from behind passes as its alternate.
    IllumOrAmbient,
}

/// Most invisible surfaces (antimatter) one ray passes before it is given up.
const MAX_CLIP_PASSES: u32 = 1024;

/// The pattern context of a surface met by a shadow ray from `origin` along `dir` at distance `t`.
#[inline]
fn shadow_hit(origin: Vec3, dir: Vec3, t: f32, ng: Vec3) -> PatternContext {
    PatternContext::hit(dir, origin + dir * t, ng, t)
}

/// The vertex's diffuse (ambient) BRDF times |cos| toward `dir`, front or back side.
#[inline]
fn diffuse_cos(v: &Vertex, dir: Vec3) -> Vec3 {
    let cos = v.n.dot(dir);
    if cos > 0.0 { v.lobes.diffuse_reflect * (cos / PI) } else { v.lobes.diffuse_transmit * (-cos / PI) }
}

/// Brightness of each indirect event: diffuse reflect, diffuse transmit, mirror reflect,
/// straight transmit, glossy reflect, glossy transmit.
#[inline]
fn event_weights(lobes: &Lobes, ambient: bool) -> [f32; 6] {
    let amb = if ambient { 1.0 } else { 0.0 };
    [
        amb * bright_f32(lobes.diffuse_reflect),
        amb * bright_f32(lobes.diffuse_transmit),
        bright_f32(lobes.specular_reflect),
        bright_f32(lobes.straight_transmit),
        bright_f32(lobes.glossy_reflect),
        bright_f32(lobes.glossy_transmit),
    ]
}

/// RADIANCE's ray-weight roulette (-lw): below the limit a path survives with probability
/// weight/limit and is promoted so the estimate stays unbiased.
#[inline]
fn roulette(throughput: &mut Vec3, w0: f32, limit: f32, sampler: &mut Sampler) -> bool {
    let w = bright_f32(*throughput) / w0;
    if !(w > 0.0) || !w.is_finite() {
        return false;
    }
    if w < limit {
        let q = w / limit;
        if sampler.next_1d() >= q {
            return false;
        }
        *throughput /= q;
    }
    true
}

#[inline]
fn reflect(d: Vec3, n: Vec3) -> Vec3 {
    d - n * (2.0 * d.dot(n))
}
