using System;
using System.Threading;

namespace Solstice
{
    /// <summary>A Solstice scene: materials, triangle meshes on layers, and a sky. Loads and edits
    /// are serialised by the library, so a scene may be edited while sessions of it render in
    /// the background; sessions keep the scene's contents alive until they are disposed.</summary>
    public sealed class Scene : IDisposable
    {
        private readonly SceneHandle handle;

        public Scene()
        {
            Library.Ensure();
            Errors.Check(Native.sol_scene_new(out handle));
        }

        internal SceneHandle H(string method) { return HandleCheck.Live(handle, "Scene", method); }

        public bool IsDisposed { get { return handle.IsClosed; } }

        /// <summary>Frees the scene now (idempotent). Sessions of it keep working.</summary>
        public void Dispose() { handle.Dispose(); }

        // -- loads and edits -----------------------------------------------------------------------

        /// <summary>Reads a RADIANCE .rad/.mat/.sky or an .obj file onto <paramref name="layer"/>.
        /// Errors name the file and line; on any error the scene is unchanged.</summary>
        public void Load(string path, uint layer = 0)
        {
            var h = H("Load");
            byte[] p = Utf8.Encode(path, "path");
            Errors.Check(layer == 0 ? Native.sol_scene_load(h, p) : Native.sol_scene_load_layer(h, p, layer));
        }

        /// <summary>Defines one RADIANCE material from its text (e.g. "void plastic grey 0 0 5 .5 .5 .5 0 0");
        /// returns its id.</summary>
        public uint DefineMaterial(string radText)
        {
            var h = H("DefineMaterial");
            uint id;
            Errors.Check(Native.sol_material_define(h, Utf8.Encode(radText, "radText"), out id));
            return id;
        }

        /// <summary>The id of a material defined by a loaded file or DefineMaterial.</summary>
        public uint FindMaterial(string name)
        {
            var h = H("FindMaterial");
            uint id;
            Errors.Check(Native.sol_material_find(h, Utf8.Encode(name, "name"), out id));
            return id;
        }

        /// <summary>Adds a triangle mesh: <paramref name="xyz"/> holds x y z per vertex (metres),
        /// <paramref name="indices"/> three vertex indices per triangle, counter-clockwise seen from
        /// the front. Returns the mesh id. NaN vertices and indices out of range are
        /// SolsticeException (InvalidArgument) naming the value.</summary>
        public uint AddMesh(double[] xyz, uint[] indices, uint material, uint layer = 0)
        {
            var h = H("AddMesh");
            uint nv = Arrays.Rows(xyz, 3, "xyz"), nt = Arrays.Rows(indices, 3, "indices");
            uint id;
            Errors.Check(Native.sol_mesh_add(h, xyz, nv, indices, nt, material, layer, out id));
            return id;
        }

        /// <summary>Replaces a mesh's vertices and triangles; its material, layer and transform stay.</summary>
        public void ReplaceMesh(uint mesh, double[] xyz, uint[] indices)
        {
            var h = H("ReplaceMesh");
            uint nv = Arrays.Rows(xyz, 3, "xyz"), nt = Arrays.Rows(indices, 3, "indices");
            Errors.Check(Native.sol_mesh_replace(h, mesh, xyz, nv, indices, nt));
        }

        /// <summary>Sets a mesh's local-to-world transform: 16 doubles, a 4×4 matrix in row-major
        /// order (translation in elements 3, 7, 11), as RhinoCommon's Transform M00..M33.</summary>
        public void SetTransform(uint mesh, double[] rowMajor4x4)
        {
            var h = H("SetTransform");
            if (rowMajor4x4 == null) throw new ArgumentNullException("rowMajor4x4");
            if (rowMajor4x4.Length != 16)
                throw new ArgumentException("rowMajor4x4 has " + rowMajor4x4.Length + " values: expected 16 (a 4×4 matrix)", "rowMajor4x4");
            Errors.Check(Native.sol_mesh_set_transform(h, mesh, rowMajor4x4));
        }

        public void SetMaterial(uint mesh, uint material)
        {
            Errors.Check(Native.sol_mesh_set_material(H("SetMaterial"), mesh, material));
        }

        /// <summary>Removes a mesh; its id is not reused.</summary>
        public void RemoveMesh(uint mesh)
        {
            Errors.Check(Native.sol_mesh_remove(H("RemoveMesh"), mesh));
        }

        /// <summary>Shows or hides every mesh on a layer (showing a visible layer is no edit).</summary>
        public void SetLayerVisible(uint layer, bool visible)
        {
            Errors.Check(Native.sol_layer_set_visible(H("SetLayerVisible"), layer, visible ? (byte)1 : (byte)0));
        }

        /// <summary>Replaces the scene's sun, sky and ground glows by <paramref name="sky"/>
        /// (gensky/gendaylit evaluated in the library).</summary>
        public void SetSky(Sky sky)
        {
            var h = H("SetSky");
            if (sky == null) throw new ArgumentNullException("sky");
            SolSky c = sky.ToNative();
            Errors.Check(Native.sol_sky_set(h, ref c));
        }

        /// <summary>The scene version, bumped by every load and edit (compare with
        /// FrameInfo.SceneVersion to know an image shows the latest edit).</summary>
        public ulong Version
        {
            get
            {
                ulong v;
                Errors.Check(Native.sol_scene_version(H("Version"), out v));
                return v;
            }
        }

        // -- computations --------------------------------------------------------------------------

        /// <summary>Illuminance at sensors: <paramref name="rays"/> holds x y z dx dy dz per sensor
        /// (position in metres, the direction the measuring surface faces). Options left null keep
        /// the library's defaults.</summary>
        public SensorResult Sensors(double[] rays, SensorOptions options = null)
        {
            var h = H("Sensors");
            uint n = Arrays.Rows(rays, 6, "rays");
            SolSensorOptions o = (options ?? new SensorOptions()).ToNative();
            var lux = new double[n];
            var se = new double[n];
            Errors.Check(Native.sol_sensors_compute(h, rays, new UIntPtr(n), ref o, lux, se));
            return new SensorResult(lux, se);
        }

        /// <summary>Luminance (cd/m²) along rays, as rtrace -ov without -I: <paramref name="rays"/>
        /// holds x y z dx dy dz per ray (a point luminance meter's origin and view direction).
        /// AbsoluteErrorLux of the options is read as the absolute target in cd/m².</summary>
        public LuminanceResult Luminance(double[] rays, SensorOptions options = null)
        {
            var h = H("Luminance");
            uint n = Arrays.Rows(rays, 6, "rays");
            SolSensorOptions o = (options ?? new SensorOptions()).ToNative();
            var cd = new double[n];
            var se = new double[n];
            Errors.Check(Native.sol_rays_luminance(h, rays, new UIntPtr(n), ref o, cd, se));
            return new LuminanceResult(cd, se);
        }

        /// <summary>Climate-based daylight metrics (sDA, ASE, DA, cDA, UDI; occupied 8:00-18:00) of
        /// sensors <paramref name="rays"/> (x y z dx dy dz each) for a year of
        /// <paramref name="weather"/>. The scene's own sky is not used.
        /// <paramref name="progress"/> gets the fraction done (never decreasing, 1 at the end) on
        /// this thread; returning true cancels. Cancelling <paramref name="cancellation"/> (from any
        /// thread) does too. Either gives SolsticeException with Status.Cancelled; an exception
        /// thrown by <paramref name="progress"/> cancels the run and is re-thrown after it.</summary>
        public AnnualResult Annual(double[] rays, Weather weather, AnnualOptions options = null,
            Func<double, bool> progress = null, bool hourly = false,
            CancellationToken cancellation = default(CancellationToken))
        {
            var h = H("Annual");
            if (weather == null) throw new ArgumentNullException("weather");
            var w = weather.H("Annual");
            uint n = Arrays.Rows(rays, 6, "rays");
            SolAnnualOptions o = (options ?? new AnnualOptions()).ToNative();
            var m = new SolAnnualMetrics { size = (uint)System.Runtime.InteropServices.Marshal.SizeOf(typeof(SolAnnualMetrics)) };
            var da = new double[n];
            var aseHours = new uint[n];
            using (var relay = new ProgressRelay(progress, cancellation))
            using (var hourlyOut = hourly ? new OutPointer() : null)
            {
                int status = Native.sol_annual_metrics(h, rays, new UIntPtr(n), w, ref o, relay.Callback, IntPtr.Zero,
                    relay.CancelFlag, ref m, da, aseHours, hourlyOut == null ? IntPtr.Zero : hourlyOut.Address);
                MatrixHandle matrix = hourlyOut == null ? null : hourlyOut.TakeMatrix();
                using (matrix)
                {
                    relay.Finish(status);
                    Errors.Check(status);
                    float[] values = null;
                    uint hours = 0;
                    if (matrix != null)
                    {
                        var mat = new Matrix(matrix);
                        values = mat.Read();
                        hours = (uint)mat.Columns;
                    }
                    return new AnnualResult(m, da, aseHours, values, hours);
                }
            }
        }

        /// <summary>Daylight coefficients (rcontrib -I+ semantics) of sensors <paramref name="rays"/>:
        /// a sensors × patches × 3 matrix, ground patch first. Progress and cancellation as in
        /// Annual.</summary>
        public Matrix DaylightCoefficients(double[] rays, AnnualOptions options = null,
            Func<double, bool> progress = null, CancellationToken cancellation = default(CancellationToken))
        {
            var h = H("DaylightCoefficients");
            uint n = Arrays.Rows(rays, 6, "rays");
            SolAnnualOptions o = (options ?? new AnnualOptions()).ToNative();
            using (var relay = new ProgressRelay(progress, cancellation))
            {
                MatrixHandle result;
                int status = Native.sol_annual_daylight_coefficients(h, rays, new UIntPtr(n), ref o, relay.Callback,
                    IntPtr.Zero, relay.CancelFlag, out result);
                if (status != 0) result.Dispose();
                relay.Finish(status);
                Errors.Check(status);
                return new Matrix(result);
            }
        }
    }

    internal static class Arrays
    {
        /// <summary>The number of rows of <paramref name="stride"/> values in a flat array.</summary>
        internal static uint Rows(Array values, int stride, string argument)
        {
            if (values == null) throw new ArgumentNullException(argument);
            if (values.Length % stride != 0)
                throw new ArgumentException(argument + " has " + values.Length + " values: expected a multiple of " + stride, argument);
            return (uint)(values.Length / stride);
        }
    }
}
