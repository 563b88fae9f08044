// loopfield for .NET — the P/Invoke declarations of the runtime C ABI (capi/include/loopfield.h).
//
// One declaration per function, with the header's name and parameter count: ctest's
// capi.abi_surface (tests/capi/check_abi.py) compares this file with the header and the
// library's exports. Calling conventions are Cdecl (the header's LF_CALL), strings are UTF-8
// and NUL-terminated (marshalled by hand: Utf8 below, so no LPUTF8Str support is needed),
// options and info structs are [StructLayout(Sequential)] in the C field order, which matches
// the C layout on every 64-bit target. Options are passed by pointer so that null (the
// defaults) can be passed, as the header allows.
//
// Most code should use Field and Sampler instead: they check arguments, keep handles alive
// across calls (SafeHandle) and turn every lf_result into an exception.
using System;
using System.Runtime.InteropServices;
using System.Text;

namespace Loopfield
{
    /// <summary>The raw C ABI. Every call returns the library's lf_result.</summary>
    public static unsafe class Native
    {
#if (UNITY_IOS || UNITY_WEBGL || UNITY_SWITCH || UNITY_PS4 || UNITY_PS5 || UNITY_GAMECORE) && !UNITY_EDITOR
        /// <summary>Platforms whose players link native code statically.</summary>
        public const string LibraryName = "__Internal";
#else
        /// <summary>libloopfield.so (Linux), loopfield.dll (Windows), libloopfield.dylib (macOS).</summary>
        public const string LibraryName = "loopfield";
#endif

        /// <summary>LF_VERSION_MAJOR/MINOR/PATCH of the header these declarations follow.</summary>
        public const uint HeaderMajor = 0, HeaderMinor = 1, HeaderPatch = 0;

        /// <summary>LF_HEADER_VERSION: passed to the calls that create objects, so that a library of
        /// another major version (or an older minor one) refuses to run.</summary>
        public const uint HeaderVersion = (HeaderMajor << 22) | (HeaderMinor << 12) | HeaderPatch;

        /// <summary>lf_grid.</summary>
        [StructLayout(LayoutKind.Sequential)]
        public struct LfGrid
        {
            public int DimX, DimY, DimZ;
            public double OriginX, OriginY, OriginZ;
            public double VoxelSize;
        }

        /// <summary>lf_field_options: fill with lf_field_options_default (it sets Size).</summary>
        [StructLayout(LayoutKind.Sequential)]
        public struct LfFieldOptions
        {
            public uint Size;
            public int Border;        // lf_border
            public ulong CacheBytes;  // decoded-unit cache per sampling thread
            public int Verify;        // nonzero: every unit checked and decoded at open (lf_field_open*)
            public int Map;           // nonzero: lf_field_open maps the file instead of reading it
            public int DecodeThreads; // lf_field_decode_frame*: 1 the calling thread, 0 all cores, n threads
        }

        /// <summary>lf_field_info: set Size = sizeof before lf_field_get_info.</summary>
        [StructLayout(LayoutKind.Sequential)]
        public struct LfFieldInfo
        {
            public uint Size;
            public int FrameCount;
            public double Fps;
            public LfGrid Grid;
            public double BoundsMinX, BoundsMinY, BoundsMinZ;
            public double BoundsMaxX, BoundsMaxY, BoundsMaxZ;
            public int Codec;         // lf_codec
            public double Tolerance;
            public double MaxSpeed;
            public double MaxRelError;
            public ulong AssetBytes;
            public ulong DenseBytes;
            public int Border;        // lf_border
        }

        // ------------------------------------------------------------ versions, results

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern uint lf_version();

        /// <summary>A static UTF-8 string ("LF_OK", ...).</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern IntPtr lf_result_string(int result);

        /// <summary>This thread's message for its most recent lf_* call; valid until its next call.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern IntPtr lf_last_error();

        // ------------------------------------------------------------ baked fields

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_options_default(LfFieldOptions* options);

        /// <summary>path: NUL-terminated UTF-8 (Utf8.Encode); options may be null.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_open(uint headerVersion, byte* path, LfFieldOptions* options,
                                                      out FieldHandle field);

        /// <summary>bufferMode: BufferMode (Borrow needs 8-byte alignment and memory that outlives the
        /// field); options may be null.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_open_memory(uint headerVersion, void* data, ulong bytes, int bufferMode,
                                                             LfFieldOptions* options, out FieldHandle field);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_save(FieldHandle field, byte* path);

        /// <summary>The asset image, valid while the field lives.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_get_asset(FieldHandle field, out IntPtr data, out ulong bytes);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_get_info(FieldHandle field, LfFieldInfo* info);

        /// <summary>UTF-8 JSON, valid while the field lives.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_get_provenance(FieldHandle field, out IntPtr json);

        /// <summary>xyz: 3 floats; output: 3 floats. Thread-safe.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_sample(FieldHandle field, double t, float* xyz, float* output);

        /// <summary>xyz and output: 3 * count floats each (the library cannot check output's size).</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_sample_batch(FieldHandle field, double t, float* xyz, ulong count, float* output);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_decode_frame(FieldHandle field, int k, float* output, ulong floatCount);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_decode_frame_half(FieldHandle field, int k, ushort* output, ulong halfCount);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_retain(FieldHandle field);

        /// <summary>Takes the raw pointer: FieldHandle.ReleaseHandle calls it.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_field_release(IntPtr field);

        // ------------------------------------------------------------ per-thread samplers

        /// <summary>options may be null (the field's border and cache size). The sampler keeps the field
        /// alive; it is used by one thread at a time.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_sampler_create(FieldHandle field, LfFieldOptions* options, out SamplerHandle sampler);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_sampler_sample(SamplerHandle sampler, double t, float* xyz, float* output);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_sampler_sample_batch(SamplerHandle sampler, double t, float* xyz, ulong count,
                                                                float* output);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_sampler_release(IntPtr sampler);

        // ------------------------------------------------------------ frame players

        /// <summary>A player for frames in order (lf_player_create); it keeps the field alive and is used
        /// by one thread at a time.</summary>
        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_player_create(FieldHandle field, out PlayerHandle player);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_player_decode_frame(PlayerHandle player, int k, float* output, ulong floatCount);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_player_decode_frame_half(PlayerHandle player, int k, ushort* output,
                                                                    ulong halfCount);

        [DllImport(LibraryName, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ResultCode lf_player_release(IntPtr player);

        // ------------------------------------------------------------ errors

        /// <summary>Throws the exception for r (LoopfieldException.FromResult) unless r is Ok. Call it at
        /// once after the failing call, on the same thread: it reads lf_last_error().</summary>
        public static void Check(ResultCode r)
        {
            if (r != ResultCode.Ok)
                throw LoopfieldException.FromResult(r, Utf8.Decode(lf_last_error()));
        }
    }

    /// <summary>An lf_field reference; dropped (lf_field_release) when disposed or finalised. P/Invoke
    /// keeps the handle alive during each call, so a Dispose on another thread cannot free the field
    /// under a running call.</summary>
    public sealed class FieldHandle : SafeHandle
    {
        public FieldHandle() : base(IntPtr.Zero, true) { }
        /// <summary>Takes ownership of one reference on `field`.</summary>
        internal FieldHandle(IntPtr field) : base(IntPtr.Zero, true) { SetHandle(field); }
        public override bool IsInvalid => handle == IntPtr.Zero;
        protected override bool ReleaseHandle() => Native.lf_field_release(handle) == ResultCode.Ok;
    }

    /// <summary>An lf_sampler; released (lf_sampler_release, which drops its reference to the field)
    /// when disposed or finalised.</summary>
    public sealed class SamplerHandle : SafeHandle
    {
        public SamplerHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid => handle == IntPtr.Zero;
        protected override bool ReleaseHandle() => Native.lf_sampler_release(handle) == ResultCode.Ok;
    }

    /// <summary>An lf_player; released (lf_player_release, which drops its reference to the field)
    /// when disposed or finalised.</summary>
    public sealed class PlayerHandle : SafeHandle
    {
        public PlayerHandle() : base(IntPtr.Zero, true) { }
        public override bool IsInvalid => handle == IntPtr.Zero;
        protected override bool ReleaseHandle() => Native.lf_player_release(handle) == ResultCode.Ok;
    }

    /// <summary>UTF-8 strings across the ABI (no dependence on LPUTF8Str or Marshal.PtrToStringUTF8,
    /// which older Unity profiles lack).</summary>
    public static unsafe class Utf8
    {
        /// <summary>s as NUL-terminated UTF-8; a NUL inside s is refused.</summary>
        public static byte[] Encode(string s, string paramName)
        {
            if (s == null) throw new ArgumentNullException(paramName);
            if (s.IndexOf('\0') >= 0) throw new ArgumentException("holds a NUL character", paramName);
            var bytes = new byte[Encoding.UTF8.GetByteCount(s) + 1];
            Encoding.UTF8.GetBytes(s, 0, s.Length, bytes, 0);
            return bytes;
        }

        /// <summary>A NUL-terminated UTF-8 string; "" for a null pointer.</summary>
        public static string Decode(IntPtr p)
        {
            if (p == IntPtr.Zero) return "";
            byte* s = (byte*)p;
            int n = 0;
            while (s[n] != 0) ++n;
            return n == 0 ? "" : Encoding.UTF8.GetString(s, n);
        }
    }
}
