// Result records: copies of what the library wrote, nothing computed here.
using System;

namespace Solstice
{
    /// <summary>Illuminance (lux) per sensor and its standard error (lux).</summary>
    public sealed class SensorResult
    {
        public double[] Lux { get; private set; }
        public double[] StdError { get; private set; }

        internal SensorResult(double[] lux, double[] stdError)
        {
            Lux = lux;
            StdError = stdError;
        }
    }

    /// <summary>Luminance along rays (cd/m²) and each value's standard error (cd/m²).</summary>
    public sealed class LuminanceResult
    {
        public double[] Cd { get; private set; }
        public double[] StdError { get; private set; }

        internal LuminanceResult(double[] cd, double[] stdError)
        {
            Cd = cd;
            StdError = stdError;
        }
    }

    /// <summary>A year of daylight on a sensor grid (IES LM-83). Grid figures are % of sensors
    /// (Sda, Ase) or means over sensors (DaMean, CdaMean, Udi*); Da and AseHours are per sensor;
    /// Hourly (sensors × hours lux, row-major) only when asked for.</summary>
    public sealed class AnnualResult
    {
        public double Sda { get; private set; }
        public double Ase { get; private set; }
        public double DaMean { get; private set; }
        public double CdaMean { get; private set; }
        /// <summary>Mean % of occupied hours below, within and above the UDI band.</summary>
        public double UdiLow { get; private set; }
        public double UdiMid { get; private set; }
        public double UdiUp { get; private set; }
        public uint OccupiedHours { get; private set; }
        /// <summary>Daylight autonomy per sensor, %.</summary>
        public double[] Da { get; private set; }
        /// <summary>Hours of direct sun above the ASE threshold per sensor.</summary>
        public uint[] AseHours { get; private set; }
        /// <summary>Hourly illuminance, lux: element [sensor * Hours + hour]; null unless requested.</summary>
        public float[] Hourly { get; private set; }
        /// <summary>Columns of Hourly (the weather file's records), 0 without it.</summary>
        public uint Hours { get; private set; }

        internal AnnualResult(SolAnnualMetrics m, double[] da, uint[] aseHours, float[] hourly, uint hours)
        {
            Sda = m.sda;
            Ase = m.ase;
            DaMean = m.da_mean;
            CdaMean = m.cda_mean;
            UdiLow = m.udi_low;
            UdiMid = m.udi_mid;
            UdiUp = m.udi_up;
            OccupiedHours = m.occupied_hours;
            Da = da;
            AseHours = aseHours;
            Hourly = hourly;
            Hours = hours;
        }
    }

    /// <summary>What Session.Step did, or (Session.Info) the state of the current image.</summary>
    public sealed class FrameInfo
    {
        /// <summary>Frames rendered by this call (Step only).</summary>
        public uint FramesRendered { get; private set; }
        /// <summary>Frames in the current image (frame 0, the direct-only preview, included).</summary>
        public uint FramesTotal { get; private set; }
        /// <summary>Refinement has stopped (stop rule met or MaxFrames reached).</summary>
        public bool Converged { get; private set; }
        public double ElapsedMs { get; private set; }
        /// <summary>The scene version the current image was rendered from (Scene.Version).</summary>
        public ulong SceneVersion { get; private set; }
        /// <summary>SOL_CACHE_STATE_*: 0 no cache, 1 cached frames shown, 2 unbiased frames shown
        /// after the cache, 3 the scene is not the cache's (path tracing). ABI 1.6.</summary>
        public byte CacheState { get; private set; }
        /// <summary>The engine that rendered the current image's latest frame (Cpu or Gpu). ABI 1.7.</summary>
        public Engine Engine { get; private set; }

        internal FrameInfo(SolFrameInfo c)
        {
            CacheState = c.cache_state;
            Engine = (Engine)c.engine;
            FramesRendered = c.frames_rendered;
            FramesTotal = c.frames_total;
            Converged = c.converged != 0;
            ElapsedMs = c.elapsed_ms;
            SceneVersion = c.scene_version;
        }

        public override string ToString()
        {
            return FramesTotal + " frames, scene version " + SceneVersion + (Converged ? ", converged" : "");
        }
    }

    /// <summary>One region's task-area luminance (cd/m²) and contrasts, with standard errors:
    /// Contrast = L_region / L_surround (the first name, kept), Crv = L_high / L_low of the region
    /// and its surround, Crd = L_surround / L_task.</summary>
    public sealed class RegionResult
    {
        public string Name { get; private set; }
        public double Tal { get; private set; }
        public double TalStdError { get; private set; }
        public double Contrast { get; private set; }
        public double ContrastStdError { get; private set; }
        public double Crv { get; private set; }
        public double CrvStdError { get; private set; }
        public double Crd { get; private set; }
        public double CrdStdError { get; private set; }

        internal RegionResult(string name, SolRegionResult c)
        {
            Name = name;
            Tal = c.tal;
            TalStdError = c.tal_std_error;
            Contrast = c.contrast;
            ContrastStdError = c.contrast_std_error;
            Crv = c.crv;
            CrvStdError = c.crv_std_error;
            Crd = c.crd;
            CrdStdError = c.crd_std_error;
        }
    }

    /// <summary>Glare figures of a session's current image, each with its standard error (0 until
    /// two full frames exist, i.e. Frames ≥ 3).</summary>
    public sealed class GlareResult
    {
        public uint Frames { get; private set; }
        public uint Sources { get; private set; }
        /// <summary>Vertical illuminance at the eye, lux.</summary>
        public double Ev { get; private set; }
        public double EvStdError { get; private set; }
        /// <summary>Daylight glare probability (evalglare 3.06's).</summary>
        public double Dgp { get; private set; }
        public double DgpStdError { get; private set; }
        /// <summary>Simplified DGP (6.22e-5·Ev + 0.184).</summary>
        public double Dgps { get; private set; }
        public double DgpsStdError { get; private set; }
        public double Ugr { get; private set; }
        public double UgrStdError { get; private set; }
        /// <summary>The registered regions' figures, in the order of registration.</summary>
        public RegionResult[] Regions { get; private set; }
        /// <summary>Figures of cached frames (ABI 1.6): the cache's stated error in Ev (lux) and
        /// DGP, which the standard errors leave out; 0 otherwise.</summary>
        public bool Cached { get; private set; }
        public double EvCacheBias { get; private set; }
        public double EvCacheBiasStdError { get; private set; }
        public double DgpCacheBias { get; private set; }
        public double DgpCacheBiasStdError { get; private set; }

        internal GlareResult(SolGlare c, RegionResult[] regions)
        {
            Cached = c.cached != 0;
            EvCacheBias = c.ev_cache_bias;
            EvCacheBiasStdError = c.ev_cache_bias_std_error;
            DgpCacheBias = c.dgp_cache_bias;
            DgpCacheBiasStdError = c.dgp_cache_bias_std_error;
            Frames = c.frames;
            Sources = c.n_sources;
            Ev = c.ev;
            EvStdError = c.ev_std_error;
            Dgp = c.dgp;
            DgpStdError = c.dgp_std_error;
            Dgps = c.dgps;
            DgpsStdError = c.dgps_std_error;
            Ugr = c.ugr;
            UgrStdError = c.ugr_std_error;
            Regions = regions;
        }
    }
}
