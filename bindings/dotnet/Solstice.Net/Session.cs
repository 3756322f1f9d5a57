using System;
using System.Collections.Generic;
using System.Runtime.InteropServices;

namespace Solstice
{
    /// <summary>SOL_DISPLAY_*: how ReadRgba8 maps radiance to colour.</summary>
    public enum DisplayMode : uint
    {
        /// <summary>Tone-mapped (Reinhard's global photographic operator, sRGB).</summary>
        ToneMap = 0,
        /// <summary>False colour of luminance over the options' legend range.</summary>
        FalseColor = 1,
    }

    internal static class DisplayFlags
    {
        /// <summary>SOL_DISPLAY_UNFILTERED (ABI 1.8), OR-ed into the mode: that read skips the
        /// display filter.</summary>
        internal const uint Unfiltered = 0x100;

        internal static uint Mode(DisplayMode mode, bool unfiltered)
        {
            return (uint)mode | (unfiltered ? Unfiltered : 0u);
        }
    }

    /// <summary>SOL_REGION_*.</summary>
    public enum RegionKind : uint { Rect = 0, Cone = 1 }

    /// <summary>A region of the view for task-area luminance (TAL) and contrast.</summary>
    public sealed class Region
    {
        public RegionKind Kind { get; set; }
        /// <summary>A name for messages and RegionResult.Name (may be null).</summary>
        public string Name { get; set; }
        /// <summary>Rect: columns X0 ≤ x &lt; X1, rows Y0 ≤ y &lt; Y1 counted from the top.</summary>
        public uint X0 { get; set; }
        public uint Y0 { get; set; }
        public uint X1 { get; set; }
        public uint Y1 { get; set; }
        /// <summary>Cone: axis (world direction), half-angle, and the surround annulus's outer
        /// half-angle for the contrast (0 = the rest of the view), degrees.</summary>
        public double[] Direction { get; set; }
        public double HalfAngleDeg { get; set; }
        public double SurroundHalfAngleDeg { get; set; }

        public Region() { Direction = new double[3]; }

        public static Region Rect(uint x0, uint y0, uint x1, uint y1, string name = null)
        {
            return new Region { Kind = RegionKind.Rect, X0 = x0, Y0 = y0, X1 = x1, Y1 = y1, Name = name };
        }

        public static Region Cone(double[] direction, double halfAngleDeg, double surroundHalfAngleDeg = 0, string name = null)
        {
            return new Region
            {
                Kind = RegionKind.Cone, Direction = direction, HalfAngleDeg = halfAngleDeg,
                SurroundHalfAngleDeg = surroundHalfAngleDeg, Name = name,
            };
        }
    }

    /// <summary>A progressive render of a view in a scene: frame 0 is a direct-only preview and
    /// each later frame adds one full path sample per pixel. Step it on your thread, or Start it
    /// on a library thread and poll Info, ReadRgba8 and Glare (no callback is ever made from that
    /// thread). After a scene edit accumulation restarts; Info.SceneVersion says which version the
    /// current image shows.</summary>
    public sealed class Session : IDisposable
    {
        private readonly SessionHandle handle;
        private readonly List<string> regionNames = new List<string>();

        /// <param name="options">null for the library's defaults.</param>
        public Session(Scene scene, View view, SessionOptions options)
        {
            if (scene == null) throw new ArgumentNullException("scene");
            if (view == null) throw new ArgumentNullException("view");
            var s = scene.H("Session");
            SolView v = view.ToNative();
            SolSessionOptions o = (options ?? new SessionOptions()).ToNative();
            Errors.Check(Native.sol_session_new(s, ref v, ref o, out handle));
            Scene = scene;
        }

        /// <summary>The scene this session renders.</summary>
        public Scene Scene { get; private set; }

        private SessionHandle H(string method) { return HandleCheck.Live(handle, "Session", method); }

        public bool IsDisposed { get { return handle.IsClosed; } }

        /// <summary>Stops background rendering and frees the session (idempotent).</summary>
        public void Dispose() { handle.Dispose(); }

        /// <summary>Renders whole frames on this thread until the next would exceed
        /// <paramref name="budgetMs"/> (at least one unless refinement has stopped).</summary>
        public FrameInfo Step(double budgetMs)
        {
            var c = NewFrameInfo();
            Errors.Check(Native.sol_session_step(H("Step"), budgetMs, ref c));
            return new FrameInfo(c);
        }

        /// <summary>Renders in the background on a library thread until Stop or Dispose.</summary>
        public void Start() { Errors.Check(Native.sol_session_start(H("Start"))); }

        /// <summary>Stops background rendering, waiting for the frame in progress.</summary>
        public void Stop() { Errors.Check(Native.sol_session_stop(H("Stop"))); }

        /// <summary>The current image's state, without rendering.</summary>
        public FrameInfo Info
        {
            get
            {
                var c = NewFrameInfo();
                Errors.Check(Native.sol_session_info(H("Info"), ref c));
                return new FrameInfo(c);
            }
        }

        /// <summary>Picture width after the square-pixel fit.</summary>
        public int Width { get { uint w, h; Size(out w, out h); return (int)w; } }
        public int Height { get { uint w, h; Size(out w, out h); return (int)h; } }

        private void Size(out uint width, out uint height)
        {
            Errors.Check(Native.sol_session_size(H("Size"), out width, out height));
        }

        /// <summary>Changes the view; accumulation restarts (no image until its frame 0).</summary>
        public void SetView(View view)
        {
            var h = H("SetView");
            if (view == null) throw new ArgumentNullException("view");
            SolView v = view.ToNative();
            Errors.Check(Native.sol_session_set_view(h, ref v));
        }

        /// <summary>The current image as RGBA8, 4 bytes per pixel, rows from the top (through the
        /// display filter unless SessionOptions.DisplayFilter is false).</summary>
        public byte[] ReadRgba8(DisplayMode mode) { return ReadRgba8(mode, false); }

        /// <summary>ReadRgba8(mode), with unfiltered = true skipping the display filter for this
        /// read whatever SessionOptions.DisplayFilter says (SOL_DISPLAY_UNFILTERED, ABI 1.8).</summary>
        public byte[] ReadRgba8(DisplayMode mode, bool unfiltered)
        {
            var h = H("ReadRgba8");
            uint w, hgt;
            Size(out w, out hgt);
            var buf = new byte[(long)w * hgt * 4];
            Errors.Check(Native.sol_session_read_rgba8(h, DisplayFlags.Mode(mode, unfiltered), buf, new UIntPtr((ulong)buf.Length)));
            return buf;
        }

        /// <summary>Reads into a buffer the caller reuses (a display conduit's bitmap, say); one
        /// smaller than Width × Height × 4 is SolsticeException with Status.BufferTooSmall.</summary>
        public void ReadRgba8(DisplayMode mode, byte[] buffer) { ReadRgba8(mode, buffer, false); }

        /// <summary>ReadRgba8(mode, buffer), unfiltered as in ReadRgba8(mode, unfiltered).</summary>
        public void ReadRgba8(DisplayMode mode, byte[] buffer, bool unfiltered)
        {
            var h = H("ReadRgba8");
            if (buffer == null) throw new ArgumentNullException("buffer");
            Errors.Check(Native.sol_session_read_rgba8(h, DisplayFlags.Mode(mode, unfiltered), buffer, new UIntPtr((ulong)buffer.Length)));
        }

        /// <summary>The current image's radiance, W/sr/m², 3 floats per pixel, rows from the top.</summary>
        public float[] ReadRadiance()
        {
            var h = H("ReadRadiance");
            uint w, hgt;
            Size(out w, out hgt);
            var buf = new float[(long)w * hgt * 3];
            Errors.Check(Native.sol_session_read_radiance(h, buf, new UIntPtr((ulong)buf.Length)));
            return buf;
        }

        /// <summary>Reads into a reused buffer (at least Width × Height × 3 floats).</summary>
        public void ReadRadiance(float[] buffer)
        {
            var h = H("ReadRadiance");
            if (buffer == null) throw new ArgumentNullException("buffer");
            Errors.Check(Native.sol_session_read_radiance(h, buffer, new UIntPtr((ulong)buffer.Length)));
        }

        /// <summary>Registers a region; returns its index in GlareResult.Regions.</summary>
        public uint AddRegion(Region region)
        {
            var h = H("AddRegion");
            if (region == null) throw new ArgumentNullException("region");
            double[] d = region.Direction ?? new double[3];
            if (d.Length != 3)
                throw new ArgumentException("Region.Direction has " + d.Length + " values: expected 3", "region");
            byte[] name = region.Name == null ? null : Utf8.Encode(region.Name, "region.Name");
            GCHandle pin = name == null ? default(GCHandle) : GCHandle.Alloc(name, GCHandleType.Pinned);
            try
            {
                var c = new SolRegion
                {
                    size = (uint)Marshal.SizeOf(typeof(SolRegion)),
                    kind = (uint)region.Kind,
                    name = name == null ? IntPtr.Zero : pin.AddrOfPinnedObject(),
                    x0 = region.X0, y0 = region.Y0, x1 = region.X1, y1 = region.Y1,
                    direction0 = d[0], direction1 = d[1], direction2 = d[2],
                    half_angle_deg = region.HalfAngleDeg,
                    surround_half_angle_deg = region.SurroundHalfAngleDeg,
                };
                uint index;
                Errors.Check(Native.sol_session_add_region(h, ref c, out index));
                lock (regionNames)
                {
                    while (regionNames.Count <= index) regionNames.Add(null);
                    regionNames[(int)index] = region.Name ?? "region " + index;
                }
                return index;
            }
            finally
            {
                if (pin.IsAllocated) pin.Free();
            }
        }

        /// <summary>Glare figures of the current image (Ev, DGP, DGPs, UGR and the regions' TAL
        /// and contrast), each with its standard error.</summary>
        public GlareResult Glare()
        {
            var h = H("Glare");
            int capacity;
            lock (regionNames) capacity = regionNames.Count;
            while (true)
            {
                var results = new SolRegionResult[Math.Max(capacity, 1)];
                GCHandle pin = GCHandle.Alloc(results, GCHandleType.Pinned);
                SolGlare c;
                try
                {
                    c = new SolGlare
                    {
                        size = (uint)Marshal.SizeOf(typeof(SolGlare)),
                        regions = capacity > 0 ? pin.AddrOfPinnedObject() : IntPtr.Zero,
                        regions_capacity = (uint)capacity,
                    };
                    Errors.Check(Native.sol_session_glare(h, ref c));
                }
                finally
                {
                    pin.Free();
                }
                if (c.n_regions > capacity)
                {
                    capacity = (int)c.n_regions; // regions added by another thread meanwhile
                    continue;
                }
                var regions = new RegionResult[c.n_regions];
                lock (regionNames)
                {
                    for (int k = 0; k < regions.Length; k++)
                    {
                        string label = k < regionNames.Count && regionNames[k] != null ? regionNames[k] : "region " + k;
                        regions[k] = new RegionResult(label, results[k]);
                    }
                }
                return new GlareResult(c, regions);
            }
        }

        /// <summary>Writes the current image as a RADIANCE picture (.hdr/.pic) or OpenEXR (.exr).</summary>
        public void SaveHdr(string path)
        {
            Errors.Check(Native.sol_session_save_hdr(H("SaveHdr"), Utf8.Encode(path, "path")));
        }

        private static SolFrameInfo NewFrameInfo()
        {
            return new SolFrameInfo { size = (uint)Marshal.SizeOf(typeof(SolFrameInfo)) };
        }
    }
}
