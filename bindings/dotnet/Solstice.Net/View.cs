using System;
using System.Globalization;

namespace Solstice
{
    /// <summary>SOL_VIEW_* values (RADIANCE -vtv, -vtl, -vta, -vth, -vts, -vtc).</summary>
    public enum ViewKind : uint
    {
        Perspective = 0,
        Parallel = 1,
        /// <summary>Angular (equidistant) fisheye, the usual glare view.</summary>
        Angular = 2,
        Hemispherical = 3,
        Planisphere = 4,
        Cylindrical = 5,
    }

    /// <summary>A RADIANCE view (-vt? -vp -vd -vu -vh -vv -vs -vl -vo -va). A new View is
    /// RADIANCE's default (-vtv -vp 0 0 0 -vd 0 1 0 -vu 0 0 1 -vh 45 -vv 45), from the library.</summary>
    public sealed class View
    {
        private SolView c;

        public View()
        {
            Library.Ensure();
            Native.sol_view_default(ref c);
            c.size = (uint)System.Runtime.InteropServices.Marshal.SizeOf(typeof(SolView));
        }

        /// <summary>Parses RADIANCE view options ("-vta -vp 1 2 1.2 -vd 0 -1 0 -vh 180 -vv 180"),
        /// a .vf file's contents or a VIEW= line, on top of the default view.</summary>
        public static View Parse(string options)
        {
            var v = new View();
            Errors.Check(Native.sol_view_parse(Utf8.Encode(options, "options"), ref v.c));
            return v;
        }

        public ViewKind Kind { get { return (ViewKind)c.kind; } set { c.kind = (uint)value; } }

        /// <summary>View point (metres); a copy: assign a new array to change it.</summary>
        public double[] Vp { get { return new[] { c.vp0, c.vp1, c.vp2 }; } set { Vec(value, "Vp", out c.vp0, out c.vp1, out c.vp2); } }
        /// <summary>View direction.</summary>
        public double[] Vd { get { return new[] { c.vd0, c.vd1, c.vd2 }; } set { Vec(value, "Vd", out c.vd0, out c.vd1, out c.vd2); } }
        /// <summary>View up vector.</summary>
        public double[] Vu { get { return new[] { c.vu0, c.vu1, c.vu2 }; } set { Vec(value, "Vu", out c.vu0, out c.vu1, out c.vu2); } }
        /// <summary>Horizontal and vertical view size: degrees, or metres for parallel views.</summary>
        public double Vh { get { return c.vh; } set { c.vh = value; } }
        public double Vv { get { return c.vv; } set { c.vv = value; } }
        public double Vs { get { return c.vs; } set { c.vs = value; } }
        public double Vl { get { return c.vl; } set { c.vl = value; } }
        public double Vo { get { return c.vo; } set { c.vo = value; } }
        public double Va { get { return c.va; } set { c.va = value; } }

        internal SolView ToNative() { return c; }

        private static void Vec(double[] v, string name, out double x, out double y, out double z)
        {
            if (v == null) throw new ArgumentNullException(name);
            if (v.Length != 3) throw new ArgumentException("View." + name + " has " + v.Length + " values: expected 3", name);
            x = v[0]; y = v[1]; z = v[2];
        }

        /// <summary>The view as RADIANCE options (round-trip precision; Parse reads it back exactly).</summary>
        public override string ToString()
        {
            const string letters = "vlahsc";
            string t = c.kind < letters.Length ? letters[(int)c.kind].ToString() : "?";
            Func<double, string> f = x => x.ToString("R", CultureInfo.InvariantCulture);
            return "-vt" + t + " -vp " + f(c.vp0) + " " + f(c.vp1) + " " + f(c.vp2)
                + " -vd " + f(c.vd0) + " " + f(c.vd1) + " " + f(c.vd2)
                + " -vu " + f(c.vu0) + " " + f(c.vu1) + " " + f(c.vu2)
                + " -vh " + f(c.vh) + " -vv " + f(c.vv) + " -vs " + f(c.vs) + " -vl " + f(c.vl)
                + " -vo " + f(c.vo) + " -va " + f(c.va);
        }
    }
}
