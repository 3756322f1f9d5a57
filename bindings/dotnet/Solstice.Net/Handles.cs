// One SafeHandle per handle type: a forgotten Dispose is freed by the finaliser, Dispose twice is
// a no-op (SafeHandle releases once), and a call in flight keeps its handle alive.
using System;
using System.Runtime.InteropServices;

namespace Solstice
{
    internal abstract class SolHandle : SafeHandle
    {
        protected SolHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }
    }

    internal sealed class SceneHandle : SolHandle
    {
        protected override bool ReleaseHandle() { Native.sol_scene_free(handle); return true; }
    }

    internal sealed class SessionHandle : SolHandle
    {
        // sol_session_free also stops the background thread.
        protected override bool ReleaseHandle() { Native.sol_session_free(handle); return true; }
    }

    internal sealed class WeatherHandle : SolHandle
    {
        protected override bool ReleaseHandle() { Native.sol_weather_free(handle); return true; }
    }

    internal sealed class MatrixHandle : SolHandle
    {
        protected override bool ReleaseHandle() { Native.sol_matrix_free(handle); return true; }

        /// <summary>Takes ownership of a matrix the library returned through a raw pointer.</summary>
        internal static MatrixHandle Own(IntPtr matrix)
        {
            var h = new MatrixHandle();
            h.SetHandle(matrix);
            return h;
        }
    }

    internal static class HandleCheck
    {
        /// <summary>The handle for a call, or ObjectDisposedException naming the object and
        /// method: a freed handle is never passed to the library.</summary>
        internal static T Live<T>(T handle, string owner, string method) where T : SolHandle
        {
            if (handle == null || handle.IsClosed || handle.IsInvalid)
                throw new ObjectDisposedException(owner, owner + "." + method + ": the " + owner.ToLowerInvariant() + " is disposed");
            return handle;
        }
    }
}
