// A box room built from arrays, as a CAD host would pass its meshes: 4 × 5 × 3 m, a 2 × 1.2 m
// glazed window in the south wall (y = 0), and an exterior shade over the window on layer 1.
// The same arrays are written to a case file for the C program (sensor_case.c).
using System;
using System.Collections.Generic;
using System.Globalization;
using System.IO;
using System.Text;

namespace Solstice.Tests
{
    internal sealed class MeshData
    {
        public string Name;
        public int Material; // index into BoxRoom.MaterialTexts
        public uint Layer;
        public readonly List<double> Xyz = new List<double>();
        public readonly List<uint> Indices = new List<uint>();

        /// <summary>A quad a-b-c-d (counter-clockwise seen from the front) as two triangles.</summary>
        public void Quad(double[] a, double[] b, double[] c, double[] d)
        {
            uint n = (uint)(Xyz.Count / 3);
            foreach (var p in new[] { a, b, c, d }) Xyz.AddRange(p);
            Indices.AddRange(new[] { n, n + 1, n + 2, n, n + 2, n + 3 });
        }

        /// <summary>An axis-aligned rectangle in the plane axis = at, spanning u0..u1 × v0..v1 of
        /// the two other axes (in x, y, z order), facing +axis when positive else -axis.</summary>
        public void Rect(int axis, double at, double u0, double u1, double v0, double v1, bool positive)
        {
            Func<double, double, double[]> p = (u, v) =>
            {
                var q = new double[3];
                q[axis] = at;
                q[(axis + 1) % 3] = u;
                q[(axis + 2) % 3] = v;
                return q;
            };
            if (positive) Quad(p(u0, v0), p(u1, v0), p(u1, v1), p(u0, v1));
            else Quad(p(u0, v0), p(u0, v1), p(u1, v1), p(u1, v0));
        }
    }

    internal static class BoxRoom
    {
        public const double W = 4, D = 5, H = 3;                   // room size, metres
        public const double Wx0 = 1, Wx1 = 3, Wz0 = 1, Wz1 = 2.2;   // window opening in y = 0

        public static string[] MaterialTexts()
        {
            string glass = Materials.GlassTransmissivity(0.7).ToString("G17", CultureInfo.InvariantCulture);
            return new[]
            {
                "void plastic wall_white 0 0 5 0.6 0.6 0.6 0 0",
                "void plastic floor_grey 0 0 5 0.25 0.25 0.25 0 0",
                "void glass pane 0 0 3 " + glass + " " + glass + " " + glass,
                "void plastic shade_dark 0 0 5 0.1 0.1 0.1 0 0",
            };
        }

        public static List<MeshData> Meshes()
        {
            var walls = new MeshData { Name = "walls", Material = 0 };
            // Axis 0 = x (u = y, v = z), 1 = y (u = z, v = x), 2 = z (u = x, v = y); faces point into the room.
            walls.Rect(0, 0, 0, D, 0, H, true);        // west wall, facing +x
            walls.Rect(0, W, 0, D, 0, H, false);       // east wall
            walls.Rect(1, D, 0, H, 0, W, false);       // north wall, facing -y
            walls.Rect(2, H, 0, W, 0, D, false);       // ceiling, facing down
            // South wall (y = 0) around the opening, facing +y.
            walls.Rect(1, 0, 0, Wz0, 0, W, true);      // below the window
            walls.Rect(1, 0, Wz1, H, 0, W, true);      // above
            walls.Rect(1, 0, Wz0, Wz1, 0, Wx0, true);  // left of it
            walls.Rect(1, 0, Wz0, Wz1, Wx1, W, true);  // right of it
            var floor = new MeshData { Name = "floor", Material = 1 };
            floor.Rect(2, 0, 0, W, 0, D, true);
            var pane = new MeshData { Name = "pane", Material = 2 };
            pane.Rect(1, 0, Wz0, Wz1, Wx0, Wx1, false); // facing out (-y)
            // An overhang 0.6 m deep above the window, outside, on layer 1.
            var shade = new MeshData { Name = "shade", Material = 3, Layer = 1 };
            shade.Rect(2, Wz1 + 0.1, Wx0 - 0.2, Wx1 + 0.2, -0.6, 0, false);
            shade.Rect(2, Wz1 + 0.1, Wx0 - 0.2, Wx1 + 0.2, -0.6, 0, true);
            return new List<MeshData> { walls, floor, pane, shade };
        }

        /// <summary>Materials and meshes into a scene; returns the mesh ids in Meshes() order.</summary>
        public static uint[] Build(Scene scene)
        {
            var ids = new List<uint>();
            string[] texts = MaterialTexts();
            var materials = new uint[texts.Length];
            for (int i = 0; i < texts.Length; i++) materials[i] = scene.DefineMaterial(texts[i]);
            foreach (var m in Meshes())
                ids.Add(scene.AddMesh(m.Xyz.ToArray(), m.Indices.ToArray(), materials[m.Material], m.Layer));
            return ids.ToArray();
        }

        public static Sky SummerSky()
        {
            return new Sky(SkyKind.Perez)
            {
                Latitude = 36.1, Longitude = -79.9, UtcOffsetHours = -5,
                Month = 6, Day = 21, Hour = 12.5,
                DirectNormalIrradiance = 600, DiffuseHorizontalIrradiance = 150,
                GroundReflectance = 0.2,
            };
        }

        /// <summary>Desk-height sensors facing up, from the window to the back.</summary>
        public static double[] Sensors()
        {
            return new double[]
            {
                2.0, 1.0, 0.8, 0, 0, 1,
                2.0, 2.5, 0.8, 0, 0, 1,
                1.0, 4.0, 0.8, 0, 0, 1,
                3.5, 4.5, 1.2, -1, 0, 0,
            };
        }

        public static SensorOptions Options()
        {
            // No time budget: the result depends only on the inputs and the seed.
            return new SensorOptions { Seed = 11, TargetError = 0.05, MaxSamples = 2048, TimeBudgetSeconds = 0 };
        }

        private static string G(double v) { return v.ToString("G17", CultureInfo.InvariantCulture); }

        /// <summary>The whole sensor call as the case file sensor_case.c reads.</summary>
        public static void WriteCase(string path, Sky sky, SensorOptions o, double[] rays)
        {
            var sb = new StringBuilder();
            foreach (var t in MaterialTexts()) sb.Append("material ").Append(t).Append('\n');
            foreach (var m in Meshes())
            {
                sb.Append("mesh ").Append(m.Material).Append(' ').Append(m.Layer).Append(' ')
                  .Append(m.Xyz.Count / 3).Append(' ').Append(m.Indices.Count / 3).Append('\n');
                foreach (var v in m.Xyz) sb.Append(G(v)).Append(' ');
                sb.Append('\n');
                foreach (var i in m.Indices) sb.Append(i).Append(' ');
                sb.Append('\n');
            }
            sb.Append("sky ").Append((uint)sky.Kind);
            foreach (var v in new[] { sky.Latitude, sky.Longitude, sky.UtcOffsetHours })
                sb.Append(' ').Append(G(v));
            sb.Append(' ').Append(sky.Month).Append(' ').Append(sky.Day);
            foreach (var v in new[] { sky.Hour, sky.DirectNormalIrradiance, sky.DiffuseHorizontalIrradiance, sky.ZenithRadiance, sky.GroundReflectance })
                sb.Append(' ').Append(G(v));
            sb.Append('\n');
            sb.Append("options ").Append(o.Seed).Append(' ').Append(G(o.TargetError)).Append(' ')
              .Append(G(o.AbsoluteErrorLux)).Append(' ').Append(G(o.TimeBudgetSeconds)).Append(' ')
              .Append(o.MaxDiffuseBounces).Append(' ').Append(o.MinSamples).Append(' ')
              .Append(o.MaxSamples).Append(' ').Append(o.UsePortals ? 1 : 0).Append('\n');
            sb.Append("rays ").Append(rays.Length / 6).Append('\n');
            foreach (var v in rays) sb.Append(G(v)).Append(' ');
            sb.Append('\n');
            File.WriteAllText(path, sb.ToString());
        }
    }
}
