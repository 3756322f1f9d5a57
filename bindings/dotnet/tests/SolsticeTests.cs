// Tests of Solstice.Net under mono against the built libsolstice.
// Usage: mono SolsticeTests.exe --repo REPO --sensor-case SENSOR_CASE_EXE --fake-abi FAKE_LIB [--cli SOLSTICE]
// Prints "ok: name" / "FAILED: name: why" per test and "dotnet: N passed, M failed" last.
using System;
using System.Collections.Generic;
using System.Diagnostics;
using System.Globalization;
using System.IO;
using System.Linq;
using System.Runtime.CompilerServices;
using System.Text.RegularExpressions;
using System.Threading;

namespace Solstice.Tests
{
    internal static class Program
    {
        private static string repo, sensorCaseExe, fakeAbi, cli, tmp;
        private static string Office { get { return Path.Combine(repo, "samples", "office"); } }
        private static string Epw { get { return Path.Combine(Office, "weather", "USA_NC_Greensboro.723170_TMY3.epw"); } }

        private static int Main(string[] args)
        {
            // Child mode: load the library named by SOLSTICE_LIB and report what happened.
            if (args.Length == 1 && args[0] == "--load-child") return LoadChild();

            for (int i = 0; i + 1 < args.Length; i += 2)
            {
                switch (args[i])
                {
                    case "--repo": repo = args[i + 1]; break;
                    case "--sensor-case": sensorCaseExe = args[i + 1]; break;
                    case "--fake-abi": fakeAbi = args[i + 1]; break;
                    case "--cli": cli = args[i + 1]; break;
                    default: Console.Error.WriteLine("unknown argument " + args[i]); return 2;
                }
            }
            Console.WriteLine("Solstice.Net on " + Library.Version + ", ABI " + (Library.AbiVersion >> 16) + "."
                + (Library.AbiVersion & 0xFFFF) + ", library " + (Library.Path ?? "(search path)"));
            tmp = Path.Combine(Path.GetTempPath(), "solstice-dotnet-" + Process.GetCurrentProcess().Id);
            Directory.CreateDirectory(tmp);
            try { return RunAll(); }
            finally { try { Directory.Delete(tmp, true); } catch (IOException) { } catch (UnauthorizedAccessException) { } }
        }

        private static int RunAll()
        {
            var r = new Runner();
            r.Run("library_and_abi", LibraryAndAbi);
            r.Run("scene_from_meshes", SceneFromMeshes);
            r.Run("sky", SkyTest);
            r.Run("sensors_equal_c", SensorsEqualC);
            r.Run("session_glare_regions", SessionGlareRegions);
            r.Run("display_filter_switches", DisplayFilterSwitches);
            r.Run("edit_while_background_session_runs", EditWhileRunning);
            r.Run("annual_progress_hourly", AnnualProgressHourly);
            r.Run("annual_cancel", AnnualCancel);
            r.Run("misuse_disposed", MisuseDisposed);
            r.Run("misuse_bad_input", MisuseBadInput);
            r.Run("misuse_small_buffers", MisuseSmallBuffers);
            r.Run("safehandle_finaliser", FinaliserPath);
            r.Run("abi_mismatch_and_missing_library", AbiMismatch);
            Console.WriteLine("dotnet: " + r.Passed + " passed, " + r.Failed + " failed");
            return r.Failed == 0 ? 0 : 1;
        }

        // -- library -------------------------------------------------------------------------------

        private static void LibraryAndAbi()
        {
            Assert.Equal(1u, Library.AbiVersion >> 16, "ABI major");
            Assert.True((Library.AbiVersion & 0xFFFF) >= 2, "ABI minor " + (Library.AbiVersion & 0xFFFF) + " lacks 1.2 functions");
            Assert.True(Library.Version.StartsWith("solstice ", StringComparison.Ordinal), "version '" + Library.Version + "'");
            Assert.Equal("SOL_STATUS_BUFFER_TOO_SMALL", Library.StatusName(Status.BufferTooSmall), "status name");
            Assert.Equal("libsolstice.so", Library.PlatformFileName(), "platform file name");
            // run_tests.sh sets SOLSTICE_LIB: the override (a Mono dllmap entry) picked that file.
            string env = Environment.GetEnvironmentVariable("SOLSTICE_LIB");
            if (!string.IsNullOrEmpty(env)) Assert.Equal(Path.GetFullPath(env), Library.Path, "Library.Path");
            Assert.Near(0.958, Materials.GlassTransmissivity(0.88), 0.0005, "glass transmissivity of a 0.88 pane");
        }

        // -- scene ---------------------------------------------------------------------------------

        private static void SceneFromMeshes()
        {
            using (var scene = new Scene())
            {
                ulong v0 = scene.Version;
                uint[] ids = BoxRoom.Build(scene);
                Assert.Equal(4, ids.Length, "meshes");
                Assert.True(ids.Distinct().Count() == 4, "mesh ids not distinct: " + string.Join(",", ids));
                Assert.True(scene.Version > v0, "version not bumped by AddMesh");
                Assert.Equal(scene.DefineMaterial("void plastic probe 0 0 5 0.5 0.5 0.5 0 0"), scene.FindMaterial("probe"), "FindMaterial");
                scene.SetSky(BoxRoom.SummerSky());
                double[] rays = { 2.0, 2.5, 0.8, 0, 0, 1 };
                var o = new SensorOptions { Seed = 5, TargetError = 0.05, MaxSamples = 2048 };
                Assert.Equal(Engine.Cpu, o.Engine, "default engine");
                double lit = scene.Sensors(rays, o).Lux[0];
                // Auto without a hardware GPU (lavapipe is never picked by auto) is the CPU engine, same seed, same number.
                Assert.Equal(lit, scene.Sensors(rays, new SensorOptions { Seed = 5, TargetError = 0.05, MaxSamples = 2048, Engine = Engine.Auto }).Lux[0], "auto engine");
                Assert.True(lit > 50 && lit < 20000, "desk in the box room: " + lit + " lux");

                // Each edit bumps the version and changes what the sensor sees.
                ulong v = scene.Version;
                uint black = scene.DefineMaterial("void plastic black 0 0 5 0 0 0 0 0");
                scene.SetMaterial(ids[2], black); // the pane turns opaque black: no daylight enters
                Assert.True(scene.Version > v, "SetMaterial did not bump the version");
                double dark = scene.Sensors(rays, o).Lux[0];
                Assert.True(dark < 1e-6 * lit + 1e-9, "opaque pane still gives " + dark + " lux");
                scene.RemoveMesh(ids[2]); // an open window now
                double open = scene.Sensors(rays, o).Lux[0];
                Assert.True(open > lit, "open window " + open + " ≤ glazed " + lit);
                Assert.Fails(Status.InvalidArgument, "mesh", () => scene.RemoveMesh(ids[2]), "removing twice");

                // ReplaceMesh and SetTransform keep the id; a translated floor is still a floor.
                var floor = BoxRoom.Meshes()[1];
                scene.ReplaceMesh(ids[1], floor.Xyz.ToArray(), floor.Indices.ToArray());
                scene.SetTransform(ids[1], new double[] { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.01, 0, 0, 0, 1 });
                v = scene.Version;
                scene.SetLayerVisible(1, false);
                Assert.True(scene.Version > v, "hiding layer 1 did not bump the version");
                v = scene.Version;
                scene.SetLayerVisible(0, true); // already visible: no edit
                Assert.Equal(v, scene.Version, "showing a visible layer");

                // Load puts a file's geometry on a layer (the office's materials and walls).
                using (var office = new Scene())
                {
                    office.Load(Path.Combine(Office, "materials.rad"));
                    office.Load(Path.Combine(Office, "office.rad"), 2);
                    office.FindMaterial("glazing"); // defined by the file: found, no exception
                    // Luminance along a ray: a uniform sky of 10 W/sr/m² reads 1790 cd/m² outside.
                    office.SetSky(new Sky(SkyKind.Uniform) { ZenithRadiance = 10 });
                    var up = office.Luminance(new double[] { 1.8, -5, 1, 0, 0, 1 }, new SensorOptions { Seed = 3 });
                    Assert.True(Math.Abs(up.Cd[0] - 1790) < 1.8 && up.StdError[0] >= 0, "sky luminance " + up.Cd[0] + " cd/m²");
                    ulong before = office.Version;
                    office.SetLayerVisible(2, false);
                    Assert.True(office.Version > before, "hiding the loaded layer did not bump the version");
                }
            }
        }

        private static void SkyTest()
        {
            var defaults = new Sky();
            Assert.Equal(SkyKind.CieClearSun, defaults.Kind, "default kind");
            Assert.Equal(3u, defaults.Month, "default month (21 March)");
            Assert.Near(-71.06, defaults.Longitude, 0.5, "default longitude (Boston, degrees east)");

            var sky = BoxRoom.SummerSky();
            string rad = sky.RadText();
            Assert.Contains(rad, "skyfunc", "Perez sky text");
            Assert.Contains(rad, "source", "sun in the sky text");

            // SetSky(sky) and loading its RadText give the same sensor values.
            double[] rays = { 2.0, 2.5, 0.8, 0, 0, 1, 2.0, 1.0, 0.8, 0, -1, 0 };
            var o = new SensorOptions { Seed = 3, TargetError = 0.05, MaxSamples = 2048 };
            string skyFile = Path.Combine(tmp, "sky.rad");
            File.WriteAllText(skyFile, rad);
            using (var a = new Scene())
            using (var b = new Scene())
            {
                BoxRoom.Build(a);
                BoxRoom.Build(b);
                a.SetSky(sky);
                b.Load(skyFile);
                var la = a.Sensors(rays, o);
                var lb = b.Sensors(rays, o);
                for (int i = 0; i < 2; i++)
                {
                    Assert.True(la.Lux[i] > 0, "sensor " + i + ": " + la.Lux[i]);
                    Assert.Near(la.Lux[i], lb.Lux[i], 3 * (la.StdError[i] + lb.StdError[i]) + 1e-9, "SetSky vs RadText, sensor " + i);
                }
                // An overcast sky scales with its diffuse irradiance: twice the DHI, twice the lux.
                a.SetSky(new Sky(SkyKind.CieOvercast) { DiffuseHorizontalIrradiance = 100, Month = 6, Day = 21, Hour = 12.5 });
                var dim = a.Sensors(rays, o);
                a.SetSky(new Sky(SkyKind.CieOvercast) { DiffuseHorizontalIrradiance = 200, Month = 6, Day = 21, Hour = 12.5 });
                var bright = a.Sensors(rays, o);
                for (int i = 0; i < 2; i++)
                    Assert.Near(2 * dim.Lux[i], bright.Lux[i], 3 * (2 * dim.StdError[i] + bright.StdError[i]), "overcast DHI 200 vs 100, sensor " + i);
            }

            using (var w = Weather.Load(Epw))
            {
                Sky noon = Sky.FromWeather(w, 171 * 24 + 13); // 21 June (day 172), the hour ending 13:00
                Assert.Equal(SkyKind.Perez, noon.Kind, "weather sky kind");
                Assert.Equal(6u, noon.Month, "weather sky month");
                Assert.Equal(21u, noon.Day, "weather sky day");
                Assert.Near(12.5, noon.Hour, 1e-9, "mid-hour");
                Assert.Near(36.1, noon.Latitude, 0.1, "Greensboro latitude");
                Assert.True(noon.Longitude < -79 && noon.Longitude > -81, "Greensboro longitude " + noon.Longitude);
                Assert.Near(-5, noon.UtcOffsetHours, 1e-9, "time zone");
                Assert.True(noon.DirectNormalIrradiance >= 0 && noon.DiffuseHorizontalIrradiance > 0, "irradiances");
                Assert.Contains(noon.RadText(), "skyfunc", "weather sky text");
                Assert.Fails(Status.InvalidArgument, "9000", () => w.Sky(9000), "hour out of range");
            }
        }

        // -- sensors: the same call through C ------------------------------------------------------

        private static void SensorsEqualC()
        {
            Assert.True(sensorCaseExe != null && File.Exists(sensorCaseExe), "no --sensor-case program");
            Sky sky = BoxRoom.SummerSky();
            SensorOptions o = BoxRoom.Options();
            double[] rays = BoxRoom.Sensors();
            SensorResult mine;
            using (var scene = new Scene())
            {
                BoxRoom.Build(scene);
                scene.SetSky(sky);
                mine = scene.Sensors(rays, o);
            }
            string casePath = Path.Combine(tmp, "sensors.case");
            BoxRoom.WriteCase(casePath, sky, o, rays);
            string output = RunProcess(sensorCaseExe, "\"" + casePath + "\"", null);
            var lines = output.Split('\n').Where(l => l.StartsWith("sensor ", StringComparison.Ordinal)).ToArray();
            Assert.Equal(rays.Length / 6, lines.Length, "sensor lines from C:\n" + output);
            for (int i = 0; i < lines.Length; i++)
            {
                string[] f = lines[i].Split(' ');
                double luxC = double.Parse(f[2], CultureInfo.InvariantCulture);
                double seC = double.Parse(f[3], CultureInfo.InvariantCulture);
                string luxNet = mine.Lux[i].ToString("G17", CultureInfo.InvariantCulture);
                Assert.True(mine.Lux[i] > 0, "sensor " + i + " dark: " + luxNet);
                Assert.True(luxC == mine.Lux[i], "sensor " + i + " lux: C " + f[2] + ", .NET " + luxNet);
                Assert.True(seC == mine.StdError[i], "sensor " + i + " std error: C " + f[3] + ", .NET "
                    + mine.StdError[i].ToString("G17", CultureInfo.InvariantCulture));
                Console.WriteLine("  sensor " + i + ": " + luxNet + " lux ± " + mine.StdError[i].ToString("G4", CultureInfo.InvariantCulture) + " (C: " + f[2] + ")");
            }
        }

        // -- sessions ------------------------------------------------------------------------------

        private static Scene OfficeScene(string sky)
        {
            var scene = new Scene();
            scene.Load(Path.Combine(Office, "materials.rad"));
            scene.Load(Path.Combine(Office, "office.rad"));
            scene.Load(Path.Combine(Office, sky));
            return scene;
        }

        private static void SessionGlareRegions()
        {
            // Overcast: with the clear sky's sun in the fisheye view DGP saturates at 1 (error 0).
            using (var scene = OfficeScene("sky_overcast.rad"))
            {
                View view = View.Parse(File.ReadAllText(Path.Combine(Office, "views", "fisheye.vf")));
                Assert.Equal(ViewKind.Angular, view.Kind, "fisheye view kind");
                Assert.Near(180, view.Vh, 1e-12, "vh");
                View back = View.Parse(view.ToString());
                Assert.Equal(view.ToString(), back.ToString(), "View.ToString round trip");

                var options = new SessionOptions { Width = 64, Height = 64, Seed = 2, MaxFrames = 5 };
                using (var session = new Session(scene, view, options))
                {
                    Assert.Equal(64, session.Width, "width");
                    Assert.Equal(64, session.Height, "height");
                    uint window = session.AddRegion(Region.Cone(new double[] { 0, -1, 0 }, 25, 0, "window"));
                    uint desk = session.AddRegion(Region.Rect(16, 40, 48, 64, "lower band"));
                    Assert.Equal(0u, window, "first region index");
                    Assert.Equal(1u, desk, "second region index");
                    var first = session.Step(0);
                    Assert.Equal(1u, first.FramesTotal, "frame 0 first");
                    FrameInfo info = first;
                    while (!info.Converged) info = session.Step(1e6);
                    Assert.Equal(5u, session.Info.FramesTotal, "MaxFrames");
                    Assert.Equal(scene.Version, session.Info.SceneVersion, "image of the current version");

                    GlareResult g = session.Glare();
                    Assert.Equal(5u, g.Frames, "glare frames");
                    Assert.True(g.Ev > 100 && g.Ev < 1e5, "Ev " + g.Ev);
                    Assert.True(g.EvStdError > 0 && g.EvStdError < 0.5 * g.Ev, "Ev std error " + g.EvStdError);
                    Assert.True(g.Dgp > 0 && g.Dgp <= 1, "DGP " + g.Dgp);
                    Assert.True(g.DgpStdError > 0 && g.DgpStdError < 0.5, "DGP std error " + g.DgpStdError);
                    Assert.Near(6.22e-5 * g.Ev + 0.184, g.Dgps, 1e-9, "DGPs from Ev");
                    Assert.Finite(g.Ugr, "UGR");
                    Assert.Equal(2, g.Regions.Length, "regions");
                    Assert.Equal("window", g.Regions[0].Name, "region name");
                    Assert.True(g.Regions[0].Tal > 0 && g.Regions[0].TalStdError > 0, "window TAL " + g.Regions[0].Tal + " ± " + g.Regions[0].TalStdError);
                    Assert.Finite(g.Regions[1].Tal, "lower band TAL");
                    Assert.True(g.Regions[0].Tal > g.Regions[1].Tal, "window (" + g.Regions[0].Tal + ") not brighter than the lower band (" + g.Regions[1].Tal + ")");
                    Assert.Finite(g.Regions[0].Contrast, "window contrast");
                    Assert.True(Math.Abs(g.Regions[0].Crd * g.Regions[0].Contrast - 1) < 1e-9 && g.Regions[0].Crv >= 1, "CRd " + g.Regions[0].Crd + ", CRv " + g.Regions[0].Crv);
                    Console.WriteLine("  fisheye 64²: DGP " + g.Dgp.ToString("F3") + " ± " + g.DgpStdError.ToString("F3")
                        + ", Ev " + g.Ev.ToString("F0") + " ± " + g.EvStdError.ToString("F0") + " lux, window TAL "
                        + g.Regions[0].Tal.ToString("F0") + " cd/m²");

                    byte[] tone = session.ReadRgba8(DisplayMode.ToneMap);
                    byte[] fc = session.ReadRgba8(DisplayMode.FalseColor);
                    Assert.Equal(64 * 64 * 4, tone.Length, "RGBA8 length");
                    Assert.True(tone.Where((b, i) => i % 4 == 3).All(b => b == 255), "alpha not 255");
                    Assert.True(!tone.SequenceEqual(fc), "tone map equals false colour");
                    float[] rad = session.ReadRadiance();
                    Assert.Equal(64 * 64 * 3, rad.Length, "radiance length");
                    Assert.True(rad.All(x => x >= 0 && !float.IsNaN(x)) && rad.Max() > 0, "radiance values");

                    string hdr = Path.Combine(tmp, "fisheye.hdr");
                    session.SaveHdr(hdr);
                    byte[] head = File.ReadAllBytes(hdr).Take(10).ToArray();
                    Assert.Equal("#?RADIANCE", System.Text.Encoding.ASCII.GetString(head), "HDR header");

                    // A new view restarts accumulation.
                    session.SetView(View.Parse("-vtv -vp 1.8 6 1.2 -vd 0 -1 0 -vh 60 -vv 60"));
                    Assert.Equal(1u, session.Step(0).FramesTotal, "after SetView");
                }
            }
        }

        /// <summary>ABI 1.8: SessionOptions.DisplayFilter (on by default) and ReadRgba8's
        /// unfiltered argument: a session with the filter off shows, byte for byte, what one
        /// unfiltered read of a filtered session shows; the next read is filtered again.</summary>
        private static void DisplayFilterSwitches()
        {
            using (var scene = OfficeScene("sky_clear.rad"))
            {
                View view = View.Parse(File.ReadAllText(Path.Combine(Office, "views", "sunlit.vf")));
                Assert.True(new SessionOptions().DisplayFilter, "the display filter is on by default");
                byte[] filtered, unfiltered, again, off;
                using (var session = new Session(scene, view, new SessionOptions { Width = 32, Height = 32, Seed = 5 }))
                {
                    for (int i = 0; i < 3; i++) session.Step(0);
                    filtered = session.ReadRgba8(DisplayMode.ToneMap);
                    unfiltered = session.ReadRgba8(DisplayMode.ToneMap, true);
                    again = session.ReadRgba8(DisplayMode.ToneMap);
                    var buffer = new byte[32 * 32 * 4];
                    session.ReadRgba8(DisplayMode.ToneMap, buffer, true);
                    Assert.True(buffer.SequenceEqual(unfiltered), "unfiltered read into a buffer");
                }
                using (var session = new Session(scene, view, new SessionOptions { Width = 32, Height = 32, Seed = 5, DisplayFilter = false }))
                {
                    for (int i = 0; i < 3; i++) session.Step(0);
                    off = session.ReadRgba8(DisplayMode.ToneMap);
                }
                Assert.True(!filtered.SequenceEqual(unfiltered), "after 2 full frames the filter changes the display");
                Assert.True(again.SequenceEqual(filtered), "the unfiltered read holds for one call only");
                Assert.True(off.SequenceEqual(unfiltered), "DisplayFilter = false shows the unfiltered display");
            }
        }

        private static void EditWhileRunning()
        {
            using (var scene = new Scene())
            {
                uint[] ids = BoxRoom.Build(scene);
                scene.SetSky(BoxRoom.SummerSky());
                var view = View.Parse("-vtv -vp 2 4.5 1.5 -vd 0 -1 -0.1 -vh 70 -vv 70");
                using (var session = new Session(scene, view, new SessionOptions { Width = 64, Height = 64, Seed = 4, Engine = Engine.Cpu }))
                {
                    Assert.True(session.Info.Engine == Engine.Cpu, "a CPU-engine session says so (ABI 1.7)");
                    session.Start();
                    try
                    {
                        WaitFor(() => session.Info.FramesTotal >= 2, 30, "first frames in the background");
                        ulong before = scene.Version;
                        // The shade moves up 0.3 m, then its layer is hidden, while frames render.
                        scene.SetTransform(ids[3], new double[] { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.3, 0, 0, 0, 1 });
                        scene.SetLayerVisible(1, false);
                        ulong target = scene.Version;
                        Assert.True(target >= before + 2, "two edits, version " + before + " → " + target);
                        WaitFor(() => session.Info.SceneVersion == target, 30, "a frame of scene version " + target);
                        FrameInfo info = session.Info;
                        Assert.Equal(target, info.SceneVersion, "Info.SceneVersion");
                        Assert.Equal(64 * 64 * 4, session.ReadRgba8(DisplayMode.ToneMap).Length, "image while running");
                        Assert.Finite(session.Glare().Ev, "Ev while running");
                        Assert.Fails(Status.InvalidArgument, "background", () => session.Step(0), "Step while running");
                    }
                    finally
                    {
                        session.Stop();
                    }
                    session.Stop(); // stopping a stopped session does nothing
                    var step = session.Step(0);
                    Assert.Equal(scene.Version, step.SceneVersion, "Step after Stop");
                }
            }
        }

        private static void WaitFor(Func<bool> condition, double seconds, string what)
        {
            var clock = Stopwatch.StartNew();
            while (!condition())
            {
                if (clock.Elapsed.TotalSeconds > seconds) throw new TestFailure("timed out after " + seconds + " s waiting for " + what);
                Thread.Sleep(20);
            }
        }

        // -- annual --------------------------------------------------------------------------------

        private const uint AnnualSamples = 256, AnnualSeed = 3;

        /// <summary>Every 10th point of the office grid (16 sensors from the window to the back).</summary>
        private static double[] OfficeGrid()
        {
            var values = new List<double>();
            string[] lines = File.ReadAllLines(Path.Combine(Office, "grid.pts")).Where(l => l.Trim().Length > 0).ToArray();
            for (int i = 0; i < lines.Length; i += 10)
                values.AddRange(lines[i].Split((char[])null, StringSplitOptions.RemoveEmptyEntries).Select(s => double.Parse(s, CultureInfo.InvariantCulture)));
            return values.ToArray();
        }

        private static void AnnualProgressHourly()
        {
            double[] grid = OfficeGrid();
            int n = grid.Length / 6;
            using (var scene = OfficeScene("sky_clear.rad"))
            using (var weather = Weather.Load(Epw))
            {
                var fractions = new List<double>();
                var o = new AnnualOptions { Samples = AnnualSamples, Seed = AnnualSeed };
                AnnualResult year = scene.Annual(grid, weather, o, f => { fractions.Add(f); return false; }, hourly: true);
                firstYear = year;
                Assert.True(fractions.Count >= 2, "progress called " + fractions.Count + " times");
                for (int i = 1; i < fractions.Count; i++)
                    Assert.True(fractions[i] >= fractions[i - 1], "progress decreased: " + fractions[i - 1] + " → " + fractions[i]);
                Assert.True(fractions.Any(f => f > 0 && f < 1), "no intermediate progress: " + string.Join(", ", fractions));
                Assert.Near(1.0, fractions.Last(), 1e-12, "last progress");

                Assert.Equal(3650u, year.OccupiedHours, "occupied hours");
                Assert.Equal(n, year.Da.Length, "DA per sensor");
                Assert.Equal(8760u, year.Hours, "hours");
                Assert.Equal(n * 8760, year.Hourly.Length, "hourly values");
                foreach (var v in new[] { year.Sda, year.Ase, year.DaMean, year.CdaMean, year.UdiLow, year.UdiMid, year.UdiUp })
                    Assert.True(v >= 0 && v <= 100, "percentage " + v);
                Assert.Near(100, year.UdiLow + year.UdiMid + year.UdiUp, 1e-6, "UDI bands sum");
                // DA per sensor from the hourly matrix (the library's own numbers, counted here).
                for (int s = 0; s < n; s++)
                {
                    int hits = 0;
                    for (int h = 0; h < 8760; h++)
                        if (h % 24 >= 8 && h % 24 < 18 && year.Hourly[s * 8760 + h] >= 300.0f) hits++;
                    Assert.Near(100.0 * hits / 3650, year.Da[s], 1e-9, "DA of sensor " + s + " from the hourly matrix");
                }
                Assert.True(year.Da.Take(3).Average() > year.Da.Skip(n - 3).Average(), "no fall-off from window to back");
                Console.WriteLine("  annual, " + n + " sensors: sDA " + year.Sda.ToString("F1") + " %, ASE " + year.Ase.ToString("F1")
                    + " %, mean DA " + year.DaMean.ToString("F1") + " %");

                // Same seed, same numbers as `solstice annual` on the same points.
                if (cli != null && File.Exists(cli))
                {
                    string pts = Path.Combine(tmp, "grid16.pts");
                    var text = new System.Text.StringBuilder();
                    for (int s = 0; s < n; s++)
                        text.Append(string.Join(" ", grid.Skip(6 * s).Take(6).Select(x => x.ToString("G17", CultureInfo.InvariantCulture)))).Append('\n');
                    File.WriteAllText(pts, text.ToString());
                    string outDir = Path.Combine(tmp, "annual");
                    RunProcess(cli, string.Format("annual \"{0}\" \"{1}\" --points \"{2}\" --weather \"{3}\" --out \"{4}\" --samples {5} --seed {6} --quiet",
                        Path.Combine(Office, "materials.rad"), Path.Combine(Office, "office.rad"), pts, Epw, outDir, AnnualSamples, AnnualSeed), null);
                    string json = File.ReadAllText(Path.Combine(outDir, "metrics.json"));
                    Assert.Near(JsonNumber(json, "sda"), year.Sda, 1e-9, "sDA vs solstice annual");
                    Assert.Near(JsonNumber(json, "ase"), year.Ase, 1e-9, "ASE vs solstice annual");
                    Assert.Near(JsonNumber(json, "da_mean"), year.DaMean, 1e-9, "mean DA vs solstice annual");
                }
                else Console.WriteLine("  (no solstice command line at " + cli + ": parity with `solstice annual` not checked)");
            }
        }

        private static AnnualResult firstYear; // annual_progress_hourly's result, for the rerun in annual_cancel

        private static double JsonNumber(string json, string key)
        {
            var m = Regex.Match(json, "\"" + key + "\"\\s*:\\s*([-+0-9.eE]+)");
            if (!m.Success) throw new TestFailure("metrics.json lacks " + key + ": " + json);
            return double.Parse(m.Groups[1].Value, CultureInfo.InvariantCulture);
        }

        private static void AnnualCancel()
        {
            double[] grid = OfficeGrid();
            using (var scene = OfficeScene("sky_clear.rad"))
            using (var weather = Weather.Load(Epw))
            {
                var o = new AnnualOptions { Samples = AnnualSamples, Seed = AnnualSeed };
                int calls = 0;
                var e = Assert.Fails(Status.Cancelled, "", () => scene.Annual(grid, weather, o, f => { calls++; return true; }), "cancel by returning true");
                Assert.True(calls >= 1, "progress never called");
                Assert.Equal("SOL_STATUS_CANCELLED", e.StatusName, "status name");

                // An exception in the callback cancels the run and comes back out of Annual.
                var thrown = Assert.Throws<InvalidOperationException>(
                    () => scene.Annual(grid, weather, o, f => { if (f > 0) throw new InvalidOperationException("host callback broke"); return false; }),
                    "exception in the callback");
                Assert.Equal("host callback broke", thrown.Message, "re-thrown exception");

                // A CancellationToken cancelled from another thread (the Grasshopper pattern).
                using (var cts = new CancellationTokenSource())
                {
                    Assert.Fails(Status.Cancelled, "", () => scene.Annual(grid, weather, o, f => { if (f > 0) cts.Cancel(); return false; }, false, cts.Token), "CancellationToken");
                }
                // The scene is still usable after cancelled runs.
                var year = scene.Annual(grid, weather, o);
                Assert.Equal(3650u, year.OccupiedHours, "a run after the cancelled ones");
                if (firstYear != null)
                {
                    // Same seed, same numbers: cancelled runs leave nothing behind.
                    Assert.Equal(firstYear.Sda, year.Sda, "sDA of the rerun");
                    Assert.True(firstYear.Da.SequenceEqual(year.Da), "DA of the rerun differs");
                    Assert.True(firstYear.AseHours.SequenceEqual(year.AseHours), "ASE hours of the rerun differ");
                }

                // Daylight coefficients: sensors × (145 + 1 ground) patches × 3.
                using (Matrix dc = scene.DaylightCoefficients(grid.Take(12).ToArray(), o))
                {
                    Assert.Equal(2L, dc.Rows, "DC rows");
                    Assert.Equal(146L, dc.Columns, "DC patches");
                    Assert.Equal(3L, dc.Components, "DC components");
                    float[] values = dc.Read();
                    Assert.True(values.All(x => x >= 0) && values.Max() > 0, "DC values");
                    string path = Path.Combine(tmp, "dc.mtx");
                    dc.Save(path, MatrixFormat.Float);
                    using (var back = Matrix.Load(path))
                        Assert.True(back.Read().SequenceEqual(values), "matrix file round trip");
                }
            }
        }

        // -- misuse --------------------------------------------------------------------------------

        private static void MisuseDisposed()
        {
            var scene = new Scene();
            BoxRoom.Build(scene);
            var session = new Session(scene, new View(), new SessionOptions { Width = 16, Height = 16 });
            var weather = Weather.Load(Epw);
            scene.Dispose();
            scene.Dispose(); // twice: a no-op, never a double free
            Assert.True(scene.IsDisposed, "IsDisposed");
            var e = Assert.Throws<ObjectDisposedException>(() => scene.AddMesh(new double[9], new uint[] { 0, 1, 2 }, 0), "Scene.AddMesh after Dispose");
            Assert.Contains(e.Message, "Scene.AddMesh", "disposed message");
            Assert.Throws<ObjectDisposedException>(() => { var v = scene.Version; }, "Scene.Version after Dispose");
            Assert.Throws<ObjectDisposedException>(() => scene.Sensors(new double[] { 0, 0, 0, 0, 0, 1 }), "Scene.Sensors after Dispose");
            Assert.Throws<ObjectDisposedException>(() => new Session(scene, new View(), null), "new Session of a disposed scene");
            // The session keeps the scene's contents: it still renders.
            Assert.Equal(1u, session.Step(0).FramesTotal, "session of a disposed scene");
            session.Dispose();
            session.Dispose();
            Assert.Throws<ObjectDisposedException>(() => session.Step(0), "Session.Step after Dispose");
            Assert.Throws<ObjectDisposedException>(() => session.Glare(), "Session.Glare after Dispose");
            Assert.Throws<ObjectDisposedException>(() => { var i = session.Info; }, "Session.Info after Dispose");
            weather.Dispose();
            Assert.Throws<ObjectDisposedException>(() => Sky.FromWeather(weather, 12), "Sky.FromWeather after Dispose");
        }

        private static void MisuseBadInput()
        {
            using (var scene = new Scene())
            {
                uint m = scene.DefineMaterial("void plastic grey 0 0 5 0.5 0.5 0.5 0 0");
                double[] tri = { 0, 0, 0, 1, 0, 0, 0, 1, 0 };
                var nan = (double[])tri.Clone();
                nan[4] = double.NaN;
                Assert.Fails(Status.InvalidArgument, "vertex 1 coordinate y is NaN", () => scene.AddMesh(nan, new uint[] { 0, 1, 2 }, m), "NaN vertex");
                var bad = Assert.Fails(Status.InvalidArgument, "triangle 0 index 3", () => scene.AddMesh(tri, new uint[] { 0, 1, 3 }, m), "index out of range");
                Console.WriteLine("  " + bad.Message);
                Assert.Fails(Status.InvalidArgument, "material", () => scene.AddMesh(tri, new uint[] { 0, 1, 2 }, 999), "unknown material id");
                Assert.Fails(Status.InvalidArgument, "nosuch", () => scene.FindMaterial("nosuch"), "unknown material name");
                Assert.Fails(Status.ParseError, "", () => scene.DefineMaterial("void plastic broken 0 0 2 0.5"), "bad material text");
                Assert.Throws<ArgumentException>(() => scene.AddMesh(new double[8], new uint[] { 0, 1, 2 }, m), "xyz not a multiple of 3");
                Assert.Throws<ArgumentNullException>(() => scene.AddMesh(null, new uint[] { 0, 1, 2 }, m), "null xyz");
                Assert.Throws<ArgumentException>(() => scene.SetTransform(0, new double[12]), "3×4 transform");
                uint id = scene.AddMesh(tri, new uint[] { 0, 1, 2 }, m);
                Assert.Fails(Status.InvalidArgument, "", () => scene.SetTransform(id, new double[16]), "singular transform");
                Assert.Fails(Status.InvalidArgument, "kind", () => scene.SetSky(new Sky((SkyKind)99)), "unknown sky kind");
                Assert.Fails(Status.InvalidArgument, "month", () => scene.SetSky(new Sky { Month = 13 }), "month 13");
                var view = Assert.Throws<SolsticeException>(() => View.Parse("-vtv -vp 1 2"), "truncated view options");
                Console.WriteLine("  " + view.Message);
            }
        }

        private static void MisuseSmallBuffers()
        {
            using (var scene = new Scene())
            {
                BoxRoom.Build(scene);
                using (var session = new Session(scene, new View(), new SessionOptions { Width = 32, Height = 32 }))
                {
                    session.Step(0);
                    int n = session.Width * session.Height;
                    var rgba = new byte[n * 4];
                    session.ReadRgba8(DisplayMode.ToneMap, rgba);
                    Assert.Fails(Status.BufferTooSmall, "", () => session.ReadRgba8(DisplayMode.FalseColor, new byte[n * 4 - 1]), "RGBA8 buffer one byte short");
                    Assert.Fails(Status.BufferTooSmall, "", () => session.ReadRadiance(new float[n * 3 - 3]), "radiance buffer a pixel short");
                    Assert.Fails(Status.InvalidArgument, "mode", () => session.ReadRgba8((DisplayMode)7, rgba), "unknown display mode");
                }
            }
            Assert.Fails(Status.IoError, "no_such.epw", () => Weather.Load(Path.Combine(tmp, "no_such.epw")), "missing weather file");
            string broken = Path.Combine(tmp, "broken.epw");
            File.WriteAllText(broken, "LOCATION,Nowhere\nthis is not an EPW\n");
            Assert.Contains(Assert.Throws<SolsticeException>(() => Weather.Load(broken), "broken weather file").Message, "broken.epw", "broken weather file");
            Assert.Fails(Status.IoError, "missing.rad", () => { using (var s = new Scene()) s.Load(Path.Combine(tmp, "missing.rad")); }, "missing scene file");
        }

        // -- finaliser -----------------------------------------------------------------------------

        [MethodImpl(MethodImplOptions.NoInlining)]
        private static WeakReference[] Abandon()
        {
            var scene = new Scene();
            BoxRoom.Build(scene);
            var session = new Session(scene, new View(), new SessionOptions { Width = 16, Height = 16 });
            session.Start(); // a running session freed by its finaliser must stop its thread first
            var weather = Weather.Load(Epw);
            var matrix = scene.DaylightCoefficients(new double[] { 2, 2, 0.8, 0, 0, 1 }, new AnnualOptions { Samples = 16 });
            return new[] { new WeakReference(scene), new WeakReference(session), new WeakReference(weather), new WeakReference(matrix) };
        }

        private static void FinaliserPath()
        {
            WeakReference[] refs = Abandon();
            for (int i = 0; i < 3; i++)
            {
                GC.Collect();
                GC.WaitForPendingFinalizers();
            }
            Assert.True(refs.All(r => !r.IsAlive), "abandoned wrappers still alive");
            // The library still works after the finalisers freed those handles.
            using (var scene = new Scene())
            {
                BoxRoom.Build(scene);
                Assert.True(scene.Version > 0, "a new scene after the finalisers");
            }
        }

        // -- library loading in a child process ---------------------------------------------------

        private static void AbiMismatch()
        {
            Assert.True(fakeAbi != null && File.Exists(fakeAbi), "no --fake-abi library");
            string exe = typeof(Program).Assembly.Location;
            string output = RunProcess("mono", "\"" + exe + "\" --load-child", fakeAbi, expectFailure: true);
            Assert.Contains(output, "Unsupported", "ABI 2 library");
            Assert.Contains(output, "ABI 2.0", "ABI 2 library");
            output = RunProcess("mono", "\"" + exe + "\" --load-child", Path.Combine(tmp, "nowhere", "libsolstice.so"), expectFailure: true);
            Assert.Contains(output, "IoError", "missing library");
            Assert.Contains(output, "nowhere", "missing library");

            // No SOLSTICE_LIB: the library beside Solstice.Net.dll is used (a plug-in folder with
            // copies of the assemblies - Mono reports a symlinked assembly at its target - and a
            // link to the library).
            string beside = Path.Combine(tmp, "plugin");
            Directory.CreateDirectory(beside);
            string lib = Library.Path;
            Assert.True(lib != null, "no Library.Path to link");
            foreach (var f in new[] { exe, typeof(Scene).Assembly.Location })
                File.Copy(f, Path.Combine(beside, Path.GetFileName(f)));
            RunProcess("ln", "-s \"" + lib + "\" \"" + Path.Combine(beside, "libsolstice.so") + "\"", null);
            output = RunProcess("mono", "\"" + Path.Combine(beside, Path.GetFileName(exe)) + "\" --load-child", "");
            Assert.Contains(output, "loaded from " + Path.Combine(beside, "libsolstice.so"), "library beside the assembly");
        }

        /// <summary>Child: use the library named by SOLSTICE_LIB; print the exception it gives.</summary>
        private static int LoadChild()
        {
            try
            {
                using (new Scene()) { }
                Console.WriteLine("loaded from " + Library.Path);
                return 0;
            }
            catch (SolsticeException e)
            {
                Console.WriteLine(e.Status + ": " + e.Message);
                // A second use gives the same error, not a crash.
                try { var v = Library.Version; } catch (SolsticeException again) { Console.WriteLine("again " + again.Status); }
                return 3;
            }
        }

        private static string RunProcess(string file, string arguments, string solsticeLib, bool expectFailure = false)
        {
            var psi = new ProcessStartInfo(file, arguments)
            {
                UseShellExecute = false,
                RedirectStandardOutput = true,
                RedirectStandardError = true,
            };
            // null: inherit SOLSTICE_LIB; "": unset it; else set it.
            if (solsticeLib == "") psi.EnvironmentVariables.Remove("SOLSTICE_LIB");
            else if (solsticeLib != null) psi.EnvironmentVariables["SOLSTICE_LIB"] = solsticeLib;
            using (var p = Process.Start(psi))
            {
                var stderr = p.StandardError.ReadToEndAsync();
                string stdout = p.StandardOutput.ReadToEnd();
                p.WaitForExit();
                string all = stdout + stderr.Result;
                if (!expectFailure && p.ExitCode != 0) throw new TestFailure(file + " " + arguments + " exited " + p.ExitCode + ":\n" + all);
                if (expectFailure && p.ExitCode == 0) throw new TestFailure(file + " " + arguments + " succeeded:\n" + all);
                return all;
            }
        }
    }
}
