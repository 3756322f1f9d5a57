// Options classes: each starts from the library's defaults (size included), so fields this wrapper
// does not set keep the library's defaults, also those of a newer library. Sensor and session
// options come from sol_*_options_init(out, size) (ABI >= 1.7), which writes only this wrapper's
// struct: sol_*_options_default writes the library's whole struct, larger in a newer library.
using System;
using System.Runtime.InteropServices;

namespace Solstice
{
    /// <summary>Options of Scene.Sensors (sol_sensor_options_init, then your changes).</summary>
    public sealed class SensorOptions
    {
        /// <summary>Value of the bounce limits meaning "no limit" (Russian roulette ends paths).</summary>
        public const uint Unlimited = 0xFFFFFFFF;
        private SolSensorOptions c;

        public SensorOptions()
        {
            Library.Ensure();
            try
            {
                Errors.Check(Native.sol_sensor_options_init(ref c, (UIntPtr)Marshal.SizeOf(typeof(SolSensorOptions))));
            }
            catch (EntryPointNotFoundException)
            {
                Native.sol_sensor_options_default(ref c); // a library older than 1.7: its struct is smaller
            }
        }

        /// <summary>Seed of the random sequence: the same seed gives the same result on any thread count.</summary>
        public uint Seed { get { return c.seed; } set { c.seed = value; } }
        /// <summary>Relative standard error to reach per sensor (0.03 = 3 %).</summary>
        public double TargetError { get { return c.target_error; } set { c.target_error = value; } }
        /// <summary>Absolute standard error in lux that is always good enough.</summary>
        public double AbsoluteErrorLux { get { return c.absolute_error_lux; } set { c.absolute_error_lux = value; } }
        /// <summary>Wall-clock budget in seconds after which refinement stops; 0 = none.</summary>
        public double TimeBudgetSeconds { get { return c.time_budget_s; } set { c.time_budget_s = value; } }
        /// <summary>RADIANCE -ab; Unlimited by default.</summary>
        public uint MaxDiffuseBounces { get { return c.max_diffuse_bounces; } set { c.max_diffuse_bounces = value; } }
        public uint MinSamples { get { return c.min_samples; } set { c.min_samples = value; } }
        public uint MaxSamples { get { return c.max_samples; } set { c.max_samples = value; } }
        /// <summary>Sample glazing as portals for sky light (default true).</summary>
        public bool UsePortals { get { return c.use_portals != 0; } set { c.use_portals = value ? (byte)1 : (byte)0; } }

        /// <summary>Which engine traces (SOL_ENGINE_*): Cpu by default; Gpu fails with
        /// Status.GpuError naming what is missing when there is no adapter; Auto takes a discrete
        /// or integrated GPU when there is one, else the CPU.</summary>
        public Engine Engine { get { return (Engine)c.engine; } set { c.engine = (uint)value; } }

        internal SolSensorOptions ToNative() { return c; }
    }

    /// <summary>SOL_ENGINE_*: the engine that traces a computation.</summary>
    public enum Engine : uint { Cpu = 0, Gpu = 1, Auto = 2 }

    /// <summary>SOL_METRIC_*: the metric whose standard error ends a session's refinement.</summary>
    public enum StopMetric : uint { None = 0, Dgp = 1, Ev = 2, Ugr = 3 }

    /// <summary>Options of a Session (sol_session_options_init: 512×512, seed 1, unlimited
    /// bounces, no frame limit, no stop rule, false colour 10-10,000 cd/m² log).</summary>
    public sealed class SessionOptions
    {
        private SolSessionOptions c;

        public SessionOptions()
        {
            Library.Ensure();
            try
            {
                Errors.Check(Native.sol_session_options_init(ref c, (UIntPtr)Marshal.SizeOf(typeof(SolSessionOptions))));
            }
            catch (EntryPointNotFoundException)
            {
                Native.sol_session_options_default(ref c); // a library older than 1.7: its struct is smaller
            }
        }

        /// <summary>Requested picture size; refitted to square pixels (read Session.Width/Height).</summary>
        public uint Width { get { return c.width; } set { c.width = value; } }
        public uint Height { get { return c.height; } set { c.height = value; } }
        public uint Seed { get { return c.seed; } set { c.seed = value; } }
        public uint MaxDiffuseBounces { get { return c.max_diffuse_bounces; } set { c.max_diffuse_bounces = value; } }
        /// <summary>Stop refining after this many frames (frame 0, the direct-only preview,
        /// included); 0 = no limit. With RenderPaths, MaxFrames = N + 1 gives
        /// `solstice render --passes N` pixel for pixel.</summary>
        public uint MaxFrames { get { return c.max_frames; } set { c.max_frames = value; } }
        public StopMetric StopMetric { get { return (StopMetric)c.stop_metric; } set { c.stop_metric = (uint)value; } }
        /// <summary>Standard error at which StopMetric stops refinement (DGP units, lux or UGR units).</summary>
        public double StopTarget { get { return c.stop_target; } set { c.stop_target = value; } }
        public bool FalseColorLog { get { return c.falsecolor_log != 0; } set { c.falsecolor_log = value ? (byte)1 : (byte)0; } }
        public bool UsePortals { get { return c.use_portals != 0; } set { c.use_portals = value ? (byte)1 : (byte)0; } }
        /// <summary>Trace paths as `solstice render` does (a host's final render) instead of the
        /// session's faster settings (ABI 1.2).</summary>
        public bool RenderPaths { get { return c.render_paths != 0; } set { c.render_paths = value ? (byte)1 : (byte)0; } }
        /// <summary>False-colour legend range, cd/m².</summary>
        public double FalseColorMin { get { return c.falsecolor_min; } set { c.falsecolor_min = value; } }
        public double FalseColorMax { get { return c.falsecolor_max; } set { c.falsecolor_max = value; } }
        /// <summary>RADIANCE -lw.</summary>
        public double MinWeight { get { return c.min_weight; } set { c.min_weight = value; } }
        /// <summary>Which engine renders frames (ABI 1.7): Cpu by default; Gpu fails at
        /// new Session(...) when there is no GPU adapter; Auto takes a discrete or integrated
        /// GPU if there is one, else the CPU. A GPU error at a frame moves the session to the
        /// CPU (FrameInfo.Engine says which rendered); cached frames render on the CPU.</summary>
        public Engine Engine { get { return (Engine)c.engine; } set { c.engine = (uint)value; } }
        /// <summary>The display filter (ABI 1.8): true (the default) = ReadRgba8 shows the mean
        /// radiance through the library's variance-guided filter (the specks of the first frames
        /// smoothed, what is certain left as it is); false = the unfiltered mean. The radiance,
        /// pictures and glare figures are never filtered. One read can skip it with
        /// ReadRgba8(mode, unfiltered: true).</summary>
        public bool DisplayFilter { get { return c.display_filter != 0; } set { c.display_filter = value ? 1u : 0u; } }

        internal SolSessionOptions ToNative() { return c; }
    }

    /// <summary>Options of Scene.Annual and Scene.DaylightCoefficients (sol_annual_options_default).</summary>
    public sealed class AnnualOptions
    {
        private SolAnnualOptions c;

        public AnnualOptions()
        {
            Library.Ensure();
            Native.sol_annual_options_default(ref c);
        }

        /// <summary>Reinhart subdivision (gendaymtx -m): 1 = 145 patches + ground.</summary>
        public uint Mf { get { return c.mf; } set { c.mf = value; } }
        /// <summary>Paths per sensor for the daylight coefficients (default 4096).</summary>
        public uint Samples { get { return c.samples; } set { c.samples = value; } }
        /// <summary>Shadow rays per sensor and hour over the sun disc (default 8).</summary>
        public uint SunRays { get { return c.sun_rays; } set { c.sun_rays = value; } }
        public uint Seed { get { return c.seed; } set { c.seed = value; } }
        public uint MaxDiffuseBounces { get { return c.max_diffuse_bounces; } set { c.max_diffuse_bounces = value; } }
        /// <summary>ASE: a sensor counts with at least this many hours (default 250).</summary>
        public uint AseHours { get { return c.ase_hours; } set { c.ase_hours = value; } }
        /// <summary>DA and cDA threshold, lux (default 300).</summary>
        public double DaThreshold { get { return c.da_threshold; } set { c.da_threshold = value; } }
        /// <summary>ASE: direct-sun illuminance above this, lux (default 1000).</summary>
        public double AseThreshold { get { return c.ase_threshold; } set { c.ase_threshold = value; } }
        /// <summary>UDI band, lux (default 100 to 3000).</summary>
        public double UdiLow { get { return c.udi_low; } set { c.udi_low = value; } }
        public double UdiHigh { get { return c.udi_high; } set { c.udi_high = value; } }
        /// <summary>sDA: a sensor counts with DA at least this, percent (default 50).</summary>
        public double SdaPercent { get { return c.sda_percent; } set { c.sda_percent = value; } }
        public double GroundReflectance { get { return c.ground_reflectance; } set { c.ground_reflectance = value; } }
        /// <summary>Which engine traces the daylight coefficients (ABI 1.8): Cpu by default; Gpu
        /// fails when there is no GPU adapter; Auto uses a discrete or integrated GPU if there is
        /// one, else the CPU. The direct sun is traced on the CPU.</summary>
        public Engine Engine { get { return (Engine)c.engine; } set { c.engine = (uint)value; } }

        internal SolAnnualOptions ToNative() { return c; }
    }
}
