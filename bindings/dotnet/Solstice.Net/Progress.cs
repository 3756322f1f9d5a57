using System;
using System.Runtime.ExceptionServices;
using System.Runtime.InteropServices;
using System.Threading;

namespace Solstice
{
    /// <summary>The progress callback and cancel byte of one annual call. The delegate is kept
    /// alive for the call (the library holds only its function pointer); an exception thrown by
    /// the user's callback never crosses the native frames: it is stored, the run is cancelled,
    /// and Finish re-throws it after the call returns.</summary>
    internal sealed class ProgressRelay : IDisposable
    {
        private readonly Func<double, bool> user;
        private readonly SolProgressFn callback;
        private readonly IntPtr cancelFlag; // the uint8_t the library polls between chunks
        private CancellationTokenRegistration registration;
        private Exception error;
        private int disposed;

        internal ProgressRelay(Func<double, bool> user, CancellationToken cancellation)
        {
            this.user = user;
            callback = OnProgress;
            cancelFlag = Marshal.AllocHGlobal(1);
            Marshal.WriteByte(cancelFlag, 0);
            if (cancellation.CanBeCanceled)
                registration = cancellation.Register(() => Marshal.WriteByte(cancelFlag, 1));
        }

        internal SolProgressFn Callback { get { return callback; } }
        internal IntPtr CancelFlag { get { return cancelFlag; } }

        private void OnProgress(double fraction, IntPtr userData)
        {
            if (error != null) return;
            try
            {
                if (user != null && user(fraction)) Marshal.WriteByte(cancelFlag, 1);
            }
            catch (Exception e)
            {
                error = e;
                Marshal.WriteByte(cancelFlag, 1);
            }
        }

        /// <summary>After the call: re-throws the callback's exception, if any (with its own stack).</summary>
        internal void Finish(int status)
        {
            GC.KeepAlive(callback);
            if (error != null) ExceptionDispatchInfo.Capture(error).Throw();
        }

        public void Dispose()
        {
            if (Interlocked.Exchange(ref disposed, 1) != 0) return;
            registration.Dispose(); // waits for a token callback in progress before the free
            Marshal.FreeHGlobal(cancelFlag);
        }
    }

    /// <summary>A native pointer-sized out slot for optional `T **out` parameters.</summary>
    internal sealed class OutPointer : IDisposable
    {
        internal readonly IntPtr Address;

        internal OutPointer()
        {
            Address = Marshal.AllocHGlobal(IntPtr.Size);
            Marshal.WriteIntPtr(Address, IntPtr.Zero);
        }

        /// <summary>The matrix the library wrote, owned by a handle (null if none).</summary>
        internal MatrixHandle TakeMatrix()
        {
            IntPtr p = Marshal.ReadIntPtr(Address);
            if (p == IntPtr.Zero) return null;
            Marshal.WriteIntPtr(Address, IntPtr.Zero);
            return MatrixHandle.Own(p);
        }

        public void Dispose() { Marshal.FreeHGlobal(Address); }
    }
}
