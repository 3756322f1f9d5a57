using System;

namespace Solstice
{
    /// <summary>SOL_SKY_* values.</summary>
    public enum SkyKind : uint
    {
        /// <summary>CIE clear sky with sun (gensky +s).</summary>
        CieClearSun = 0,
        CieClear = 1,
        CieIntermediateSun = 2,
        CieIntermediate = 3,
        CieOvercast = 4,
        /// <summary>Uniform sky of radiance ZenithRadiance (gensky -u -b).</summary>
        Uniform = 5,
        /// <summary>Perez all-weather sky from DNI and DHI (gendaylit -W).</summary>
        Perez = 6,
    }

    /// <summary>A sky description for Scene.SetSky and RadText. A new Sky holds the library's
    /// defaults (sol_sky_default: CIE clear sky with sun, Boston, 21 March, noon EST); set the
    /// fields you need. Longitude is degrees east; UtcOffsetHours is hours east of UTC.</summary>
    public sealed class Sky
    {
        private SolSky c;

        public Sky() : this(SkyKind.CieClearSun) { }

        public Sky(SkyKind kind)
        {
            Library.Ensure();
            Native.sol_sky_default(ref c);
            c.kind = (uint)kind;
        }

        private Sky(SolSky native) { c = native; }

        public SkyKind Kind { get { return (SkyKind)c.kind; } set { c.kind = (uint)value; } }
        public double Latitude { get { return c.latitude; } set { c.latitude = value; } }
        /// <summary>Degrees east (RADIANCE's -o is west-positive).</summary>
        public double Longitude { get { return c.longitude; } set { c.longitude = value; } }
        public double UtcOffsetHours { get { return c.utc_offset_hours; } set { c.utc_offset_hours = value; } }
        public uint Month { get { return c.month; } set { c.month = value; } }
        public uint Day { get { return c.day; } set { c.day = value; } }
        /// <summary>Local standard time, decimal hours (0-24).</summary>
        public double Hour { get { return c.hour; } set { c.hour = value; } }
        /// <summary>W/m² (Perez; for CIE kinds a value above 0 sets the brightness).</summary>
        public double DirectNormalIrradiance { get { return c.direct_normal_irradiance; } set { c.direct_normal_irradiance = value; } }
        public double DiffuseHorizontalIrradiance { get { return c.diffuse_horizontal_irradiance; } set { c.diffuse_horizontal_irradiance = value; } }
        /// <summary>Uniform sky radiance, W/sr/m².</summary>
        public double ZenithRadiance { get { return c.zenith_radiance; } set { c.zenith_radiance = value; } }
        public double GroundReflectance { get { return c.ground_reflectance; } set { c.ground_reflectance = value; } }

        internal SolSky ToNative() { return c; }

        /// <summary>The Perez sky of hour <paramref name="hour"/> (1-8760 for a typical year) of a
        /// weather file: its site and time zone, the record's date, the middle of the hour, DNI and DHI.</summary>
        public static Sky FromWeather(Weather weather, int hour)
        {
            if (weather == null) throw new ArgumentNullException("weather");
            var w = weather.H("Sky.FromWeather");
            if (hour < 0) throw new ArgumentOutOfRangeException("hour", hour, "hour is 1 to the number of records");
            var s = new Sky(SkyKind.Perez);
            SolSky native = s.c;
            Errors.Check(Native.sol_weather_sky(w, (uint)hour, ref native));
            return new Sky(native);
        }

        /// <summary>The sky as RADIANCE text: exactly what SetSky loads for it (the generator's
        /// evaluated output plus the sky and ground glows), for scene files RADIANCE reads alike.</summary>
        public string RadText()
        {
            SolSky native = c;
            UIntPtr needed;
            int status = Native.sol_sky_rad(ref native, null, UIntPtr.Zero, out needed);
            if (status != (int)Status.BufferTooSmall) Errors.Check(status);
            var buf = new byte[(ulong)needed];
            Errors.Check(Native.sol_sky_rad(ref native, buf, new UIntPtr((ulong)buf.Length), out needed));
            int n = Array.IndexOf(buf, (byte)0);
            return System.Text.Encoding.UTF8.GetString(buf, 0, n < 0 ? buf.Length : n);
        }

        public override string ToString()
        {
            return string.Format(System.Globalization.CultureInfo.InvariantCulture,
                "{0} sky, {1}N {2}E, UTC{3:+0.##;-0.##}, {4}/{5} {6}h", Kind, Latitude, Longitude, UtcOffsetHours, Month, Day, Hour);
        }
    }

    /// <summary>Material helpers computed in the library.</summary>
    public static class Materials
    {
        /// <summary>RADIANCE glass transmissivity for a pane of normal-incidence visible
        /// transmittance <paramref name="transmittance"/> (0.88 gives 0.958).</summary>
        public static double GlassTransmissivity(double transmittance)
        {
            Library.Ensure();
            double t;
            Errors.Check(Native.sol_glass_transmissivity(transmittance, out t));
            return t;
        }
    }

    /// <summary>An EPW or RADIANCE .wea weather file, read once (errors name the file and line).</summary>
    public sealed class Weather : IDisposable
    {
        private readonly WeatherHandle handle;

        /// <summary>The path it was read from.</summary>
        public string Path { get; private set; }

        private Weather(WeatherHandle handle, string path)
        {
            this.handle = handle;
            Path = path;
        }

        public static Weather Load(string path)
        {
            Library.Ensure();
            byte[] p = Utf8.Encode(path, "path");
            WeatherHandle h;
            Errors.Check(Native.sol_weather_load(p, out h));
            return new Weather(h, path);
        }

        internal WeatherHandle H(string method) { return HandleCheck.Live(handle, "Weather", method); }

        /// <summary>Sky.FromWeather(this, hour).</summary>
        public Sky Sky(int hour) { return Solstice.Sky.FromWeather(this, hour); }

        public bool IsDisposed { get { return handle.IsClosed; } }
        public void Dispose() { handle.Dispose(); }
    }
}
