// Finds libsolstice once, before the first P/Invoke, and checks its ABI major.
//
// DllImport("solstice") alone finds the library only on the runtime's search path (PATH,
// LD_LIBRARY_PATH, DYLD_LIBRARY_PATH, the application folder - for Rhino that is Rhino's own
// folder, not the plug-in's). So when SOLSTICE_LIB is set, or a copy lies beside Solstice.Net.dll,
// that file is bound to the name "solstice" first, by whichever mechanism the runtime has:
//   .NET Core 3+ / .NET 5+ (Rhino 8): NativeLibrary.SetDllImportResolver, found by reflection
//     because netstandard2.0 does not declare it;
//   Mono (Rhino 7 for Mac, this repository's tests): a global dllmap entry (mono_dllmap_insert);
//   .NET Framework on Windows (Rhino 7): LoadLibrary of the full path, after which Windows
//     resolves "solstice.dll" to the module already loaded.
using System;
using System.IO;
using System.Reflection;
using System.Runtime.InteropServices;

namespace Solstice
{
    /// <summary>The native library: where it was loaded from, its versions.</summary>
    public static class Library
    {
        /// <summary>The ABI major this wrapper is written for (SOL_ABI_VERSION_MAJOR).</summary>
        public const uint AbiMajor = 1;

        private static readonly object Gate = new object();
        private static volatile bool loaded;
        private static SolsticeException failure;
        private static string boundPath;

        /// <summary>The file bound to "solstice" (SOLSTICE_LIB or the copy beside this assembly),
        /// or null when the runtime's own search found it.</summary>
        public static string Path { get { Ensure(); return boundPath; } }

        /// <summary><c>sol_abi_version()</c>: (major &lt;&lt; 16) | minor.</summary>
        public static uint AbiVersion { get { Ensure(); return Native.sol_abi_version(); } }

        /// <summary><c>sol_version()</c>, e.g. "solstice 0.9.0".</summary>
        public static string Version { get { Ensure(); return Utf8.Decode(Native.sol_version()); } }

        /// <summary>The library's name for a status (<c>sol_status_name</c>).</summary>
        public static string StatusName(Status status) { Ensure(); return Errors.StatusName((int)status); }

        /// <summary>Loads and checks the library (once); every public entry point calls this.
        /// Throws SolsticeException (IoError: not found; Unsupported: another ABI major).</summary>
        public static void Ensure()
        {
            if (loaded) return;
            lock (Gate)
            {
                if (failure != null) throw Rethrowable(failure);
                if (loaded) return;
                try
                {
                    Load();
                    loaded = true;
                }
                catch (SolsticeException e)
                {
                    failure = e;
                    throw;
                }
            }
        }

        private static SolsticeException Rethrowable(SolsticeException e)
        {
            return new SolsticeException(e.Status, e.StatusName, e.LastError, e.InnerException);
        }

        private static void Load()
        {
            string fileName = PlatformFileName();
            string env = Environment.GetEnvironmentVariable("SOLSTICE_LIB");
            string path = null;
            if (!string.IsNullOrEmpty(env))
            {
                if (!File.Exists(env))
                    throw Errors.Wrapper(Status.IoError, "SOLSTICE_LIB is '" + env + "': no such file");
                path = System.IO.Path.GetFullPath(env);
            }
            else
            {
                string beside = AssemblyDirectory();
                if (beside != null && File.Exists(System.IO.Path.Combine(beside, fileName)))
                    path = System.IO.Path.Combine(beside, fileName);
            }
            if (path != null) Bind(path);
            boundPath = path;

            uint abi;
            try
            {
                abi = Native.sol_abi_version(); // a forwarder compiled now, after Bind
            }
            catch (DllNotFoundException e)
            {
                throw Errors.Wrapper(Status.IoError,
                    (path != null ? "cannot load " + path : fileName + " not found beside Solstice.Net.dll or on the library path")
                    + ": set SOLSTICE_LIB to the library's path, or put " + fileName + " beside Solstice.Net.dll ("
                    + e.Message + ")", e);
            }
            catch (EntryPointNotFoundException e)
            {
                throw Errors.Wrapper(Status.Unsupported,
                    (path ?? fileName) + " is not a Solstice library (no sol_abi_version)", e);
            }
            uint major = abi >> 16, minor = abi & 0xFFFF;
            if (major != AbiMajor)
                throw Errors.Wrapper(Status.Unsupported,
                    (path ?? fileName) + ": Solstice C ABI " + major + "." + minor + ", but Solstice.Net is written for ABI major "
                    + AbiMajor + " (use a matching library or wrapper)");
            if (IntPtr.Size == 8)
            {
                for (int i = 0; i < Native.V1Structs.Length; i++)
                {
                    int size = Marshal.SizeOf(Native.V1Structs[i]);
                    if (size != Native.V1Sizes[i])
                        throw Errors.Wrapper(Status.Unsupported,
                            "Solstice.Net: " + Native.V1Structs[i].Name + " is " + size + " bytes, solstice.h says " + Native.V1Sizes[i]);
                }
            }
        }

        internal static bool IsWindows { get { return System.IO.Path.DirectorySeparatorChar == '\\'; } }

        internal static bool IsMac
        {
            get { return !IsWindows && File.Exists("/System/Library/CoreServices/SystemVersion.plist"); }
        }

        /// <summary>What DllImport("solstice") looks for on this platform.</summary>
        public static string PlatformFileName()
        {
            if (IsWindows) return "solstice.dll";
            return IsMac ? "libsolstice.dylib" : "libsolstice.so";
        }

        private static string AssemblyDirectory()
        {
            try
            {
                string location = typeof(Library).Assembly.Location;
                return string.IsNullOrEmpty(location) ? null : System.IO.Path.GetDirectoryName(location);
            }
            catch (NotSupportedException)
            {
                return null; // in-memory assembly (some plug-in loaders)
            }
        }

        // -- binding "solstice" to a file ---------------------------------------------------------

        private static void Bind(string path)
        {
            if (Type.GetType("Mono.Runtime") != null)
            {
                MonoDllMap.Insert(Native.Lib, path);
                return;
            }
            if (TrySetResolver(path)) return;
            if (IsWindows)
            {
                if (WindowsLoader.LoadLibraryW(path) == IntPtr.Zero)
                    throw Errors.Wrapper(Status.IoError,
                        "cannot load " + path + " (Windows error " + Marshal.GetLastWin32Error() + ")");
                if (!string.Equals(System.IO.Path.GetFileName(path), "solstice.dll", StringComparison.OrdinalIgnoreCase))
                    throw Errors.Wrapper(Status.IoError,
                        path + ": on .NET Framework the library file must be named solstice.dll");
            }
            // Other runtimes: DllImport's own search (the path is reported if that fails).
        }

        private static string resolverPath;

        /// <summary>NativeLibrary.SetDllImportResolver(this assembly, Resolve), if the runtime
        /// has it (.NET Core 3.0 and later).</summary>
        private static bool TrySetResolver(string path)
        {
            Type nativeLibrary = Type.GetType("System.Runtime.InteropServices.NativeLibrary", false);
            Type resolverType = Type.GetType("System.Runtime.InteropServices.DllImportResolver", false);
            if (nativeLibrary == null || resolverType == null) return false;
            MethodInfo set = nativeLibrary.GetMethod("SetDllImportResolver");
            if (set == null) return false;
            resolverPath = path;
            Delegate resolver = Delegate.CreateDelegate(resolverType,
                typeof(Library).GetMethod("Resolve", BindingFlags.NonPublic | BindingFlags.Static));
            try
            {
                set.Invoke(null, new object[] { typeof(Library).Assembly, resolver });
            }
            catch (TargetInvocationException e) when (e.InnerException is InvalidOperationException)
            {
                return true; // a resolver was set already (by an earlier load of this assembly)
            }
            return true;
        }

        // Called by the runtime for each DllImport of this assembly (signature of DllImportResolver).
        private static IntPtr Resolve(string name, Assembly assembly, DllImportSearchPath? searchPath)
        {
            if (name != Native.Lib || resolverPath == null) return IntPtr.Zero;
            Type nativeLibrary = Type.GetType("System.Runtime.InteropServices.NativeLibrary", false);
            MethodInfo load = nativeLibrary.GetMethod("Load", new[] { typeof(string) });
            return (IntPtr)load.Invoke(null, new object[] { resolverPath });
        }
    }

    internal static class MonoDllMap
    {
        // Mono's runtime function behind <dllmap> in .config files; NULL assembly = global entry.
        [DllImport("__Internal")]
        private static extern void mono_dllmap_insert(IntPtr assembly, byte[] dll, byte[] func, byte[] tdll, byte[] tfunc);

        internal static void Insert(string dll, string path)
        {
            try
            {
                mono_dllmap_insert(IntPtr.Zero, Utf8.Encode(dll, "dll"), null, Utf8.Encode(path, "path"), null);
            }
            catch (EntryPointNotFoundException)
            {
                // A Mono built without the legacy loader: DllImport's own search applies.
            }
        }
    }

    internal static class WindowsLoader
    {
        [DllImport("kernel32", CharSet = CharSet.Unicode, SetLastError = true)]
        internal static extern IntPtr LoadLibraryW(string path);
    }
}
