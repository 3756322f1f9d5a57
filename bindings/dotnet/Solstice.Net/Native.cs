// The C ABI (include/solstice.h) as P/Invoke declarations: structs field for field, one extern per
// function. Nothing here is public; the classes users work with wrap these calls.
//
// Conventions: handles are SafeHandle subclasses (the marshaller holds a reference for the call,
// so Dispose on another thread cannot free a handle in use); strings go in as NUL-terminated UTF-8
// byte arrays (Utf8.Encode) because netstandard2.0 has no UTF-8 string marshalling on every
// runtime; structs are blittable and passed by ref (pinned, not copied).
using System;
using System.Runtime.CompilerServices;
using System.Runtime.InteropServices;

namespace Solstice
{
    [StructLayout(LayoutKind.Sequential)]
    internal struct SolSensorOptions
    {
        public uint size;
        public uint seed;
        public double target_error;
        public double absolute_error_lux;
        public double time_budget_s;
        public uint max_diffuse_bounces;
        public uint min_samples;
        public uint max_samples;
        public byte use_portals;
        public byte reserved0, reserved1, reserved2;
        public uint engine; // since ABI 1.4: SOL_ENGINE_*
        public uint cache_validation_sensors; // since ABI 1.5
        public IntPtr cache; // const SolCache*, NULL: path tracing (not wrapped here yet)
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolView
    {
        public uint size;
        public uint kind;
        public double vp0, vp1, vp2;
        public double vd0, vd1, vd2;
        public double vu0, vu1, vu2;
        public double vh, vv, vs, vl, vo, va;
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolSessionOptions
    {
        public uint size;
        public uint width;
        public uint height;
        public uint seed;
        public uint max_diffuse_bounces;
        public uint max_frames;
        public uint stop_metric;
        public byte falsecolor_log;
        public byte use_portals;
        public byte render_paths;
        public byte reserved0;
        public double stop_target;
        public double falsecolor_min;
        public double falsecolor_max;
        public double min_weight;
        public IntPtr cache; // since ABI 1.6: const SolCache*, NULL = path tracing
        public uint engine; // since ABI 1.7: SOL_ENGINE_*
        public uint reserved_tail;
        public uint display_filter; // since ABI 1.8: 1 = on (the default), 0 = off
        public uint reserved_tail2;
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolFrameInfo
    {
        public uint size;
        public uint frames_rendered;
        public uint frames_total;
        public byte converged;
        public byte cache_state; // since ABI 1.6: SOL_CACHE_STATE_*
        public byte engine; // since ABI 1.7: SOL_ENGINE_CPU 0 or SOL_ENGINE_GPU 1
        public byte reserved1;
        public double elapsed_ms;
        public ulong scene_version;
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolRegion
    {
        public uint size;
        public uint kind;
        public IntPtr name; // const char*, copied by the library
        public uint x0, y0, x1, y1;
        public double direction0, direction1, direction2;
        public double half_angle_deg;
        public double surround_half_angle_deg;
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolRegionResult
    {
        public double tal;
        public double tal_std_error;
        public double contrast;
        public double contrast_std_error;
        public double crv, crv_std_error; // since ABI 1.3
        public double crd, crd_std_error;
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolGlare
    {
        public uint size;
        public uint frames;
        public uint n_sources;
        public uint n_regions;
        public double ev, ev_std_error;
        public double dgp, dgp_std_error;
        public double dgps, dgps_std_error;
        public double ugr, ugr_std_error;
        public IntPtr regions; // SolRegionResult*, the caller's pinned array
        public uint regions_capacity;
        public uint reserved;
        public uint region_result_size; // since ABI 1.3: output, the element size written
        public uint reserved2;
        public uint cached; // since ABI 1.6: the cache's stated error in cached frames
        public uint reserved3;
        public double ev_cache_bias, ev_cache_bias_std_error;
        public double dgp_cache_bias, dgp_cache_bias_std_error;
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolSky
    {
        public uint size;
        public uint kind;
        public double latitude;
        public double longitude;
        public double utc_offset_hours;
        public uint month;
        public uint day;
        public double hour;
        public double direct_normal_irradiance;
        public double diffuse_horizontal_irradiance;
        public double zenith_radiance;
        public double ground_reflectance;
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolAnnualOptions
    {
        public uint size;
        public uint mf;
        public uint samples;
        public uint sun_rays;
        public uint seed;
        public uint max_diffuse_bounces;
        public uint ase_hours;
        public uint reserved;
        public double da_threshold;
        public double ase_threshold;
        public double udi_low;
        public double udi_high;
        public double sda_percent;
        public double ground_reflectance;
        public uint engine; // ABI 1.8
        public uint reserved2;
    }

    [StructLayout(LayoutKind.Sequential)]
    internal struct SolAnnualMetrics
    {
        public uint size;
        public uint occupied_hours;
        public double sda;
        public double ase;
        public double da_mean;
        public double cda_mean;
        public double udi_low;
        public double udi_mid;
        public double udi_up;
    }

    /// <summary><c>void (*)(double fraction, void *user)</c>, called on the calling thread.</summary>
    [UnmanagedFunctionPointer(CallingConvention.Cdecl)]
    internal delegate void SolProgressFn(double fraction, IntPtr user);

    internal static class Native
    {
        // "solstice" → libsolstice.so / solstice.dll / libsolstice.dylib by the runtime's rules;
        // NativeLibraryLoader points it at SOLSTICE_LIB or the copy beside this assembly first.
        internal const string Lib = "solstice";
        private const CallingConvention C = CallingConvention.Cdecl;

        /// <summary>The struct sizes of solstice.h (ABI 1.8: SolRegionResult and SolGlare grew in
        /// 1.3 from 32 and 96 bytes, SolSensorOptions in 1.4-1.5 from 48 to 64, SolSessionOptions
        /// in 1.6 from 64 to 72, in 1.7 to 80 and in 1.8 to 88, SolGlare in 1.6 to 144,
        /// SolAnnualOptions in 1.8 from 80 to 88); a mismatch means this file is wrong.</summary>
        internal static readonly Type[] V1Structs =
        {
            typeof(SolSensorOptions), typeof(SolView), typeof(SolSessionOptions), typeof(SolFrameInfo),
            typeof(SolRegion), typeof(SolRegionResult), typeof(SolGlare), typeof(SolSky),
            typeof(SolAnnualOptions), typeof(SolAnnualMetrics),
        };
        internal static readonly int[] V1Sizes = { 64, 128, 88, 32, 72, 64, 144, 80, 88, 64 };

        // Mono resolves a P/Invoke when it JIT-compiles (or inlines) a method that calls it, and
        // remembers a failure. So the imports are called only through these non-inlined
        // forwarders, which are compiled at their first call: after Library.Ensure has bound
        // "solstice" to SOLSTICE_LIB (a dllmap entry) - also when a host's method that calls a
        // small Solstice.Net method was compiled before that.
        [MethodImpl(MethodImplOptions.NoInlining)] internal static uint sol_abi_version() { return Imports.sol_abi_version(); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static IntPtr sol_version() { return Imports.sol_version(); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static UIntPtr sol_last_error(byte[] buf, UIntPtr len) { return Imports.sol_last_error(buf, len); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static IntPtr sol_status_name(int status) { return Imports.sol_status_name(status); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_scene_new(out SceneHandle scene) { return Imports.sol_scene_new(out scene); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_scene_free(IntPtr scene) { Imports.sol_scene_free(scene); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_scene_load(SceneHandle scene, byte[] path) { return Imports.sol_scene_load(scene, path); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_scene_load_layer(SceneHandle scene, byte[] path, uint layer) { return Imports.sol_scene_load_layer(scene, path, layer); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_material_define(SceneHandle scene, byte[] radText, out uint id) { return Imports.sol_material_define(scene, radText, out id); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_material_find(SceneHandle scene, byte[] name, out uint id) { return Imports.sol_material_find(scene, name, out id); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_mesh_add(SceneHandle scene, double[] xyz, uint nVertices, uint[] indices, uint nTriangles, uint material, uint layer, out uint meshId) { return Imports.sol_mesh_add(scene, xyz, nVertices, indices, nTriangles, material, layer, out meshId); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_mesh_replace(SceneHandle scene, uint mesh, double[] xyz, uint nVertices, uint[] indices, uint nTriangles) { return Imports.sol_mesh_replace(scene, mesh, xyz, nVertices, indices, nTriangles); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_mesh_set_transform(SceneHandle scene, uint mesh, double[] matrix) { return Imports.sol_mesh_set_transform(scene, mesh, matrix); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_mesh_set_material(SceneHandle scene, uint mesh, uint material) { return Imports.sol_mesh_set_material(scene, mesh, material); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_mesh_remove(SceneHandle scene, uint mesh) { return Imports.sol_mesh_remove(scene, mesh); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_layer_set_visible(SceneHandle scene, uint layer, byte visible) { return Imports.sol_layer_set_visible(scene, layer, visible); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_scene_version(SceneHandle scene, out ulong version) { return Imports.sol_scene_version(scene, out version); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_sensor_options_default(ref SolSensorOptions o) { Imports.sol_sensor_options_default(ref o); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_sensor_options_init(ref SolSensorOptions o, UIntPtr size) { return Imports.sol_sensor_options_init(ref o, size); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_sensors_compute(SceneHandle scene, double[] rays, UIntPtr nSensors, ref SolSensorOptions options, double[] luxOut, double[] stdErrorOut) { return Imports.sol_sensors_compute(scene, rays, nSensors, ref options, luxOut, stdErrorOut); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_rays_luminance(SceneHandle scene, double[] rays, UIntPtr nRays, ref SolSensorOptions options, double[] cdOut, double[] stdErrorOut) { return Imports.sol_rays_luminance(scene, rays, nRays, ref options, cdOut, stdErrorOut); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_weather_load(byte[] path, out WeatherHandle weather) { return Imports.sol_weather_load(path, out weather); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_weather_free(IntPtr weather) { Imports.sol_weather_free(weather); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_annual_options_default(ref SolAnnualOptions o) { Imports.sol_annual_options_default(ref o); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_annual_daylight_coefficients(SceneHandle scene, double[] rays, UIntPtr nSensors, ref SolAnnualOptions options, SolProgressFn progress, IntPtr user, IntPtr cancel, out MatrixHandle result) { return Imports.sol_annual_daylight_coefficients(scene, rays, nSensors, ref options, progress, user, cancel, out result); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_annual_metrics(SceneHandle scene, double[] rays, UIntPtr nSensors, WeatherHandle weather, ref SolAnnualOptions options, SolProgressFn progress, IntPtr user, IntPtr cancel, ref SolAnnualMetrics metrics, double[] sensorDa, uint[] sensorAseHours, IntPtr hourly) { return Imports.sol_annual_metrics(scene, rays, nSensors, weather, ref options, progress, user, cancel, ref metrics, sensorDa, sensorAseHours, hourly); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_matrix_load(byte[] path, out MatrixHandle matrix) { return Imports.sol_matrix_load(path, out matrix); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_matrix_shape(MatrixHandle matrix, out UIntPtr rows, out UIntPtr cols, out UIntPtr ncomp) { return Imports.sol_matrix_shape(matrix, out rows, out cols, out ncomp); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_matrix_read(MatrixHandle matrix, float[] buf, UIntPtr len) { return Imports.sol_matrix_read(matrix, buf, len); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_matrix_save(MatrixHandle matrix, byte[] path, uint format) { return Imports.sol_matrix_save(matrix, path, format); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_matrix_free(IntPtr matrix) { Imports.sol_matrix_free(matrix); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_glass_transmissivity(double transmittance, out double result) { return Imports.sol_glass_transmissivity(transmittance, out result); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_view_default(ref SolView v) { Imports.sol_view_default(ref v); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_view_parse(byte[] options, ref SolView v) { return Imports.sol_view_parse(options, ref v); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_session_options_default(ref SolSessionOptions o) { Imports.sol_session_options_default(ref o); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_options_init(ref SolSessionOptions o, UIntPtr size) { return Imports.sol_session_options_init(ref o, size); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_new(SceneHandle scene, ref SolView view, ref SolSessionOptions options, out SessionHandle session) { return Imports.sol_session_new(scene, ref view, ref options, out session); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_session_free(IntPtr session) { Imports.sol_session_free(session); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_set_view(SessionHandle s, ref SolView view) { return Imports.sol_session_set_view(s, ref view); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_size(SessionHandle s, out uint width, out uint height) { return Imports.sol_session_size(s, out width, out height); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_step(SessionHandle s, double budgetMs, ref SolFrameInfo info) { return Imports.sol_session_step(s, budgetMs, ref info); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_info(SessionHandle s, ref SolFrameInfo info) { return Imports.sol_session_info(s, ref info); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_start(SessionHandle s) { return Imports.sol_session_start(s); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_stop(SessionHandle s) { return Imports.sol_session_stop(s); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_read_rgba8(SessionHandle s, uint mode, byte[] buf, UIntPtr len) { return Imports.sol_session_read_rgba8(s, mode, buf, len); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_read_radiance(SessionHandle s, float[] rgb, UIntPtr len) { return Imports.sol_session_read_radiance(s, rgb, len); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_add_region(SessionHandle s, ref SolRegion region, out uint index) { return Imports.sol_session_add_region(s, ref region, out index); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_glare(SessionHandle s, ref SolGlare glare) { return Imports.sol_session_glare(s, ref glare); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_session_save_hdr(SessionHandle s, byte[] path) { return Imports.sol_session_save_hdr(s, path); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static void sol_sky_default(ref SolSky sky) { Imports.sol_sky_default(ref sky); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_sky_set(SceneHandle scene, ref SolSky sky) { return Imports.sol_sky_set(scene, ref sky); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_sky_rad(ref SolSky sky, byte[] buf, UIntPtr len, out UIntPtr needed) { return Imports.sol_sky_rad(ref sky, buf, len, out needed); }
        [MethodImpl(MethodImplOptions.NoInlining)] internal static int sol_weather_sky(WeatherHandle weather, uint hour, ref SolSky sky) { return Imports.sol_weather_sky(weather, hour, ref sky); }

        private static class Imports
        {
            [DllImport(Lib, CallingConvention = C)] internal static extern uint sol_abi_version();
            [DllImport(Lib, CallingConvention = C)] internal static extern IntPtr sol_version();
            [DllImport(Lib, CallingConvention = C)] internal static extern UIntPtr sol_last_error(byte[] buf, UIntPtr len);
            [DllImport(Lib, CallingConvention = C)] internal static extern IntPtr sol_status_name(int status);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_scene_new(out SceneHandle scene);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_scene_free(IntPtr scene);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_scene_load(SceneHandle scene, byte[] path);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_scene_load_layer(SceneHandle scene, byte[] path, uint layer);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_material_define(SceneHandle scene, byte[] radText, out uint id);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_material_find(SceneHandle scene, byte[] name, out uint id);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_mesh_add(SceneHandle scene, double[] xyz, uint nVertices, uint[] indices, uint nTriangles, uint material, uint layer, out uint meshId);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_mesh_replace(SceneHandle scene, uint mesh, double[] xyz, uint nVertices, uint[] indices, uint nTriangles);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_mesh_set_transform(SceneHandle scene, uint mesh, double[] matrix);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_mesh_set_material(SceneHandle scene, uint mesh, uint material);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_mesh_remove(SceneHandle scene, uint mesh);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_layer_set_visible(SceneHandle scene, uint layer, byte visible);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_scene_version(SceneHandle scene, out ulong version);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_sensor_options_default(ref SolSensorOptions o);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_sensor_options_init(ref SolSensorOptions o, UIntPtr size);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_sensors_compute(SceneHandle scene, double[] rays, UIntPtr nSensors, ref SolSensorOptions options, double[] luxOut, double[] stdErrorOut);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_rays_luminance(SceneHandle scene, double[] rays, UIntPtr nRays, ref SolSensorOptions options, double[] cdOut, double[] stdErrorOut);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_weather_load(byte[] path, out WeatherHandle weather);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_weather_free(IntPtr weather);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_annual_options_default(ref SolAnnualOptions o);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_annual_daylight_coefficients(SceneHandle scene, double[] rays, UIntPtr nSensors, ref SolAnnualOptions options, SolProgressFn progress, IntPtr user, IntPtr cancel, out MatrixHandle result);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_annual_metrics(SceneHandle scene, double[] rays, UIntPtr nSensors, WeatherHandle weather, ref SolAnnualOptions options, SolProgressFn progress, IntPtr user, IntPtr cancel, ref SolAnnualMetrics metrics, double[] sensorDa, uint[] sensorAseHours, IntPtr hourly);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_matrix_load(byte[] path, out MatrixHandle matrix);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_matrix_shape(MatrixHandle matrix, out UIntPtr rows, out UIntPtr cols, out UIntPtr ncomp);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_matrix_read(MatrixHandle matrix, float[] buf, UIntPtr len);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_matrix_save(MatrixHandle matrix, byte[] path, uint format);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_matrix_free(IntPtr matrix);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_glass_transmissivity(double transmittance, out double result);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_view_default(ref SolView v);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_view_parse(byte[] options, ref SolView v);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_session_options_default(ref SolSessionOptions o);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_options_init(ref SolSessionOptions o, UIntPtr size);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_new(SceneHandle scene, ref SolView view, ref SolSessionOptions options, out SessionHandle session);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_session_free(IntPtr session);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_set_view(SessionHandle s, ref SolView view);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_size(SessionHandle s, out uint width, out uint height);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_step(SessionHandle s, double budgetMs, ref SolFrameInfo info);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_info(SessionHandle s, ref SolFrameInfo info);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_start(SessionHandle s);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_stop(SessionHandle s);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_read_rgba8(SessionHandle s, uint mode, byte[] buf, UIntPtr len);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_read_radiance(SessionHandle s, float[] rgb, UIntPtr len);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_add_region(SessionHandle s, ref SolRegion region, out uint index);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_glare(SessionHandle s, ref SolGlare glare);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_session_save_hdr(SessionHandle s, byte[] path);
            [DllImport(Lib, CallingConvention = C)] internal static extern void sol_sky_default(ref SolSky sky);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_sky_set(SceneHandle scene, ref SolSky sky);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_sky_rad(ref SolSky sky, byte[] buf, UIntPtr len, out UIntPtr needed);
            [DllImport(Lib, CallingConvention = C)] internal static extern int sol_weather_sky(WeatherHandle weather, uint hour, ref SolSky sky);
        }
    }
}
