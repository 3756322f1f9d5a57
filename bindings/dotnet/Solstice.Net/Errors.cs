using System;
using System.Runtime.InteropServices;
using System.Text;

namespace Solstice
{
    /// <summary>A <c>SolStatus</c> value (solstice.h); values are ABI and never renumbered.</summary>
    public enum Status
    {
        Ok = 0,
        NullArgument = 1,
        InvalidArgument = 2,
        ParseError = 3,
        IoError = 4,
        Unsupported = 5,
        Cancelled = 6,
        BufferTooSmall = 7,
        /// <summary>The library caught an internal panic (a bug in Solstice).</summary>
        Panic = 8,
        /// <summary>The GPU engine failed or has no adapter (since ABI 1.4); the message says why.</summary>
        GpuError = 9,
        /// <summary>A saved irradiance cache belongs to another scene (since ABI 1.5).</summary>
        SceneMismatch = 10,
    }

    /// <summary>A Solstice call failed. <see cref="Status"/> is the library's status,
    /// <see cref="LastError"/> its <c>sol_last_error</c> text, which names the function and the
    /// argument (or the file and line). The message is that text plus the status name.</summary>
    public class SolsticeException : Exception
    {
        public Status Status { get; }
        /// <summary>The status's C name, e.g. <c>SOL_STATUS_INVALID_ARGUMENT</c>.</summary>
        public string StatusName { get; }
        /// <summary><c>sol_last_error</c>'s text (or the wrapper's own message for load errors).</summary>
        public string LastError { get; }

        public SolsticeException(Status status, string statusName, string lastError, Exception inner = null)
            : base(lastError + " [" + statusName + "]", inner)
        {
            Status = status;
            StatusName = statusName;
            LastError = lastError;
        }
    }

    internal static class Errors
    {
        /// <summary>Throws unless <paramref name="status"/> is SOL_OK. Call it on the thread that
        /// made the call, right after it: the last error is thread-local.</summary>
        internal static void Check(int status)
        {
            if (status != 0) throw For(status);
        }

        internal static SolsticeException For(int status)
        {
            return new SolsticeException((Status)status, StatusName(status), LastError());
        }

        internal static string LastError()
        {
            ulong n = (ulong)Native.sol_last_error(null, UIntPtr.Zero);
            if (n == 0) return "";
            var buf = new byte[n + 1];
            ulong got = (ulong)Native.sol_last_error(buf, new UIntPtr((ulong)buf.Length));
            return Encoding.UTF8.GetString(buf, 0, (int)Math.Min(got, n));
        }

        internal static string StatusName(int status)
        {
            return Utf8.Decode(Native.sol_status_name(status));
        }

        /// <summary>A wrapper-side failure (library not found, wrong ABI) as a SolsticeException.</summary>
        internal static SolsticeException Wrapper(Status status, string message, Exception inner = null)
        {
            string name;
            switch (status)
            {
                case Status.IoError: name = "SOL_STATUS_IO_ERROR"; break;
                case Status.Unsupported: name = "SOL_STATUS_UNSUPPORTED"; break;
                default: name = "SOL_STATUS_INVALID_ARGUMENT"; break;
            }
            return new SolsticeException(status, name, message, inner);
        }
    }

    /// <summary>UTF-8 both ways, by hand (no UTF-8 string marshalling in netstandard2.0).</summary>
    internal static class Utf8
    {
        /// <summary>NUL-terminated UTF-8 bytes of <paramref name="text"/>.</summary>
        internal static byte[] Encode(string text, string argument)
        {
            if (text == null) throw new ArgumentNullException(argument);
            if (text.IndexOf('\0') >= 0)
                throw new ArgumentException(argument + " contains a NUL character", argument);
            int n = Encoding.UTF8.GetByteCount(text);
            var bytes = new byte[n + 1];
            Encoding.UTF8.GetBytes(text, 0, text.Length, bytes, 0);
            return bytes;
        }

        /// <summary>A NUL-terminated UTF-8 string owned by the library (static; not freed).</summary>
        internal static string Decode(IntPtr p)
        {
            if (p == IntPtr.Zero) return null;
            int n = 0;
            while (Marshal.ReadByte(p, n) != 0) n++;
            var bytes = new byte[n];
            Marshal.Copy(p, bytes, 0, n);
            return Encoding.UTF8.GetString(bytes);
        }
    }
}
