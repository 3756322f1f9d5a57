using System;

namespace Solstice
{
    /// <summary>SOL_MATRIX_*: file formats of Matrix.Save.</summary>
    public enum MatrixFormat : uint { Ascii = 0, Float = 1, Double = 2 }

    /// <summary>A library matrix: Rows × Columns × Components (1 or 3) single-precision values,
    /// e.g. daylight coefficients, or a RADIANCE matrix file.</summary>
    public sealed class Matrix : IDisposable
    {
        private readonly MatrixHandle handle;

        internal Matrix(MatrixHandle handle) { this.handle = handle; }

        /// <summary>Reads a RADIANCE matrix file (#?RADIANCE header, ascii/float/double).</summary>
        public static Matrix Load(string path)
        {
            Library.Ensure();
            MatrixHandle h;
            Errors.Check(Native.sol_matrix_load(Utf8.Encode(path, "path"), out h));
            return new Matrix(h);
        }

        private MatrixHandle H(string method) { return HandleCheck.Live(handle, "Matrix", method); }

        public long Rows { get { long r, c, n; Shape(out r, out c, out n); return r; } }
        public long Columns { get { long r, c, n; Shape(out r, out c, out n); return c; } }
        public long Components { get { long r, c, n; Shape(out r, out c, out n); return n; } }

        private void Shape(out long rows, out long cols, out long ncomp)
        {
            UIntPtr r, c, n;
            Errors.Check(Native.sol_matrix_shape(H("Shape"), out r, out c, out n));
            rows = (long)(ulong)r;
            cols = (long)(ulong)c;
            ncomp = (long)(ulong)n;
        }

        /// <summary>The values, row-major, components innermost: [(row·Columns + col)·Components + comp].</summary>
        public float[] Read()
        {
            long r, c, n;
            Shape(out r, out c, out n);
            var buf = new float[r * c * n];
            Errors.Check(Native.sol_matrix_read(H("Read"), buf, new UIntPtr((ulong)buf.Length)));
            return buf;
        }

        /// <summary>Writes a RADIANCE matrix file.</summary>
        public void Save(string path, MatrixFormat format)
        {
            Errors.Check(Native.sol_matrix_save(H("Save"), Utf8.Encode(path, "path"), (uint)format));
        }

        public bool IsDisposed { get { return handle.IsClosed; } }
        public void Dispose() { handle.Dispose(); }
    }
}
